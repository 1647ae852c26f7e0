// syscall(SYS_gettid) answered from a per-thread cache, for every process that links foos_bus.
//
// Why: Debian 12's libfastrtps 2.9.1 is built with its debug checks on (assert with
// SHOULD_DEBUG_LINUX), and WriterProxy's checks call syscall(SYS_gettid) about nine times for
// every sample a reliable reader receives. On this project's reference machine (a paravirtual
// VM) a system call costs about 0.9 us, so a lockstep match spent about 200 us of CPU per
// decision tick asking the kernel for thread ids it already knew (perf: 304 system calls per
// decision tick over the 7 processes, two thirds of them gettid). With the cache the match
// cluster ran 1,670 -> 2,081 decision ticks/s (bench_bus 100, medians of 3; docs/spec.md).
//
// How: foos_bus defines `syscall` itself (gettid_cache.cpp). The executable then exports it
// (libfastrtps.so refers to it), so the dynamic linker binds Fast DDS's calls to it ahead of
// libc's. A gettid is answered from a thread_local filled by the first real call of each
// thread (and emptied in the child after fork); every other number goes to libc's syscall
// unchanged, errno included. A thread's id never changes while it lives, so nothing else
// changes.
#pragma once

#include <cstdint>

namespace foos::bus {

// How many gettid calls of this process the cache answered (0 if the interposition is not in
// effect, e.g. a library that does not link foos_bus into its executable).
uint64_t gettid_cache_hits();

}  // namespace foos::bus

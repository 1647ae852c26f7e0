// See foos/bus/gettid_cache.h.
#include "foos/bus/gettid_cache.h"

#include <dlfcn.h>
#include <pthread.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cstdarg>

namespace {

using SyscallFn = long (*)(long, ...);

// libc's syscall, found once before main (no dlsym later, in whatever context a call comes).
SyscallFn libc_syscall() {
  static const SyscallFn fn = reinterpret_cast<SyscallFn>(dlsym(RTLD_NEXT, "syscall"));
  return fn;
}

thread_local long t_tid = 0;
std::atomic<uint64_t> g_hits{0};

void forget_tid_after_fork() {
  t_tid = 0;
}

struct Init {
  Init() {
    (void)libc_syscall();
    pthread_atfork(nullptr, nullptr, &forget_tid_after_fork);
  }
} g_init;

}  // namespace

extern "C" long syscall(long number, ...) {
  if (number == SYS_gettid) {
    if (t_tid == 0) {
      t_tid = libc_syscall()(SYS_gettid);
    } else {
      g_hits.fetch_add(1, std::memory_order_relaxed);
    }
    return t_tid;
  }
  // Six arguments, as the kernel takes: whatever the caller passed is forwarded as it was.
  va_list ap;
  va_start(ap, number);
  long a[6];
  for (long& x : a) x = va_arg(ap, long);
  va_end(ap);
  return libc_syscall()(number, a[0], a[1], a[2], a[3], a[4], a[5]);
}

namespace foos::bus {

uint64_t gettid_cache_hits() {
  return g_hits.load(std::memory_order_relaxed);
}

}  // namespace foos::bus

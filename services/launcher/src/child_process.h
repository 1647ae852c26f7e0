// Starting one child in its own process group with its stdout and stderr on pipes, and the
// EINTR-safe system calls around it. Internal to the launcher.
#pragma once

#include <sys/types.h>

#include <string>
#include <system_error>
#include <vector>

namespace foos::launcher::detail {

// A file descriptor that closes itself.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(Fd&& o) noexcept : fd_(o.release()) {}
  Fd& operator=(Fd&& o) noexcept {
    if (this != &o) reset(o.release());
    return *this;
  }
  ~Fd() { reset(); }
  int get() const { return fd_; }
  explicit operator bool() const { return fd_ >= 0; }
  int release() {
    int fd = fd_;
    fd_ = -1;
    return fd;
  }
  void reset(int fd = -1);

 private:
  int fd_ = -1;
};

struct Child {
  pid_t pid = -1;  // also its process group id
  Fd out;          // read ends, non-blocking
  Fd err;
  Fd pidfd;  // readable once the child has exited; empty where the kernel has no pidfd_open
};

// Forks and execs `argv` with exactly `env` (NAME=VALUE) as its environment, stdin on /dev/null,
// in a new process group, default signal dispositions and an empty signal mask, and SIGTERM should
// this process die first. Returns once the exec succeeded; throws std::system_error with the
// reason when it did not (the failed child is reaped).
Child spawn_child(const std::vector<std::string>& argv, const std::vector<std::string>& env);

// waitpid(pid, WNOHANG) through EINTR: true and the raw status once the child has ended.
bool try_reap(pid_t pid, int& status);
// Blocking waitpid through EINTR.
void reap_blocking(pid_t pid);

// Writes all of `data` through EINTR and short writes; a full non-blocking fd is waited for up to
// a second, then the rest is dropped (a stuck terminal must not stop the supervision).
void write_all(int fd, const char* data, size_t size);

}  // namespace foos::launcher::detail

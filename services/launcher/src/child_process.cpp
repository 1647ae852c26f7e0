#include "child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace foos::launcher::detail {

void Fd::reset(int fd) {
  if (fd_ >= 0) ::close(fd_);  // no retry on EINTR: on Linux the fd is gone either way
  fd_ = fd;
}

namespace {

struct Pipe {
  Fd read;
  Fd write;
};

Pipe make_pipe() {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::system_error(errno, std::generic_category(), "pipe");
  return {Fd(fds[0]), Fd(fds[1])};
}

bool is_executable_file(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

// The PATH search is done here, before fork, so that the child only calls execve (malloc-free
// code between fork and exec, as a multi-threaded parent requires). The child's PATH counts.
std::string resolve_program(const std::string& program, const std::vector<std::string>& env) {
  if (program.find('/') != std::string::npos) return program;
  std::string path = "/usr/local/bin:/usr/bin:/bin";
  for (const auto& e : env)
    if (e.rfind("PATH=", 0) == 0) path = e.substr(5);
  size_t begin = 0;
  while (begin <= path.size()) {
    size_t end = path.find(':', begin);
    if (end == std::string::npos) end = path.size();
    const std::string dir = end > begin ? path.substr(begin, end - begin) : ".";
    const std::string candidate = dir + "/" + program;
    if (is_executable_file(candidate)) return candidate;
    begin = end + 1;
  }
  throw std::system_error(ENOENT, std::generic_category(), "'" + program + "' is not in PATH");
}

void set_nonblocking(int fd) {
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
}

[[noreturn]] void child_fail(int report_fd, int error) {
  ssize_t ignored = ::write(report_fd, &error, sizeof error);
  (void)ignored;
  ::_exit(127);
}

}  // namespace

Child spawn_child(const std::vector<std::string>& argv, const std::vector<std::string>& env) {
  const std::string program = resolve_program(argv.at(0), env);
  std::vector<char*> cargv;
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  std::vector<char*> cenv;
  for (const auto& e : env) cenv.push_back(const_cast<char*>(e.c_str()));
  cenv.push_back(nullptr);

  Pipe out = make_pipe();
  Pipe err = make_pipe();
  Pipe report = make_pipe();  // CLOEXEC: closed by a successful exec, else carries errno
  const pid_t parent = ::getpid();

  const pid_t pid = ::fork();
  if (pid < 0) throw std::system_error(errno, std::generic_category(), "fork");
  if (pid == 0) {
    // Only async-signal-safe calls from here to execve.
    const int rfd = report.write.get();
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);  // the launcher died before prctl
    struct sigaction dfl;
    std::memset(&dfl, 0, sizeof dfl);
    dfl.sa_handler = SIG_DFL;
    for (int s = 1; s < NSIG; ++s) ::sigaction(s, &dfl, nullptr);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull < 0) child_fail(rfd, errno);
    if (::dup2(devnull, 0) < 0 || ::dup2(out.write.get(), 1) < 0 || ::dup2(err.write.get(), 2) < 0)
      child_fail(rfd, errno);
#ifdef SYS_close_range
    // Other descriptors of the launcher (a test's log file, ...) are no business of the child.
    ::syscall(SYS_close_range, 3u, ~0u, 4u /* CLOSE_RANGE_CLOEXEC */);
#endif
    ::execve(program.c_str(), cargv.data(), cenv.data());
    child_fail(rfd, errno);
  }

  ::setpgid(pid, pid);  // also here, so the group exists before anyone signals it
  out.write.reset();
  err.write.reset();
  report.write.reset();
  int error = 0;
  ssize_t n;
  do n = ::read(report.read.get(), &error, sizeof error);
  while (n < 0 && errno == EINTR);
  if (n > 0) {
    reap_blocking(pid);
    throw std::system_error(error, std::generic_category(), "cannot run " + program);
  }

  Child child;
  child.pid = pid;
  set_nonblocking(out.read.get());
  set_nonblocking(err.read.get());
  child.out = std::move(out.read);
  child.err = std::move(err.read);
#ifdef SYS_pidfd_open
  const long pidfd = ::syscall(SYS_pidfd_open, pid, 0);
  if (pidfd >= 0) child.pidfd = Fd(static_cast<int>(pidfd));  // close-on-exec already
#endif
  return child;
}

bool try_reap(pid_t pid, int& status) {
  pid_t r;
  do r = ::waitpid(pid, &status, WNOHANG);
  while (r < 0 && errno == EINTR);
  if (r < 0 && errno == ECHILD) {
    // Reaped behind our back (someone's waitpid(-1)): gone, with an unknown status.
    status = 255 << 8;
    return true;
  }
  return r == pid;
}

void reap_blocking(pid_t pid) {
  int status;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
}

void write_all(int fd, const char* data, size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n > 0) {
      data += n;
      size -= static_cast<size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      pollfd p{fd, POLLOUT, 0};
      int r;
      do r = ::poll(&p, 1, 1000);
      while (r < 0 && errno == EINTR);
      if (r <= 0) return;
    } else {
      return;  // EPIPE and the like: the reader is gone, keep supervising
    }
  }
}

}  // namespace foos::launcher::detail

// What the launcher tests share: a scratch folder, reading a descriptor's file back, and running a
// program as a child of the test with its output in files.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace foos::launcher::test {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// A fresh folder under the system's temp dir, removed with the object.
class ScratchDir {
 public:
  ScratchDir() {
    std::string templ = (std::filesystem::temp_directory_path() / "foos-launcher-XXXXXX").string();
    if (!::mkdtemp(templ.data())) throw std::runtime_error("mkdtemp failed");
    path_ = templ;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name) << text;
    return file(name);
  }

 private:
  std::filesystem::path path_;
};

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A file the launcher writes its output into, read back after run().
class Capture {
 public:
  explicit Capture(const ScratchDir& dir, const std::string& name)
      : path_(dir.file(name)),
        fd_(::open(path_.c_str(), O_CREAT | O_TRUNC | O_WRONLY | O_CLOEXEC, 0644)) {}
  ~Capture() { ::close(fd_); }
  int fd() const { return fd_; }
  std::string text() const { return read_file(path_); }

 private:
  std::string path_;
  int fd_;
};

// A program run as a child of the test, its stdout and stderr in files.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const ScratchDir& dir, const std::string& tag,
        const std::vector<std::string>& env = {})
      : out_(dir.file(tag + ".out")), err_(dir.file(tag + ".err")) {
    pid_ = ::fork();
    if (pid_ == 0) {
      const int o = ::open(out_.c_str(), O_CREAT | O_TRUNC | O_WRONLY, 0644);
      const int e = ::open(err_.c_str(), O_CREAT | O_TRUNC | O_WRONLY, 0644);
      ::dup2(o, 1);
      ::dup2(e, 2);
      for (const auto& kv : env) ::putenv(const_cast<char*>(kv.c_str()));
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execvp(args[0], args.data());
      ::_exit(127);
    }
  }
  ~Child() {
    if (!exited_) {
      ::kill(pid_, SIGKILL);
      wait(10);
    }
  }
  pid_t pid() const { return pid_; }
  // The exit status (128 + signal when killed), or -1 when it has not ended within `timeout_s`.
  int wait(double timeout_s) {
    const auto start = Clock::now();
    while (!exited_) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
      if (seconds_since(start) > timeout_s) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return code_;
  }
  std::string out() const { return read_file(out_); }
  std::string err() const { return read_file(err_); }

 private:
  std::string out_, err_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int code_ = -1;
};

// Waits until `path` exists (and is not empty); false after `timeout_s`.
inline bool wait_for_file(const std::string& path, double timeout_s) {
  const auto start = Clock::now();
  while (seconds_since(start) < timeout_s) {
    std::error_code ec;
    if (std::filesystem::file_size(path, ec) > 0 && !ec) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

// No child of this test process is left, not even a zombie.
inline bool no_children_left() {
  int status;
  return ::waitpid(-1, &status, WNOHANG) < 0 && errno == ECHILD;
}

}  // namespace foos::launcher::test

// Runs a cluster's processes as children: their output relayed line by line behind the process
// name, crashed ones restarted with backoff, all stopped in order on request or when the main
// process ends, and a summary of every process at the end.
#pragma once

#include <unistd.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "foos/launcher/cluster.h"

namespace foos::launcher {

// The delay before restart n (n = 1, 2, ...) is min(initial_s * 2^(n-1), max_s); a run that lasted
// longer than reset_after_s counts as healthy and starts the series (and max_restarts) afresh.
struct Backoff {
  double initial_s = 0.5;
  double max_s = 8.0;
  double reset_after_s = 10.0;
};

// The exit status of a process that refused its configuration (a bad argument or file: every
// service's run_service). Restarting it cannot help: the launcher does not, and ends the
// cluster with this status and the process's name.
inline constexpr int kConfigErrorExit = 2;

// How one run of a process ended.
struct ExitStatus {
  enum class Kind { kNotRun, kExited, kSignaled, kSpawnFailed };
  Kind kind = Kind::kNotRun;
  int code = 0;  // kExited: the exit status; kSignaled: the signal; kSpawnFailed: errno
  std::string describe() const;  // "exit 3", "signal SIGKILL", "could not start: ..."
  // As a shell reports it: the status, 128 + the signal, 127 for a spawn failure.
  int shell_code() const;
  bool success() const { return kind == Kind::kExited && code == 0; }
  bool config_error() const { return kind == Kind::kExited && code == kConfigErrorExit; }
};

// What the launcher does, as it happens (its messages are printed from these).
struct Event {
  enum class Kind {
    kStarted,           // pid
    kExited,            // status, run_s
    kRestartScheduled,  // delay_s, restart (the count including this one)
    kGaveUp,            // max_restarts reached
    kSpawnFailed,       // status (errno), detail
    kSkipped,           // not started, detail says why
    kStopping,          // the whole cluster; detail says why
    kKilled,            // SIGKILL after the grace time (or a second stop request)
  };
  Kind kind = Kind::kStarted;
  std::string process;  // empty for kStopping
  int pid = -1;
  ExitStatus status;
  double time_s = 0;   // since run() began, steady clock
  double run_s = 0;    // kExited: how long that run lasted
  double delay_s = 0;  // kRestartScheduled
  int restart = 0;     // kRestartScheduled
  std::string detail;
};

struct LauncherOptions {
  double grace_s = 3.0;  // after SIGTERM, before SIGKILL
  Backoff backoff;
  int out_fd = STDOUT_FILENO;  // the children's stdout and the launcher's messages
  int err_fd = STDERR_FILENO;  // the children's stderr and the launcher's errors
  bool colour_out = false;     // ANSI colours on out_fd (the CLI: when it is a terminal)
  bool colour_err = false;
  bool quiet = false;  // only the children's output and errors: no messages, no summary
  // Called on run()'s thread for every event, after its message was printed. It may call stop().
  std::function<void(const Event&)> on_event;
};

struct ProcessReport {
  std::string name;
  int pid = -1;  // of the last run, -1 if it never ran
  ExitStatus last;
  int restarts = 0;
  double run_time_s = 0;       // summed over its runs
  bool stopped = false;        // its last run was ended by the launcher (SIGTERM)
  bool killed = false;         // ... and needed SIGKILL
  std::string not_run_reason;  // when it never ran
};

struct LaunchResult {
  // The main process's shell_code() when it ended the cluster; 128 + the signal given to stop();
  // 1 when a process could not be started; otherwise 0 if every process's last run succeeded,
  // else 1.
  int exit_code = 0;
  std::string reason;                    // why the cluster ended
  std::vector<ProcessReport> processes;  // in file order
};

// One line per process: name, pid, how it ended, restarts, run time.
std::string format_summary(const LaunchResult& result);

class Launcher {
 public:
  explicit Launcher(Cluster cluster, LauncherOptions options = {});
  ~Launcher();
  Launcher(const Launcher&) = delete;
  Launcher& operator=(const Launcher&) = delete;

  // Starts the processes and supervises them until the cluster ends; every child has been reaped
  // when it returns. One run() per Launcher, one running per program. While it runs, SIGPIPE is
  // ignored (a closed stdout must not end the supervisor) and an ignored SIGCHLD is set back to
  // default (the exit statuses are needed). Each child runs in its own process group (a Ctrl-C
  // reaches only the launcher, which stops them in order), with stdin on /dev/null, and gets
  // SIGTERM should the thread calling run() die first.
  LaunchResult run();
  // Asks run() to stop the cluster: SIGTERM to every process group, SIGKILL after the grace
  // time; a second call kills at once. `signal` (if not 0) sets the exit code to 128 + signal.
  // Async-signal-safe, callable from any thread, before or during run().
  void stop(int signal = 0) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// While alive, SIGINT, SIGTERM and SIGHUP stop `launcher` instead of killing this process (its
// children, in their own process groups, would be left behind). One at a time.
class StopOnSignals {
 public:
  explicit StopOnSignals(Launcher& launcher);
  ~StopOnSignals();
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  struct Saved;
  std::unique_ptr<Saved> saved_;
};

}  // namespace foos::launcher

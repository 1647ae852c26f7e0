#include "foos/launcher/launcher.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <system_error>

#include "child_process.h"

extern char** environ;

namespace foos::launcher {

using detail::Fd;
using Clock = std::chrono::steady_clock;

namespace {

constexpr size_t kMaxLineBytes = 16 * 1024;  // a longer line is cut, so memory stays bounded
constexpr size_t kReadBytes = 64 * 1024;
constexpr int kReadsPerWakeup = 16;  // a child flooding its pipe must not starve the others
// Without pidfds a child's exit wakes nothing, so the loop looks this often.
constexpr auto kPollCapWithPidfd = std::chrono::milliseconds(250);
constexpr auto kPollCapWithoutPidfd = std::chrono::milliseconds(20);
// After the last process ended, how long output still held by its leftovers is read.
constexpr auto kDrainAfterKill = std::chrono::milliseconds(500);

const char* const kPalette[] = {"\x1b[36m", "\x1b[33m", "\x1b[32m", "\x1b[35m", "\x1b[34m",
                                "\x1b[96m", "\x1b[93m", "\x1b[92m", "\x1b[95m", "\x1b[94m"};
constexpr const char* kReset = "\x1b[0m";
constexpr const char* kBold = "\x1b[1m";

double seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

Clock::duration to_duration(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

Event make_event(Event::Kind kind, std::string process) {
  Event e;
  e.kind = kind;
  e.process = std::move(process);
  return e;
}

std::string format_s(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, s < 10 ? "%.2f s" : "%.1f s", s);
  return buf;
}

std::string signal_name(int sig) {
  if (const char* abbrev = ::sigabbrev_np(sig)) return std::string("SIG") + abbrev;
  return "signal " + std::to_string(sig);
}

void set_env(std::vector<std::string>& env, const std::string& name, const std::string& value) {
  const std::string key = name + "=";
  for (auto& e : env)
    if (e.rfind(key, 0) == 0) {
      e = key + value;
      return;
    }
  env.push_back(key + value);
}

// A process in the launcher's hands. Its report is what the summary shows.
enum class State { kWaiting, kRunning, kBackoff, kDone };

struct Proc {
  ProcessSpec spec;
  State state = State::kWaiting;
  pid_t pid = -1;  // of the current run
  Fd pidfd;
  Clock::time_point started_at;
  Clock::time_point restart_at;  // kBackoff
  double next_delay_s = 0;
  int restarts_in_a_row = 0;
  std::string prefix_out, prefix_err;  // "[name   ] ", coloured or not
  ProcessReport report;
};

// One pipe of one run. It outlives the run when a leftover of the process group still holds it.
struct Stream {
  Fd fd;
  size_t proc;
  pid_t group;  // the run's process group: alive for as long as the pipe is open
  bool is_err;
  std::string partial;
};

}  // namespace

std::string ExitStatus::describe() const {
  switch (kind) {
    case Kind::kNotRun:
      return "not run";
    case Kind::kExited:
      return "exit " + std::to_string(code);
    case Kind::kSignaled:
      return "signal " + signal_name(code);
    case Kind::kSpawnFailed:
      return std::string("could not start (") + std::strerror(code) + ")";
  }
  return "?";
}

int ExitStatus::shell_code() const {
  switch (kind) {
    case Kind::kExited:
      return code;
    case Kind::kSignaled:
      return 128 + code;
    case Kind::kSpawnFailed:
      return 127;
    case Kind::kNotRun:
      return 0;
  }
  return 1;
}

std::string format_summary(const LaunchResult& result) {
  std::vector<std::array<std::string, 5>> rows;
  for (const ProcessReport& p : result.processes) {
    std::string status;
    if (p.last.kind == ExitStatus::Kind::kNotRun)
      status = "not started" + (p.not_run_reason.empty() ? "" : " (" + p.not_run_reason + ")");
    else
      status = p.last.describe() + (p.killed    ? " (killed after the grace time)"
                                    : p.stopped ? " (stopped)"
                                                : "");
    rows.push_back({p.name, p.pid >= 0 ? "pid " + std::to_string(p.pid) : "pid -", status,
                    "restarts " + std::to_string(p.restarts), "ran " + format_s(p.run_time_s)});
  }
  std::array<size_t, 5> width{};
  for (const auto& r : rows)
    for (size_t c = 0; c < r.size(); ++c) width[c] = std::max(width[c], r[c].size());
  std::string out;
  for (const auto& r : rows) {
    std::string line = " ";
    for (size_t c = 0; c < r.size(); ++c) {
      line += " " + r[c];
      if (c + 1 < r.size()) line += std::string(width[c] - r[c].size() + 1, ' ');
    }
    out += line + "\n";
  }
  return out;
}

struct Launcher::Impl {
  Impl(Cluster c, LauncherOptions o) : cluster(std::move(c)), options(std::move(o)) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC | O_NONBLOCK) != 0)
      throw std::system_error(errno, std::generic_category(), "pipe");
    wake_read = Fd(fds[0]);
    wake_write = Fd(fds[1]);
  }

  LaunchResult run();

  // set up
  Cluster cluster;
  LauncherOptions options;
  Fd wake_read, wake_write;  // stop() writes a byte so that poll() wakes
  std::atomic<int> stop_requests{0};
  std::atomic<int> stop_signal{0};
  bool ran = false;

  // state of run()
  std::vector<Proc> procs;
  std::vector<Stream> streams;
  std::vector<std::string> base_env;  // the launcher's environment and the cluster's env
  Clock::time_point t0;
  size_t next_to_start = 0;        // file order
  Clock::time_point last_started;  // of the process before next_to_start
  int stop_requests_seen = 0;
  bool stopping = false;
  Clock::time_point kill_at;                      // when stopping: SIGTERM's grace ends
  bool hurry = false;                             // stop was asked for again
  std::optional<Clock::time_point> linger_until;  // all ended; leftovers still hold output pipes
  std::optional<Clock::time_point> drain_until;   // the leftovers were killed; last reads
  bool leftovers_killed = false;
  std::optional<int> exit_code;
  std::string reason;

  // output
  void write_out(const std::string& s) { detail::write_all(options.out_fd, s.data(), s.size()); }
  void write_err(const std::string& s) { detail::write_all(options.err_fd, s.data(), s.size()); }
  void info(const std::string& text) {
    if (options.quiet) return;
    write_out(options.colour_out ? std::string(kBold) + "foos up:" + kReset + " " + text + "\n"
                                 : "foos up: " + text + "\n");
  }
  void error(const std::string& text) { write_err("foos up: " + text + "\n"); }
  void emit(Event e, const Clock::time_point now);
  void line(const Stream& s, const char* data, size_t size) {
    const Proc& p = procs[s.proc];
    std::string text = (s.is_err ? p.prefix_err : p.prefix_out);
    text.append(data, size);
    text += '\n';
    (s.is_err ? write_err(text) : write_out(text));
  }

  // streams
  bool read_stream(Stream& s, int max_reads);  // false at EOF (the stream is then closed)
  void drain_streams_of(size_t proc, pid_t group);
  void close_stream(Stream& s);

  // process control
  void start(size_t i, Clock::time_point now);
  void start_due(Clock::time_point now, Clock::time_point& wake);
  void on_exit(size_t i, int raw_status, Clock::time_point now);
  void begin_stop(int code, const std::string& why, Clock::time_point now);
  void kill_remaining(Clock::time_point now, const char* why);
  bool all_done() const {
    return std::all_of(procs.begin(), procs.end(),
                       [](const Proc& p) { return p.state == State::kDone; });
  }
  Proc* find(const std::string& name) {
    for (auto& p : procs)
      if (p.spec.name == name) return &p;
    return nullptr;
  }
  void kill_all_now();  // the last resort when run() throws
  void take_stop_requests(Clock::time_point now) {
    const int requests = stop_requests.load();
    if (requests <= stop_requests_seen) return;
    stop_requests_seen = requests;
    const int sig = stop_signal.load();
    if (!stopping)
      begin_stop(sig ? 128 + sig : 0,
                 sig ? "received " + signal_name(sig) : std::string("stop requested"), now);
    else
      kill_at = now, hurry = true;  // asked again: no more grace
  }
};

void Launcher::Impl::emit(Event e, const Clock::time_point now) {
  e.time_s = seconds(now - t0);
  const std::string& n = e.process;
  switch (e.kind) {
    case Event::Kind::kStarted:
      info(n + ": started, pid " + std::to_string(e.pid));
      break;
    case Event::Kind::kExited:
      info(n + ": " + e.status.describe() + " after " + format_s(e.run_s));
      break;
    case Event::Kind::kRestartScheduled:
      info(n + ": restart " + std::to_string(e.restart) + " in " + format_s(e.delay_s));
      break;
    case Event::Kind::kGaveUp:
    case Event::Kind::kSpawnFailed:
    case Event::Kind::kSkipped:
      error(n + ": " + e.detail);
      break;
    case Event::Kind::kStopping:
      info("stopping the cluster: " + e.detail);
      break;
    case Event::Kind::kKilled:
      info(n + ": " + e.detail + ", SIGKILL");
      break;
  }
  if (options.on_event) options.on_event(e);
}

void Launcher::Impl::close_stream(Stream& s) {
  if (!s.partial.empty()) {
    line(s, s.partial.data(), s.partial.size());  // a last line without its newline
    s.partial.clear();
  }
  s.fd.reset();
}

bool Launcher::Impl::read_stream(Stream& s, int max_reads) {
  char buf[kReadBytes];
  for (int r = 0; r < max_reads; ++r) {
    const ssize_t n = ::read(s.fd.get(), buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;
    if (n <= 0) {
      close_stream(s);
      return false;
    }
    const char* data = buf;
    size_t size = static_cast<size_t>(n);
    while (size > 0) {
      const char* nl = static_cast<const char*>(std::memchr(data, '\n', size));
      if (!nl) {
        s.partial.append(data, size);
        if (s.partial.size() >= kMaxLineBytes) {
          line(s, s.partial.data(), s.partial.size());
          s.partial.clear();
        }
        break;
      }
      const size_t len = static_cast<size_t>(nl - data);
      if (s.partial.empty()) {
        line(s, data, len);
      } else {
        s.partial.append(data, len);
        line(s, s.partial.data(), s.partial.size());
        s.partial.clear();
      }
      data = nl + 1;
      size -= len + 1;
    }
  }
  return true;
}

void Launcher::Impl::drain_streams_of(size_t proc, pid_t group) {
  // Its last words come before the message that it ended.
  for (Stream& s : streams)
    if (s.fd && s.proc == proc && s.group == group) read_stream(s, 64);
  std::erase_if(streams, [](const Stream& s) { return !s.fd; });
}

void Launcher::Impl::start(size_t i, Clock::time_point now) {
  Proc& p = procs[i];
  std::vector<std::string> env = base_env;
  for (const auto& [name, value] : p.spec.env) set_env(env, name, value);
  const bool first_run = p.report.pid < 0;
  try {
    detail::Child child = detail::spawn_child(p.spec.command, env);
    p.state = State::kRunning;
    p.pid = child.pid;
    p.pidfd = std::move(child.pidfd);
    p.started_at = now;
    p.report.pid = child.pid;
    p.report.stopped = p.report.killed = false;
    if (!first_run) ++p.report.restarts;
    streams.push_back({std::move(child.out), i, child.pid, false, {}});
    streams.push_back({std::move(child.err), i, child.pid, true, {}});
    Event e = make_event(Event::Kind::kStarted, p.spec.name);
    e.pid = child.pid;
    emit(e, now);
  } catch (const std::system_error& err) {
    p.state = State::kDone;
    p.report.last.kind = ExitStatus::Kind::kSpawnFailed;
    p.report.last.code = err.code().value();
    Event e = make_event(Event::Kind::kSpawnFailed, p.spec.name);
    e.status = p.report.last;
    e.detail = std::string("could not start: ") + err.what();
    emit(e, now);
    begin_stop(1, p.spec.name + " could not be started", now);
  }
}

// Starts, in file order, what is due; `wake` becomes the earliest time something else will be.
void Launcher::Impl::start_due(Clock::time_point now, Clock::time_point& wake) {
  for (size_t i = 0; i < procs.size() && !stopping; ++i)
    if (procs[i].state == State::kBackoff) {
      if (procs[i].restart_at <= now)
        start(i, now);
      else
        wake = std::min(wake, procs[i].restart_at);
    }
  while (next_to_start < procs.size() && !stopping) {
    Proc& p = procs[next_to_start];
    Clock::time_point ready = last_started;
    bool deps_running = true;
    const Proc* ended = nullptr;
    for (const std::string& d : p.spec.depends_on) {
      const Proc* dep = find(d);
      if (!dep) continue;  // validated at load; select_processes drops the ones left out
      if (dep->state == State::kRunning)
        ready = std::max(ready, dep->started_at);
      else if (dep->state == State::kDone)
        ended = dep;
      else
        deps_running = false;  // waiting for its restart
    }
    if (ended) {
      p.state = State::kDone;
      p.report.not_run_reason = "its dependency " + ended->spec.name + " had ended";
      Event e = make_event(Event::Kind::kSkipped, p.spec.name);
      e.detail = "not started: " + p.report.not_run_reason;
      emit(e, now);
      ++next_to_start;
      continue;
    }
    if (!deps_running) return;
    const Clock::time_point due = ready + to_duration(p.spec.start_delay_s);
    if (due > now) {
      wake = std::min(wake, due);
      return;
    }
    const size_t i = next_to_start++;
    start(i, now);
    if (procs[i].state == State::kRunning) last_started = now;
  }
}

void Launcher::Impl::on_exit(size_t i, int raw_status, Clock::time_point now) {
  Proc& p = procs[i];
  drain_streams_of(i, p.pid);
  ExitStatus status;
  status.kind = WIFEXITED(raw_status) ? ExitStatus::Kind::kExited : ExitStatus::Kind::kSignaled;
  status.code = WIFEXITED(raw_status) ? WEXITSTATUS(raw_status) : WTERMSIG(raw_status);
  const double run_s = seconds(now - p.started_at);
  p.report.last = status;
  p.report.run_time_s += run_s;
  p.pidfd.reset();
  // What it started in its group goes with it (when stopping, the group has had SIGTERM).
  if (!stopping) ::kill(-p.pid, SIGTERM);
  const pid_t pid = p.pid;
  p.pid = -1;
  p.state = State::kDone;

  Event e = make_event(Event::Kind::kExited, p.spec.name);
  e.pid = pid;
  e.status = status;
  e.run_s = run_s;
  emit(e, now);
  if (stopping) return;
  if (status.config_error()) {
    begin_stop(status.shell_code(),
               p.spec.name + " refused its configuration (" + status.describe() +
                   "; its output says why): not restarted",
               now);
    return;
  }
  const bool restart = p.spec.restart == RestartPolicy::kAlways ||
                       (p.spec.restart == RestartPolicy::kOnFailure && !status.success());
  const bool exhausted = p.spec.max_restarts >= 0 && p.restarts_in_a_row >= p.spec.max_restarts &&
                         run_s <= options.backoff.reset_after_s;
  if (p.spec.main && (!restart || exhausted)) {
    begin_stop(status.shell_code(),
               "the main process " + p.spec.name + " ended (" + status.describe() + ")", now);
    return;
  }
  if (!restart) return;
  if (run_s > options.backoff.reset_after_s) {
    p.next_delay_s = options.backoff.initial_s;
    p.restarts_in_a_row = 0;
  }
  if (p.spec.max_restarts >= 0 && p.restarts_in_a_row >= p.spec.max_restarts) {
    Event g = make_event(Event::Kind::kGaveUp, p.spec.name);
    g.status = status;
    g.detail = "not restarted again: " + std::to_string(p.restarts_in_a_row) +
               " restarts in a row (max_restarts " + std::to_string(p.spec.max_restarts) + ")";
    emit(g, now);
    return;
  }
  const double delay = p.next_delay_s;
  p.next_delay_s = std::min(2 * delay, options.backoff.max_s);
  ++p.restarts_in_a_row;
  p.state = State::kBackoff;
  p.restart_at = now + to_duration(delay);
  Event r = make_event(Event::Kind::kRestartScheduled, p.spec.name);
  r.status = status;
  r.delay_s = delay;
  r.restart = p.report.restarts + 1;
  emit(r, now);
}

void Launcher::Impl::begin_stop(int code, const std::string& why, Clock::time_point now) {
  if (stopping) return;
  stopping = true;
  exit_code = code;
  reason = why;
  kill_at = now + to_duration(options.grace_s);
  Event e = make_event(Event::Kind::kStopping, "");
  e.detail = why;
  emit(e, now);
  for (Proc& p : procs) {
    if (p.state == State::kRunning) {
      ::kill(-p.pid, SIGTERM);
      p.report.stopped = true;
    } else if (p.state != State::kDone) {
      if (p.state == State::kWaiting) p.report.not_run_reason = "the cluster stopped first";
      p.state = State::kDone;
    }
  }
  // Leftovers of processes that ended earlier, still holding a pipe.
  for (const Stream& s : streams)
    if (s.fd && procs[s.proc].pid != s.group) ::kill(-s.group, SIGTERM);
}

void Launcher::Impl::kill_remaining(Clock::time_point now, const char* why) {
  for (Proc& p : procs)
    if (p.state == State::kRunning && !p.report.killed) {
      ::kill(-p.pid, SIGKILL);
      p.report.killed = true;
      Event e = make_event(Event::Kind::kKilled, p.spec.name);
      e.pid = p.pid;
      e.detail = why;
      emit(e, now);
    }
  // A group whose pipe is still open has a live member, so its id cannot have been reused.
  for (const Stream& s : streams)
    if (s.fd) ::kill(-s.group, SIGKILL);
}

void Launcher::Impl::kill_all_now() {
  for (Proc& p : procs)
    if (p.state == State::kRunning) {
      ::kill(-p.pid, SIGKILL);
      detail::reap_blocking(p.pid);
      p.state = State::kDone;
    }
}

LaunchResult Launcher::Impl::run() {
  if (ran) throw std::logic_error("Launcher::run() may be called once");
  ran = true;
  t0 = Clock::now();
  last_started = t0;
  for (char** e = environ; e && *e; ++e) base_env.emplace_back(*e);
  for (const auto& [name, value] : cluster.env) set_env(base_env, name, value);

  size_t width = 0;
  for (const auto& s : cluster.processes) width = std::max(width, s.name.size());
  for (size_t i = 0; i < cluster.processes.size(); ++i) {
    Proc p;
    p.spec = cluster.processes[i];
    p.next_delay_s = options.backoff.initial_s;
    p.report.name = p.spec.name;
    const std::string tag = "[" + p.spec.name + std::string(width - p.spec.name.size(), ' ') + "]";
    const char* colour = kPalette[i % std::size(kPalette)];
    p.prefix_out = options.colour_out ? colour + tag + kReset + " " : tag + " ";
    p.prefix_err = options.colour_err ? colour + tag + kReset + " " : tag + " ";
    procs.push_back(std::move(p));
  }

  // A reader of our stdout that went away must not kill the launcher and orphan the cluster; an
  // ignored SIGCHLD would have the kernel reap the children and hide their exit statuses.
  struct sigaction ignore = {}, dfl = {}, old_pipe = {}, old_chld = {};
  ignore.sa_handler = SIG_IGN;
  dfl.sa_handler = SIG_DFL;
  ::sigaction(SIGPIPE, &ignore, &old_pipe);
  ::sigaction(SIGCHLD, nullptr, &old_chld);
  if (old_chld.sa_handler == SIG_IGN) ::sigaction(SIGCHLD, &dfl, nullptr);
  struct Restore {
    Impl& impl;
    struct sigaction old_pipe, old_chld;
    bool done = false;
    ~Restore() {
      if (!done) impl.kill_all_now();
      ::sigaction(SIGPIPE, &old_pipe, nullptr);
      ::sigaction(SIGCHLD, &old_chld, nullptr);
    }
  } restore{*this, old_pipe, old_chld};

  info("cluster " + cluster.name + (cluster.file.empty() ? "" : " (" + cluster.file + ")") + ", " +
       std::to_string(procs.size()) + (procs.size() == 1 ? " process" : " processes"));

  std::vector<pollfd> fds;
  std::vector<Stream*> fd_streams;
  while (true) {
    Clock::time_point now = Clock::now();
    take_stop_requests(now);

    bool have_pidfds = true;
    for (const Proc& p : procs)
      if (p.state == State::kRunning && !p.pidfd) have_pidfds = false;
    Clock::time_point wake = now + (have_pidfds ? kPollCapWithPidfd : kPollCapWithoutPidfd);
    if (!stopping) start_due(now, wake);
    if (stopping && !leftovers_killed) {
      if (now >= kill_at) {
        kill_remaining(now, hurry ? "asked again to stop" : "still running after the grace time");
        leftovers_killed = true;
      } else {
        wake = std::min(wake, kill_at);
      }
    }
    if (all_done()) {
      const bool output_open =
          std::any_of(streams.begin(), streams.end(), [](const Stream& s) { return bool(s.fd); });
      if (!output_open) break;
      if (!linger_until) {
        // Leftovers of ended processes hold pipes: they get the grace time, then SIGKILL.
        if (stopping) {
          linger_until = kill_at;
        } else {
          linger_until = now + to_duration(options.grace_s);
          for (const Stream& s : streams)
            if (s.fd) ::kill(-s.group, SIGTERM);
        }
      }
      if (now >= *linger_until) {
        if (!leftovers_killed) kill_remaining(now, "");
        leftovers_killed = true;
        if (!drain_until) drain_until = now + kDrainAfterKill;
      }
      if (drain_until && now >= *drain_until) break;
      wake = std::min(wake, drain_until ? *drain_until : *linger_until);
    }

    fds.clear();
    fd_streams.clear();
    fds.push_back({wake_read.get(), POLLIN, 0});
    for (Stream& s : streams) {
      fds.push_back({s.fd.get(), POLLIN, 0});
      fd_streams.push_back(&s);
    }
    const size_t first_pidfd = fds.size();
    for (const Proc& p : procs)
      if (p.state == State::kRunning && p.pidfd) fds.push_back({p.pidfd.get(), POLLIN, 0});
    const auto timeout_ms =
        std::chrono::ceil<std::chrono::milliseconds>(wake - Clock::now()).count();
    const int ready = ::poll(fds.data(), fds.size(),
                             static_cast<int>(std::clamp<long long>(timeout_ms, 0, 1000)));
    if (ready < 0 && errno != EINTR)
      throw std::system_error(errno, std::generic_category(), "poll");
    if (ready > 0) {
      if (fds[0].revents) {
        char buf[64];
        while (::read(wake_read.get(), buf, sizeof buf) > 0) {
        }
      }
      for (size_t k = 1; k < first_pidfd; ++k)
        if (fds[k].revents) read_stream(*fd_streams[k - 1], kReadsPerWakeup);
      std::erase_if(streams, [](const Stream& s) { return !s.fd; });
    }
    now = Clock::now();
    take_stop_requests(now);  // a stop asked for meanwhile comes before any restart decision
    for (size_t i = 0; i < procs.size(); ++i) {
      int status = 0;
      if (procs[i].state == State::kRunning && detail::try_reap(procs[i].pid, status))
        on_exit(i, status, now);
    }
  }
  for (Stream& s : streams) close_stream(s);
  streams.clear();
  restore.done = true;

  LaunchResult result;
  for (const Proc& p : procs) result.processes.push_back(p.report);
  if (exit_code) {
    result.exit_code = *exit_code;
    result.reason = reason;
  } else {
    const bool all_ok = std::all_of(procs.begin(), procs.end(),
                                    [](const Proc& p) { return p.report.last.success(); });
    result.exit_code = all_ok ? 0 : 1;
    result.reason = all_ok ? "every process ended well" : "every process ended, not all well";
  }
  info(cluster.name + " ended: " + result.reason + "; exit code " +
       std::to_string(result.exit_code));
  if (!options.quiet) write_out(format_summary(result));
  return result;
}

Launcher::Launcher(Cluster cluster, LauncherOptions options)
    : impl_(std::make_unique<Impl>(std::move(cluster), std::move(options))) {}

Launcher::~Launcher() = default;

LaunchResult Launcher::run() {
  return impl_->run();
}

void Launcher::stop(int signal) noexcept {
  const int saved_errno = errno;  // a signal handler must leave errno as it found it
  if (signal) impl_->stop_signal.store(signal);
  impl_->stop_requests.fetch_add(1);
  const char byte = 's';
  ssize_t ignored = ::write(impl_->wake_write.get(), &byte, 1);  // full pipe: a wake-up is pending
  (void)ignored;
  errno = saved_errno;
}

// ---- signals

namespace {

std::atomic<Launcher*> g_stop_target{nullptr};
constexpr int kStopSignals[] = {SIGINT, SIGTERM, SIGHUP};

void stop_handler(int sig) {
  if (Launcher* l = g_stop_target.load()) l->stop(sig);
}

}  // namespace

struct StopOnSignals::Saved {
  struct sigaction old[std::size(kStopSignals)];
};

StopOnSignals::StopOnSignals(Launcher& launcher) : saved_(std::make_unique<Saved>()) {
  Launcher* expected = nullptr;
  if (!g_stop_target.compare_exchange_strong(expected, &launcher))
    throw std::logic_error("StopOnSignals: another one is active");
  struct sigaction sa = {};
  sa.sa_handler = stop_handler;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  for (size_t i = 0; i < std::size(kStopSignals); ++i)
    ::sigaction(kStopSignals[i], &sa, &saved_->old[i]);
}

StopOnSignals::~StopOnSignals() {
  for (size_t i = 0; i < std::size(kStopSignals); ++i)
    ::sigaction(kStopSignals[i], &saved_->old[i], nullptr);
  g_stop_target.store(nullptr);
}

}  // namespace foos::launcher

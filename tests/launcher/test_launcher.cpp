// The launcher with real processes: small sh scripts that print, crash, ignore SIGTERM or end.
// Timings are measured on the steady clock; each test states its tolerance. A launcher is never
// early, so lower bounds are tight (20 ms for clock granularity) and upper bounds leave room for a
// loaded machine.
#include <gtest/gtest.h>
#include <signal.h>

#include <thread>

#include "foos/launcher/launcher.h"
#include "test_util.h"

namespace foos::launcher {
namespace {

using namespace test;

ProcessSpec sh(const std::string& name, const std::string& script,
               RestartPolicy restart = RestartPolicy::kNever) {
  ProcessSpec p;
  p.name = name;
  p.command = {"/bin/sh", "-c", script};
  p.restart = restart;
  return p;
}

Cluster cluster_of(std::vector<ProcessSpec> processes) {
  Cluster c;
  c.name = "test";
  c.processes = std::move(processes);
  return c;
}

// Every event with its time, and the Started/Exited times per process.
struct Recorder {
  std::vector<Event> events;
  std::vector<double> starts(const std::string& name) const {
    return times(name, Event::Kind::kStarted);
  }
  std::vector<double> exits(const std::string& name) const {
    return times(name, Event::Kind::kExited);
  }
  std::vector<double> times(const std::string& name, Event::Kind kind) const {
    std::vector<double> t;
    for (const Event& e : events)
      if (e.process == name && e.kind == kind) t.push_back(e.time_s);
    return t;
  }
  std::vector<double> scheduled_delays(const std::string& name) const {
    std::vector<double> d;
    for (const Event& e : events)
      if (e.process == name && e.kind == Event::Kind::kRestartScheduled) d.push_back(e.delay_s);
    return d;
  }
};

class LauncherTest : public ::testing::Test {
 protected:
  LauncherOptions quiet_options() {
    LauncherOptions o;
    o.out_fd = out.fd();
    o.err_fd = err.fd();
    o.quiet = true;
    o.on_event = [this](const Event& e) {
      rec.events.push_back(e);
      if (on_event) on_event(e);
    };
    return o;
  }
  void TearDown() override { EXPECT_TRUE(no_children_left()) << "a child was left unreaped"; }

  ScratchDir dir;
  Capture out{dir, "out.txt"};
  Capture err{dir, "err.txt"};
  Recorder rec;
  std::function<void(const Event&)> on_event;
};

TEST_F(LauncherTest, PrefixesEveryLineWithThePaddedNameAndFlushesPartialLines) {
  Launcher l(cluster_of({
                 sh("a",
                    "printf 'one\\ntwo\\n'; printf 'hal'; sleep 0.05; printf 'f\\n'; "
                    "printf 'no newline at the end'"),
                 sh("longer", "echo to-stderr >&2; echo to-stdout"),
             }),
             quiet_options());
  const LaunchResult r = l.run();
  EXPECT_EQ(r.exit_code, 0);
  // The two interleave as they come; each one's lines keep their order.
  std::string a_lines, longer_lines;
  std::istringstream lines(out.text());
  for (std::string line; std::getline(lines, line);)
    (line.rfind("[a     ] ", 0) == 0 ? a_lines : longer_lines) += line + "\n";
  EXPECT_EQ(a_lines, "[a     ] one\n[a     ] two\n[a     ] half\n[a     ] no newline at the end\n");
  EXPECT_EQ(longer_lines, "[longer] to-stdout\n");
  EXPECT_EQ(err.text(), "[longer] to-stderr\n");
}

TEST_F(LauncherTest, OutputOfAManyLinesProcessArrivesWholeAndInOrder) {
  Launcher l(
      cluster_of({sh("count", "i=0; while [ $i -lt 2000 ]; do echo line$i; i=$((i+1)); done")}),
      quiet_options());
  l.run();
  std::string expected;
  for (int i = 0; i < 2000; ++i) expected += "[count] line" + std::to_string(i) + "\n";
  EXPECT_EQ(out.text(), expected);
}

// The default backoff: 0.5 s, then 1 s, then 2 s between a crash and the next start. Tolerance:
// each measured delay within [-0.02, +0.25] s of the scheduled one.
TEST_F(LauncherTest, CrashingProcessIsRestartedWithDoublingDelays) {
  Launcher* self = nullptr;
  on_event = [&](const Event& e) {
    if (e.kind == Event::Kind::kStarted && rec.starts("crash").size() == 4) self->stop();
  };
  Launcher l(cluster_of({sh("crash", "exit 3", RestartPolicy::kOnFailure)}), quiet_options());
  self = &l;
  const auto t0 = Clock::now();
  const LaunchResult r = l.run();
  const double total_s = seconds_since(t0);

  EXPECT_EQ(rec.scheduled_delays("crash"), (std::vector<double>{0.5, 1.0, 2.0}));
  const auto starts = rec.starts("crash");
  const auto exits = rec.exits("crash");
  ASSERT_EQ(starts.size(), 4u);
  ASSERT_GE(exits.size(), 3u);
  const double expected[] = {0.5, 1.0, 2.0};
  for (int k = 0; k < 3; ++k) {
    const double gap = starts[k + 1] - exits[k];
    EXPECT_GE(gap, expected[k] - 0.02) << "restart " << k + 1;
    EXPECT_LE(gap, expected[k] + 0.25) << "restart " << k + 1;
  }
  EXPECT_EQ(r.processes[0].restarts, 3);
  EXPECT_LT(total_s, 3.5 + 1.0);  // three restarts within their 3.5 s of backoff
}

// Backoff 0.05 s doubling to a 0.2 s cap; a run longer than 0.8 s resets it. The fifth run sleeps
// 1 s, so the delays are 0.05, 0.1, 0.2, 0.2 (cap), then 0.05 again (reset).
TEST_F(LauncherTest, BackoffIsCappedAndResetByAHealthyRun) {
  const std::string counter = dir.file("runs");
  Launcher* self = nullptr;
  on_event = [&](const Event& e) {
    if (e.kind == Event::Kind::kStarted && rec.starts("flaky").size() == 6) self->stop();
  };
  LauncherOptions o = quiet_options();
  o.backoff = {0.05, 0.2, 0.8};
  Launcher l(
      cluster_of({sh("flaky",
                     "n=$(cat " + counter + " 2>/dev/null || echo 0); n=$((n+1)); echo $n > " +
                         counter + "; if [ $n -eq 5 ]; then sleep 1; fi; exit 1",
                     RestartPolicy::kOnFailure)}),
      o);
  self = &l;
  l.run();
  EXPECT_EQ(rec.scheduled_delays("flaky"), (std::vector<double>{0.05, 0.1, 0.2, 0.2, 0.05}));
  const auto starts = rec.starts("flaky");
  const auto exits = rec.exits("flaky");
  ASSERT_EQ(starts.size(), 6u);
  EXPECT_GE(starts[5] - exits[4], 0.05 - 0.02);
  EXPECT_LE(starts[5] - exits[4], 0.05 + 0.15);
}

TEST_F(LauncherTest, MaxRestartsInARowThenItIsLeftDown) {
  LauncherOptions o = quiet_options();
  o.backoff = {0.01, 0.02, 10};
  ProcessSpec p = sh("crash", "exit 3", RestartPolicy::kOnFailure);
  p.max_restarts = 2;
  Launcher l(cluster_of({p}), o);
  const LaunchResult r = l.run();  // ends by itself: nothing is left to run
  EXPECT_EQ(rec.starts("crash").size(), 3u);
  EXPECT_EQ(rec.times("crash", Event::Kind::kGaveUp).size(), 1u);
  EXPECT_EQ(r.processes[0].restarts, 2);
  EXPECT_EQ(r.processes[0].last.describe(), "exit 3");
  EXPECT_EQ(r.exit_code, 1);
}

TEST_F(LauncherTest, RestartNeverAndOnFailureAfterSuccessAreNotRestarted) {
  const auto t0 = Clock::now();
  Launcher l(cluster_of({sh("never", "exit 3", RestartPolicy::kNever),
                         sh("fine", "exit 0", RestartPolicy::kOnFailure)}),
             quiet_options());
  const LaunchResult r = l.run();
  // Both ended once and nothing was pending, so the launcher ended at once (tolerance 1 s; a
  // restart would have come after 0.5 s and kept it running).
  EXPECT_LT(seconds_since(t0), 1.0);
  EXPECT_EQ(rec.starts("never").size(), 1u);
  EXPECT_EQ(rec.starts("fine").size(), 1u);
  EXPECT_EQ(r.processes[0].restarts, 0);
  EXPECT_EQ(r.exit_code, 1);  // "never" failed
}

// A process that exits 2 refused its configuration (every service's bad argument or file):
// restarting cannot help, so the cluster ends at once with that status, naming it, and the
// other processes are stopped.
TEST_F(LauncherTest, AConfigurationErrorIsNotRestartedAndEndsTheCluster) {
  LauncherOptions o = quiet_options();
  o.backoff = {0.01, 0.02, 10};
  const auto t0 = Clock::now();
  Launcher l(cluster_of({sh("bad", "exit 2", RestartPolicy::kAlways),
                         sh("other", "sleep 30", RestartPolicy::kAlways)}),
             o);
  const LaunchResult r = l.run();
  EXPECT_LT(seconds_since(t0), 5.0);  // not after "other"'s 30 s: the stop ended it
  EXPECT_EQ(rec.starts("bad").size(), 1u);
  EXPECT_TRUE(rec.scheduled_delays("bad").empty());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.reason.find("bad refused its configuration (exit 2"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.processes[1].stopped);
}

TEST_F(LauncherTest, AlwaysRestartsEvenASuccessfulExit) {
  LauncherOptions o = quiet_options();
  o.backoff = {0.01, 0.02, 10};
  Launcher* self = nullptr;
  on_event = [&](const Event& e) {
    if (e.kind == Event::Kind::kStarted && rec.starts("loop").size() == 3) self->stop();
  };
  Launcher l(cluster_of({sh("loop", "exit 0", RestartPolicy::kAlways)}), o);
  self = &l;
  EXPECT_EQ(l.run().processes[0].restarts, 2);
}

// SIGTERM first; a process that ignores it is killed when the grace time (0.4 s) is over.
// Tolerance: run() returns within [0.4 - 0.02, 0.4 + 0.4] s of stop().
TEST_F(LauncherTest, StopTermsThenKillsWhatIgnoresTermAfterTheGraceTime) {
  const std::string ready = dir.file("ready");
  LauncherOptions o = quiet_options();
  o.grace_s = 0.4;
  Launcher l(
      cluster_of({sh("polite", "sleep 30"), sh("stubborn", "trap '' TERM; echo ok > " + ready +
                                                               "; while :; do sleep 0.05; done")}),
      o);
  Clock::time_point stop_at;
  std::thread stopper([&] {
    wait_for_file(ready, 5);
    stop_at = Clock::now();
    l.stop();
  });
  const LaunchResult r = l.run();
  const double stop_s = seconds_since(stop_at);
  stopper.join();
  EXPECT_GE(stop_s, 0.4 - 0.02);
  EXPECT_LE(stop_s, 0.4 + 0.4);
  EXPECT_EQ(r.exit_code, 0);  // stop() without a signal
  EXPECT_EQ(r.processes[0].last.describe(), "signal SIGTERM");
  EXPECT_TRUE(r.processes[0].stopped);
  EXPECT_FALSE(r.processes[0].killed);
  EXPECT_EQ(r.processes[1].last.describe(), "signal SIGKILL");
  EXPECT_TRUE(r.processes[1].killed);
}

// Tolerance: a second stop() ends a 10 s grace time at once (run() returns within 0.5 s).
TEST_F(LauncherTest, SecondStopKillsAtOnce) {
  const std::string ready = dir.file("ready");
  LauncherOptions o = quiet_options();
  o.grace_s = 10;
  Launcher l(cluster_of({sh("stubborn", "trap '' TERM; echo ok > " + ready +
                                            "; while :; do sleep 0.05; done")}),
             o);
  Clock::time_point stop_at;
  std::thread stopper([&] {
    wait_for_file(ready, 5);
    stop_at = Clock::now();
    l.stop(SIGINT);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    l.stop(SIGINT);
  });
  const LaunchResult r = l.run();
  const double stop_s = seconds_since(stop_at);
  stopper.join();
  EXPECT_LT(stop_s, 0.5);
  EXPECT_EQ(r.exit_code, 128 + SIGINT);
  EXPECT_TRUE(r.processes[0].killed);
}

TEST_F(LauncherTest, StopBeforeRunStartsNothing) {
  Launcher l(cluster_of({sh("a", "sleep 30")}), quiet_options());
  l.stop(SIGTERM);
  const LaunchResult r = l.run();
  EXPECT_EQ(r.exit_code, 128 + SIGTERM);
  EXPECT_EQ(r.processes[0].pid, -1);
  EXPECT_EQ(r.processes[0].not_run_reason, "the cluster stopped first");
}

// Tolerance: the cluster ends within 1 s of the main's 0.2 s run.
TEST_F(LauncherTest, MainProcessExitEndsTheClusterWithItsStatus) {
  ProcessSpec main = sh("referee", "sleep 0.2; exit 7");
  main.main = true;
  const auto t0 = Clock::now();
  Launcher l(cluster_of({sh("server", "sleep 30", RestartPolicy::kAlways), main}), quiet_options());
  const LaunchResult r = l.run();
  EXPECT_LT(seconds_since(t0), 1.2);
  EXPECT_EQ(r.exit_code, 7);
  EXPECT_EQ(r.reason, "the main process referee ended (exit 7)");
  EXPECT_TRUE(r.processes[0].stopped);
  EXPECT_EQ(r.processes[0].restarts, 0);
}

// A referee that crashes is restarted (it resumes its match); its clean exit ends the cluster.
// Tolerance: the first restart comes after the 0.5 s backoff, the whole run within 2.5 s.
TEST_F(LauncherTest, MainOnFailureIsRestartedAndItsCleanExitEndsTheCluster) {
  const std::string marker = ::testing::TempDir() + "main_crashed_once";
  std::remove(marker.c_str());
  ProcessSpec main =
      sh("referee",
         "if [ -e " + marker + " ]; then sleep 0.1; exit 0; fi; touch " + marker + "; exit 3",
         RestartPolicy::kOnFailure);
  main.main = true;
  const auto t0 = Clock::now();
  Launcher l(cluster_of({sh("server", "sleep 30", RestartPolicy::kAlways), main}), quiet_options());
  const LaunchResult r = l.run();
  EXPECT_GT(seconds_since(t0), 0.5);
  EXPECT_LT(seconds_since(t0), 2.5);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.processes[1].restarts, 1);
  EXPECT_EQ(r.reason, "the main process referee ended (exit 0)");
}

TEST_F(LauncherTest, MainProcessKilledBySignalGivesTheShellCode) {
  ProcessSpec main = sh("referee", "kill -USR1 $$");
  main.main = true;
  Launcher l(cluster_of({main}), quiet_options());
  EXPECT_EQ(l.run().exit_code, 128 + SIGUSR1);
}

TEST_F(LauncherTest, ProgramThatCannotStartStopsTheCluster) {
  ProcessSpec missing;
  missing.name = "missing";
  missing.command = {dir.file("no-such-program")};
  ProcessSpec not_in_path = missing;
  not_in_path.name = "nopath";
  not_in_path.command = {"foos-no-such-program-in-path"};
  {
    Launcher l(cluster_of({sh("server", "sleep 30"), missing}), quiet_options());
    const LaunchResult r = l.run();
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.processes[1].last.kind, ExitStatus::Kind::kSpawnFailed);
    EXPECT_EQ(r.processes[1].last.code, ENOENT);
    EXPECT_TRUE(r.processes[0].stopped);
    EXPECT_NE(
        err.text().find("missing: could not start: cannot run " + dir.file("no-such-program")),
        std::string::npos)
        << err.text();
  }
  Launcher l(cluster_of({not_in_path}), quiet_options());
  EXPECT_EQ(l.run().processes[0].last.code, ENOENT);
  EXPECT_NE(err.text().find("'foos-no-such-program-in-path' is not in PATH"), std::string::npos);
}

// Tolerance: each start no earlier than its delay (-0.02 s), and within 0.3 s after it.
TEST_F(LauncherTest, StartsInFileOrderAfterTheirDelays) {
  ProcessSpec a = sh("a", "sleep 30");
  ProcessSpec b = sh("b", "sleep 30");
  b.start_delay_s = 0.2;
  ProcessSpec c = sh("c", "sleep 30");
  c.depends_on = {"a"};
  c.start_delay_s = 0.1;
  Launcher* self = nullptr;
  on_event = [&](const Event& e) {
    if (e.kind == Event::Kind::kStarted && e.process == "c") self->stop();
  };
  Launcher l(cluster_of({a, b, c}), quiet_options());
  self = &l;
  l.run();
  const double ta = rec.starts("a").at(0), tb = rec.starts("b").at(0), tc = rec.starts("c").at(0);
  EXPECT_LT(ta, 0.3);
  EXPECT_GE(tb - ta, 0.2 - 0.02);
  EXPECT_LT(tb - ta, 0.2 + 0.3);
  EXPECT_GE(tc - tb, 0.1 - 0.02);  // after b (file order), not only after a
  EXPECT_LT(tc - tb, 0.1 + 0.3);
}

TEST_F(LauncherTest, ProcessWhoseDependencyEndedIsNotStarted) {
  ProcessSpec a = sh("a", "exit 0");
  ProcessSpec b = sh("b", "echo should not run");
  b.depends_on = {"a"};
  b.start_delay_s = 0.3;
  Launcher l(cluster_of({a, b}), quiet_options());
  const LaunchResult r = l.run();
  EXPECT_EQ(r.processes[1].pid, -1);
  EXPECT_EQ(r.processes[1].not_run_reason, "its dependency a had ended");
  EXPECT_EQ(out.text(), "");
  EXPECT_EQ(r.exit_code, 1);
}

// A leader that leaves a background child behind: the child holds the output pipe; the launcher
// ends the rest of the group instead of waiting for it (tolerance: done within 1 s).
TEST_F(LauncherTest, LeftoversOfAnEndedProcessDoNotKeepTheLauncherWaiting) {
  const auto t0 = Clock::now();
  Launcher l(cluster_of({sh("parent", "sleep 30 & echo started; exit 0")}), quiet_options());
  const LaunchResult r = l.run();
  EXPECT_LT(seconds_since(t0), 1.0);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(out.text(), "[parent] started\n");
}

TEST_F(LauncherTest, ChildrenGetTheClusterAndProcessEnvironment) {
  Cluster c = cluster_of({sh("env", "echo $A $B")});
  c.env = {{"A", "cluster"}, {"B", "cluster"}};
  c.processes[0].env = {{"B", "process"}};
  Launcher l(c, quiet_options());
  l.run();
  EXPECT_EQ(out.text(), "[env] cluster process\n");
}

TEST_F(LauncherTest, MessagesAndTheSummaryNameEveryProcess) {
  LauncherOptions o = quiet_options();
  o.quiet = false;
  ProcessSpec main = sh("referee", "sleep 0.1; exit 0");
  main.main = true;
  Launcher l(cluster_of({sh("sim", "sleep 30"), sh("recorder", "exit 4"), main}), o);
  const LaunchResult r = l.run();
  ASSERT_EQ(r.processes.size(), 3u);
  const std::string summary = format_summary(r);
  const std::string o_text = out.text();
  EXPECT_NE(o_text.find(summary), std::string::npos);
  EXPECT_NE(o_text.find("foos up: sim: started, pid "), std::string::npos) << o_text;
  EXPECT_NE(o_text.find("foos up: stopping the cluster: the main process referee ended (exit 0)"),
            std::string::npos);
  std::istringstream lines(summary);
  std::string line;
  for (const ProcessReport& p : r.processes) {
    ASSERT_TRUE(std::getline(lines, line));
    EXPECT_EQ(line.find("  " + p.name + " "), 0u) << line;
    EXPECT_NE(line.find("pid " + std::to_string(p.pid)), std::string::npos) << line;
    EXPECT_NE(line.find("restarts 0"), std::string::npos) << line;
    EXPECT_NE(line.find("ran "), std::string::npos) << line;
  }
  EXPECT_NE(summary.find("signal SIGTERM (stopped)"), std::string::npos) << summary;
  EXPECT_NE(summary.find("exit 4"), std::string::npos) << summary;
}

}  // namespace
}  // namespace foos::launcher

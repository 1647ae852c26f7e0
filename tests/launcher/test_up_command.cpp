// `foos up` as a user runs it: the built binary as a child of the test, its cluster file written
// by the test.
#include <gtest/gtest.h>
#include <signal.h>

#include <cerrno>

#include "test_util.h"

namespace foos::launcher {
namespace {

using namespace test;

// Two processes that write their pid, one of them deaf to SIGTERM; a SIGTERM to `foos up` ends
// both: the deaf one by SIGKILL after --grace-s 0.5. Tolerance: `foos up` exits within
// [0.5 - 0.02, 0.5 + 2.0] s of the signal (the upper bound includes the exit of a binary that
// loads some 250 shared libraries; the launcher's own timing is held tighter in test_launcher).
TEST(FoosUp, SigtermStopsEveryChildAndKillsTheDeafOneAfterTheGraceTime) {
  ScratchDir dir;
  const std::string polite_pid = dir.file("polite.pid"), stubborn_pid = dir.file("stubborn.pid");
  // "$$$$" is "$$" once the launcher has read it: the shell's pid.
  const std::string file = dir.write("cluster.yaml", R"(
cluster:
  name: stop-test
  processes:
    - name: polite
      command: [sh, -c, "echo $$$$ > )" + polite_pid + R"(; exec sleep 30"]
    - name: stubborn
      command: [sh, -c, "trap '' TERM; echo $$$$ > )" + stubborn_pid +
                                                         R"(; while :; do sleep 0.05; done"]
)");
  Child up({FOOS_CLI, "up", file, "--grace-s", "0.5"}, dir, "up");
  ASSERT_TRUE(wait_for_file(polite_pid, 10) && wait_for_file(stubborn_pid, 10)) << up.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // let the trap be set
  const pid_t polite = std::stoi(read_file(polite_pid));
  const pid_t stubborn = std::stoi(read_file(stubborn_pid));

  const auto t0 = Clock::now();
  ::kill(up.pid(), SIGTERM);
  const int code = up.wait(10);
  const double stop_s = seconds_since(t0);
  EXPECT_EQ(code, 128 + SIGTERM);
  EXPECT_GE(stop_s, 0.5 - 0.02);
  EXPECT_LE(stop_s, 0.5 + 2.0);
  // Gone, not zombies: `foos up` reaped them before it ended.
  EXPECT_EQ(::kill(polite, 0), -1);
  EXPECT_EQ(errno, ESRCH);
  EXPECT_EQ(::kill(stubborn, 0), -1);
  EXPECT_EQ(errno, ESRCH);

  const std::string out = up.out();
  EXPECT_NE(out.find("foos up: stopping the cluster: received SIGTERM"), std::string::npos) << out;
  EXPECT_NE(out.find("foos up: stubborn: still running after the grace time, SIGKILL"),
            std::string::npos)
      << out;
  // The summary: one line per process, its name first.
  auto summary_line = [&](const std::string& name) {
    std::istringstream lines(out);
    for (std::string line; std::getline(lines, line);)
      if (line.rfind("  " + name + " ", 0) == 0) return line;
    return std::string();
  };
  const std::string p = summary_line("polite"), s = summary_line("stubborn");
  EXPECT_NE(p.find("pid " + std::to_string(polite) + " "), std::string::npos) << out;
  EXPECT_NE(p.find("signal SIGTERM (stopped)"), std::string::npos) << out;
  EXPECT_NE(p.find("restarts 0"), std::string::npos) << out;
  EXPECT_NE(s.find("pid " + std::to_string(stubborn) + " "), std::string::npos) << out;
  EXPECT_NE(s.find("signal SIGKILL (killed after the grace time)"), std::string::npos) << out;
}

// Gone, or a zombie waiting for whoever adopted it: either way no longer running.
bool ended(pid_t pid) {
  const std::string stat = read_file("/proc/" + std::to_string(pid) + "/stat");
  const size_t paren = stat.rfind(')');
  return stat.empty() || (paren != std::string::npos && stat.substr(paren + 2, 1) == "Z");
}

// Nothing catches a SIGKILL; the children still go (they asked for a SIGTERM on their parent's
// death). Tolerance: the child has ended within 2 s.
TEST(FoosUp, ChildrenDoNotOutliveAKilledLauncher) {
  ScratchDir dir;
  const std::string pid_file = dir.file("child.pid");
  const std::string file = dir.write("orphan.yaml", R"(
cluster:
  processes:
    - name: child
      command: [sh, -c, "echo $$$$ > )" + pid_file + R"(; exec sleep 30"]
)");
  Child up({FOOS_CLI, "up", file}, dir, "up");
  ASSERT_TRUE(wait_for_file(pid_file, 10)) << up.err();
  const pid_t child = std::stoi(read_file(pid_file));
  ::kill(up.pid(), SIGKILL);
  EXPECT_EQ(up.wait(5), 128 + SIGKILL);
  const auto t0 = Clock::now();
  while (!ended(child) && seconds_since(t0) < 2)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_TRUE(ended(child));
  if (!ended(child)) ::kill(child, SIGKILL);
}

TEST(FoosUp, SetOverridesTheFileVarsAndRealtimeSetsTheClock) {
  ScratchDir dir;
  const std::string file = dir.write("say.yaml", R"(
cluster:
  vars: {GREETING: hello, WHO: world}
  processes:
    - name: say
      command: [sh, -c, "echo ${GREETING} ${WHO} ${CLOCK} ${UNSET:-fallback}"]
      main: true
)");
  Child up(
      {FOOS_CLI, "up", "--set", "WHO=foos", file, "--set", "GREETING=bonjour", "--realtime", "-q"},
      dir, "up");
  EXPECT_EQ(up.wait(10), 0) << up.err();
  EXPECT_EQ(up.out(), "[say] bonjour foos realtime fallback\n");

  Child plain({FOOS_CLI, "up", file, "-q"}, dir, "plain");
  EXPECT_EQ(plain.wait(10), 0) << plain.err();
  EXPECT_EQ(plain.out(), "[say] hello world lockstep fallback\n");
}

TEST(FoosUp, DryRunPrintsTheResolvedCommands) {
  ScratchDir dir;
  const std::string file = dir.write("dry.yaml", R"(
cluster:
  name: dry
  processes:
    - {name: sim, command: ["${FOOS_BIN}/foos-sim", --clock, "${CLOCK}"], env: {X: "a b"}}
    - {name: ref, command: [echo], main: true, depends_on: [sim], start_delay_s: 1.5}
)");
  Child up({FOOS_CLI, "up", file, "--dry-run"}, dir, "up");
  EXPECT_EQ(up.wait(10), 0) << up.err();
  const std::string bin = std::filesystem::path(FOOS_CLI).parent_path().string();
  EXPECT_EQ(up.out(),
            "cluster dry (" + file + ")\nsim: X='a b' " + bin +
                "/foos-sim --clock lockstep\n  restart on-failure\nref: echo\n  main (its "
                "exit ends the cluster), depends on sim, start delay 1.5 s\n");
}

// A service given a bad argument exits 2 (a configuration error): the cluster ends with it
// at once instead of restarting it forever.
TEST(FoosUp, AServiceWithABadArgumentEndsTheClusterWithItsError) {
  ScratchDir dir;
  const std::string file = dir.write("bad-arg.yaml", R"(
cluster:
  name: bad-arg
  processes:
    - {name: sim, command: ["${FOOS_BIN}/foos-sim", --clock, sundial], restart: always}
    - {name: other, command: [sleep, "30"], restart: always}
)");
  Child up({FOOS_CLI, "up", file}, dir, "up");
  EXPECT_EQ(up.wait(20), 2) << up.out() << up.err();
  const std::string all = up.out() + up.err();
  EXPECT_NE(all.find("--clock: sundial not in {lockstep,realtime}"), std::string::npos) << all;
  EXPECT_NE(all.find("sim refused its configuration (exit 2"), std::string::npos) << all;
  EXPECT_EQ(all.find("restart 1"), std::string::npos) << all;
}

TEST(FoosUp, MalformedClusterIsRefusedWithTheKeyPath) {
  ScratchDir dir;
  const std::string file = dir.write("bad.yaml", R"(
cluster:
  processes:
    - {name: a, command: [echo]}
    - {name: b, command: [echo], restart: sometimes}
)");
  Child up({FOOS_CLI, "up", file}, dir, "up");
  EXPECT_EQ(up.wait(10), 2);
  EXPECT_EQ(up.err(), "foos up: " + file +
                          ": cluster.processes[1].restart: must be one of never, on-failure, "
                          "always; got 'sometimes'\n");
  EXPECT_EQ(up.out(), "");

  Child bad_set({FOOS_CLI, "up", file, "--set", "NOEQUALS"}, dir, "bad_set");
  EXPECT_EQ(bad_set.wait(10), 2);
  EXPECT_EQ(bad_set.err(), "foos up: --set NOEQUALS: expected NAME=VALUE\n");

  Child missing({FOOS_CLI, "up", dir.file("nope.yaml")}, dir, "missing");
  EXPECT_EQ(missing.wait(10), 2);
  EXPECT_EQ(missing.err(), "foos up: " + dir.file("nope.yaml") + ": cannot open the file\n");
}

TEST(FoosUp, OnlyStartsTheNamedProcesses) {
  ScratchDir dir;
  const std::string file = dir.write("two.yaml", R"(
cluster:
  processes:
    - {name: here, command: [echo, here]}
    - {name: there, command: [echo, there], depends_on: [here]}
)");
  Child up({FOOS_CLI, "up", file, "--only", "there", "-q"}, dir, "up");
  EXPECT_EQ(up.wait(10), 0) << up.err();
  EXPECT_EQ(up.out(), "[there] there\n");
  Child unknown({FOOS_CLI, "up", file, "--only", "here,elsewhere"}, dir, "unknown");
  EXPECT_EQ(unknown.wait(10), 2);
  EXPECT_NE(unknown.err().find("no process 'elsewhere' in cluster two (it has here, there)"),
            std::string::npos)
      << unknown.err();
}

}  // namespace
}  // namespace foos::launcher

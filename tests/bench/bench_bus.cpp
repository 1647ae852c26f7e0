// Transport benchmark over Fast DDS on this machine, printed as a table:
//  1. raw ping-pong round trip between two processes (median, p99),
//  2. the closed control loop sim -> player -> control -> sim in lockstep (median, p99), as a
//     ratio of the raw round trip,
//  3. lockstep decision ticks per second of a table with two controls and two players, next to
//     the in-process rate of the same physics,
//  4. the same for the whole match cluster of the README's main job (deploy/clusters/match.yaml:
//     classic players, referee and recorder too, 7 processes) over the same table time.
// usage: bench_bus [table seconds (default 20)]; internal modes: --pong, --echo-player SIDE.
// With FOOS_SECURITY_DIR set (deploy/security/make-certs.sh makes the bench's identities too)
// every process runs secured: the cost of DDS Security, side by side with a run without.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../support/dds_domain.h"
#include "foos/bus/bus.h"
#include "foos/service/convert.h"
#include "foos/sim2d/step.h"

extern char** environ;
using namespace foos;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

using Ping = bus::Writer<msg::SimControl, msg::SimControlPubSubType>;
using PingReader = bus::Reader<msg::SimControl, msg::SimControlPubSubType>;

pid_t spawn(const std::vector<std::string>& argv, const std::string& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ) != 0) {
    std::fprintf(stderr, "bench_bus: cannot start %s\n", args[0]);
    std::exit(1);
  }
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

std::string self_exe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  return std::string(buf, n > 0 ? n : 0);
}

double pct(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
}

int pong() {
  bus::Participant p("bench-pong");
  Ping out(p, "foos/bench/pong");
  PingReader in(p, "foos/bench/ping", [&](msg::SimControl&& m) { out.write(m); });
  while (!bus::Shutdown::wait_for(100ms)) {
  }
  return 0;
}

int echo_player(const std::string& side_name) {
  const int side = side_name == "home" ? 0 : 1;
  bus::Participant p("bench-player." + side_name);
  bus::Writer<msg::RodCommands, msg::RodCommandsPubSubType> commands(p,
                                                                     bus::rod_command_topic(side));
  bus::Writer<msg::SimControl, msg::SimControlPubSubType> control(p, bus::kSimControlTopic);
  msg::SimControl reg;
  reg.table_id("bench");
  reg.agent_id("bench-player." + side_name);
  reg.role(1);
  reg.side(static_cast<uint8_t>(side));
  reg.period_ticks(2);
  // Answers on the reader's thread, as foos-opponent does.
  bus::Reader<msg::TableState, msg::TableStatePubSubType> reader(
      p, bus::kTableStateTopic, [&](msg::TableState&& s) {
        if (s.tick() % 2 != 0) return;
        msg::RodCommands c;
        c.table_id("bench");
        c.agent_id(reg.agent_id());
        c.tick(s.tick());
        for (int role = 0; role < 4; ++role) {
          control::RodCommand rc;
          rc.mode = control::Mode::Target;
          rc.lateral = 0.5 * std::sin(s.time_s() * 3 + role);
          rc.rotary = 0.3 * std::cos(s.time_s() * 2 + role);
          c.rods().push_back(service::encode(role, rc));
        }
        commands.write(c);
      });
  control.write(reg);
  while (!bus::Shutdown::wait_for(100ms)) {
  }
  return 0;
}

struct PingResult {
  double median_us, p99_us;
  size_t n;
};

PingResult ping(const std::string& log_dir) {
  const pid_t child = spawn({self_exe(), "--pong"}, log_dir + "/bench_pong.log");
  bus::Participant p("bench-ping");
  Ping out(p, "foos/bench/ping");
  bus::Mailbox<msg::SimControl> replies;
  PingReader in(p, "foos/bench/pong", [&](msg::SimControl&& m) { replies.push(std::move(m)); });
  out.wait_for_readers(1, 10s);
  in.wait_for_writers(1, 10s);
  std::this_thread::sleep_for(200ms);
  std::vector<double> rtt;
  msg::SimControl m, r;
  m.table_id("bench");
  for (uint64_t i = 0; i < 5200; ++i) {
    m.tick(i);
    const auto t0 = Clock::now();
    out.write(m);
    while (replies.pop(r, 1s) && r.tick() != i) {
    }
    if (i >= 200)
      rtt.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  kill(child, SIGTERM);
  waitpid(child, nullptr, 0);
  return {pct(rtt, 0.5), pct(rtt, 0.99), rtt.size()};
}

struct LockstepStats {
  bool ok = false;
  double ticks = 0, decisions = 0, dmed = 0, dp99 = 0, tmed = 0, tp99 = 0;
  size_t dn = 0, tn = 0;
};

// The simulator's "lockstep:" line in a log (foos-sim's own, or a cluster's with prefixes).
LockstepStats lockstep_stats(const std::string& log) {
  std::ifstream in(log);
  std::string line, stats;
  while (std::getline(in, line))
    if (const size_t at = line.find("foos-sim: lockstep:"); at != std::string::npos)
      stats = line.substr(at);
  LockstepStats s;
  s.ok = std::sscanf(stats.c_str(),
                     "foos-sim: lockstep: %lf ticks/s, %lf decision ticks/s; wait per decision "
                     "tick median %lf us p99 %lf us (n %zu); per other tick median %lf us p99 %lf "
                     "us (n %zu)",
                     &s.ticks, &s.decisions, &s.dmed, &s.dp99, &s.dn, &s.tmed, &s.tp99, &s.tn) == 8;
  if (!s.ok) std::fprintf(stderr, "bench_bus: no lockstep line in %s\n", log.c_str());
  return s;
}

double in_process_decisions_per_s() {
  const sim2d::TableModel m = sim2d::build_model(sim2d::TableConfig::defaults());
  sim2d::TableState s = sim2d::initial_state(m);
  sim2d::place_ball(s, 0.0, 0.1, 2.0, 1.0);
  const sim2d::MotorCommands c = sim2d::hold_all();
  uint64_t decisions = 0;
  const auto t0 = Clock::now();
  while (Clock::now() - t0 < 2s) {
    for (int i = 0; i < 20; ++i) sim2d::step(m, s, c);
    ++decisions;
    if (!s.ball.in_play) sim2d::place_ball(s, 0.0, 0.1, 2.0, 1.0);
  }
  return decisions / std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--pong") return bus::Shutdown::install(), pong();
  if (argc > 2 && std::string(argv[1]) == "--echo-player")
    return bus::Shutdown::install(), echo_player(argv[2]);
  const double table_s = argc > 1 ? std::atof(argv[1]) : 20.0;
  if (!(table_s > 0)) return std::fprintf(stderr, "usage: bench_bus [table seconds > 0]\n"), 2;
  if (!std::getenv("FASTDDS_DEFAULT_PROFILES_FILE"))
    setenv("FASTDDS_DEFAULT_PROFILES_FILE", FOOS_DDS_PROFILE, 1);
  if (!std::getenv("FOOS_DOMAIN")) foos::testing::use_claimed_domain();
  const std::string logs = "/tmp";
  bus::Shutdown::install();

  const PingResult raw = ping(logs);

  const std::string bin = FOOS_BIN_DIR;
  std::vector<pid_t> agents;
  for (const char* side : {"home", "away"}) {
    agents.push_back(spawn({bin + "/foos-control", "--table-id", "bench", "--side", side},
                           logs + "/bench_control_" + side + ".log"));
    agents.push_back(
        spawn({self_exe(), "--echo-player", side}, logs + "/bench_player_" + side + ".log"));
  }
  std::this_thread::sleep_for(1s);  // the players register with the controls before tick 0
  const std::string sim_log = logs + "/bench_sim.log";
  const pid_t sim = spawn({bin + "/foos-sim", "--table-id", "bench", "--wait-agents", "2",
                           "--serve", "--duration-s", std::to_string(table_s)},
                          sim_log);
  waitpid(sim, nullptr, 0);
  for (pid_t a : agents) kill(a, SIGTERM);
  for (pid_t a : agents) waitpid(a, nullptr, 0);

  const LockstepStats table = lockstep_stats(sim_log);
  if (!table.ok) return 1;
  const double decisions = table.decisions, dmed = table.dmed, dp99 = table.dp99, tmed = table.tmed,
               tp99 = table.tp99;
  const size_t dn = table.dn, tn = table.tn;

  // The whole match cluster, as the main job runs it.
  const std::string match_log = logs + "/bench_match.log";
  const pid_t up =
      spawn({bin + "/foos", "up", std::string(FOOS_SOURCE_DIR) + "/deploy/clusters/match.yaml",
             "--set", "OUT=" + logs + "/bench_match", "--set", "FIRST_TO=0", "--set",
             "TIME_LIMIT_S=" + std::to_string(table_s), "--set", "TABLE_ID=bench"},
            match_log);
  waitpid(up, nullptr, 0);
  const LockstepStats match = lockstep_stats(match_log);
  if (!match.ok) return 1;
  const double in_proc = in_process_decisions_per_s();
  const char* secured = std::getenv("FOOS_SECURITY_DIR");
  std::printf("bus: %s\n",
              secured && *secured
                  ? (std::string("secured (FOOS_SECURITY_DIR=") + secured + ")").c_str()
                  : "unsecured (set FOOS_SECURITY_DIR to measure DDS Security)");
  std::printf("%-58s %12s %12s %10s\n", "case", "median", "p99", "ratio");
  std::printf("%-58s %10.1f us %10.1f us %10s\n", "raw DDS ping-pong round trip, 2 processes",
              raw.median_us, raw.p99_us, "1.00");
  std::printf("%-58s %10.1f us %10.1f us %10.2f\n",
              "closed loop sim -> player -> control -> sim (decision tick)", dmed, dp99,
              dmed / raw.median_us);
  std::printf("%-58s %10.1f us %10.1f us %10.2f\n", "control tick sim -> control -> sim", tmed,
              tp99, tmed / raw.median_us);
  std::printf("%-58s %12.0f %12s %10s\n",
              "lockstep decision ticks/s over DDS (2 controls, 2 players)", decisions, "", "");
  std::printf("%-58s %12.0f %12s %10.3f\n", "in-process decision ticks/s (20 physics steps each)",
              in_proc, "", decisions / in_proc);
  std::printf("%-58s %12.1f\n", "lockstep speed, x real time (50 Hz decisions)", decisions / 50.0);
  std::printf("%-58s %12.0f %12s %10.3f\n",
              "whole match cluster (+ classic players, referee, recorder)", match.decisions, "",
              match.decisions / in_proc);
  std::printf("%-58s %10.1f us %10.1f us %10.2f\n", "  its decision tick wait", match.dmed,
              match.dp99, match.dmed / raw.median_us);
  std::printf(
      "(%zu pings, %zu decision ticks, %zu control ticks; 10 physics steps per control tick)\n",
      raw.n, dn, tn);
  return 0;
}

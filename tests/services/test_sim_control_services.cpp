// foos-sim and foos-control as real processes on real DDS (loopback, a private domain per test):
// bad input is dropped, counted and never obeyed; tables sharing a domain stay apart; a killed
// control's rods hold within the watchdog time.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <map>
#include <mutex>

#include "child_process.h"
#include "foos/bus/bus.h"
#include "foos/service/convert.h"
#include "foos/service/validate.h"

namespace foos {
namespace {

using namespace std::chrono_literals;
using testing::bin;
using testing::ChildProcess;
using testing::eventually;

// The test's own view of the bus: the last table state per table, the last diagnostics per
// process, and writers for what agents send.
class Bus {
 public:
  bus::Participant p{"test"};
  std::mutex mutex;
  std::map<std::string, msg::TableState> states;
  std::map<std::string, msg::Diagnostics> diagnostics;
  std::vector<msg::TableState> history;  // of table "t1"
  bus::Reader<msg::TableState, msg::TableStatePubSubType> state_reader{
      p, bus::kTableStateTopic, [this](msg::TableState&& m) {
        std::lock_guard l(mutex);
        if (m.table_id() == "t1") history.push_back(m);
        states[m.table_id()] = std::move(m);
      }};
  bus::Reader<msg::Diagnostics, msg::DiagnosticsPubSubType> diag_reader{
      p, bus::kDiagnosticsTopic, [this](msg::Diagnostics&& m) {
        std::lock_guard l(mutex);
        diagnostics[m.process() + "@" + m.table_id()] = std::move(m);
      }};
  // The home side's motor commands.
  bus::Writer<msg::MotorCommand, msg::MotorCommandPubSubType> motor{p, bus::motor_command_topic(0)};
  bus::Writer<msg::RodCommands, msg::RodCommandsPubSubType> home_commands{
      p, bus::rod_command_topic(0)};
  bus::Writer<msg::SimControl, msg::SimControlPubSubType> sim_control{p, bus::kSimControlTopic};
  // A player's acks (resets: the only action a player may take).
  bus::Writer<msg::SimControl, msg::SimControlPubSubType> acks{p, bus::kPlayerAckTopic};

  std::optional<msg::TableState> state(const std::string& table) {
    std::lock_guard l(mutex);
    auto it = states.find(table);
    if (it == states.end()) return std::nullopt;
    return it->second;
  }
  uint64_t dropped(const std::string& process_at_table) {
    std::lock_guard l(mutex);
    auto it = diagnostics.find(process_at_table);
    return it == diagnostics.end() ? 0 : it->second.dropped();
  }
  // What the process's guard of `topic` refused of `kind`, or with kind "foreign" its count of
  // other tables' samples (diagnostics' guards).
  uint64_t guarded(const std::string& process_at_table, const std::string& topic,
                   const std::string& kind) {
    std::lock_guard l(mutex);
    auto it = diagnostics.find(process_at_table);
    if (it == diagnostics.end()) return 0;
    for (const msg::TopicGuard& g : it->second.guards()) {
      if (g.topic() != topic) continue;
      if (kind == "foreign") return g.foreign();
      for (const msg::DropKind& k : g.dropped())
        if (k.kind() == kind) return k.count();
    }
    return 0;
  }
};

msg::MotorCommand motor(const std::string& table, int side, float lateral_u, int rod = 3) {
  msg::MotorCommand m;
  m.table_id(table);
  m.side(static_cast<uint8_t>(side));
  for (auto& r : m.rods()) {
    r.lateral().hold(true);
    r.rotary().hold(true);
  }
  m.rods()[rod].lateral().hold(false);
  m.rods()[rod].lateral().u(lateral_u);
  return m;
}

msg::RodCommands rod_command(const std::string& table, int role, int mode, double lateral,
                             double rotary = 0, uint64_t tick = 0) {
  msg::RodCommands m;
  m.table_id(table);
  m.agent_id("test-player");
  m.tick(tick);
  msg::RodCommand c;
  c.role(static_cast<uint8_t>(role));
  c.mode(static_cast<uint8_t>(mode));
  c.lateral(lateral);
  c.rotary(rotary);
  m.rods().push_back(c);
  return m;
}

class Services : public ::testing::Test {
 protected:
  void SetUp() override { testing::use_private_domain(); }
  std::string log(const std::string& name) { return ::testing::TempDir() + name + ".log"; }
};

TEST_F(Services, BadMotorCommandsAreDroppedCountedAndNeverObeyed) {
  ChildProcess sim({bin("foos-sim"), "--table-id", "t1", "--clock", "realtime"},
                   log("sim_bad_motor"));
  Bus b;
  ASSERT_TRUE(eventually([&] { return b.state("t1").has_value(); })) << sim.output();
  ASSERT_TRUE(b.motor.wait_for_readers(1, 5000ms));
  const float nan = std::nanf(""), inf = INFINITY;
  b.motor.write(motor("t1", 0, nan));
  b.motor.write(motor("t1", 0, inf));
  b.motor.write(motor("t1", 0, 1.5f));
  b.motor.write(motor("t1", 7, 0.5f));
  b.motor.write(motor("t1", 1, 0.5f));  // the away side's, on home's topic
  b.motor.write(motor("elsewhere", 0, 0.5f));
  // Five bad samples: five drops in the simulator's diagnostics (published once a second),
  // refused by its guard: four as commands it cannot obey, the other side's as inconsistent
  // with the topic; another table's is foreign, not a fault.
  const std::string topic = bus::motor_command_topic(0);
  EXPECT_TRUE(eventually([&] { return b.dropped("foos-sim@t1") == 5; }, 5s))
      << b.dropped("foos-sim@t1");
  EXPECT_EQ(b.guarded("foos-sim@t1", topic, "command not obeyable"), 4u);
  EXPECT_EQ(b.guarded("foos-sim@t1", topic, "inconsistent"), 1u);
  EXPECT_TRUE(eventually([&] { return b.guarded("foos-sim@t1", topic, "foreign") == 1; }, 5s));
  const msg::TableState s = *b.state("t1");
  for (const auto& rod : s.rods()) EXPECT_EQ(rod.lateral().position(), 0.0);
  EXPECT_TRUE(sim.running());
  sim.kill(SIGTERM);
  EXPECT_EQ(sim.wait(), 0) << sim.output();
  EXPECT_NE(sim.output().find("dropped 5 samples"), std::string::npos) << sim.output();
}

TEST_F(Services, BadRodCommandsAreDroppedByControlAndGoodOnesObeyed) {
  ChildProcess sim({bin("foos-sim"), "--table-id", "t1", "--clock", "realtime"},
                   log("sim_bad_rod"));
  ChildProcess control({bin("foos-control"), "--table-id", "t1", "--side", "home"},
                       log("control_bad_rod"));
  Bus b;
  ASSERT_TRUE(eventually([&] { return b.state("t1").has_value(); })) << sim.output();
  ASSERT_TRUE(b.home_commands.wait_for_readers(1, 5000ms)) << control.output();
  b.home_commands.write(rod_command("t1", 7, 1, 0.5));           // no such rod
  b.home_commands.write(rod_command("t1", 3, 9, 0.5));           // no such mode
  b.home_commands.write(rod_command("t1", 3, 1, std::nan("")));  // power NaN
  b.home_commands.write(rod_command("t1", 3, 2, 2.0));           // discrete 2
  b.home_commands.write(rod_command("t1", 3, 3, 1.5, 0.0));      // target beyond travel
  b.home_commands.write(rod_command("other", 3, 1, 0.5));        // another table
  // Five refused by the control's guard, as commands no rod can obey; the other table's is
  // foreign.
  EXPECT_TRUE(eventually([&] { return b.dropped("foos-control.home@t1") == 5; }, 5s))
      << b.dropped("foos-control.home@t1") << "\n"
      << control.output();
  const std::string topic = bus::rod_command_topic(0);
  EXPECT_EQ(b.guarded("foos-control.home@t1", topic, "command not obeyable"), 5u);
  EXPECT_TRUE(
      eventually([&] { return b.guarded("foos-control.home@t1", topic, "foreign") == 1; }, 5s));
  const double x0 = b.state("t1")->rods()[3].lateral().position();
  EXPECT_EQ(x0, 0.0);
  // A good one moves the attack rod (0.3 of 3.5 m/s for 0.1 s: ~0.1 m, travel-limited).
  for (int i = 0; i < 10; ++i)
    b.home_commands.write(rod_command("t1", 3, 1, 0.3)), std::this_thread::sleep_for(10ms);
  EXPECT_TRUE(eventually([&] { return b.state("t1")->rods()[3].lateral().position() > 0.02; }, 3s));
  control.kill(SIGTERM);
  EXPECT_EQ(control.wait(), 0) << control.output();
}

TEST_F(Services, TwoTablesInOneDomainDoNotSeeEachOthersCommands) {
  ChildProcess a({bin("foos-sim"), "--table-id", "t-a", "--clock", "realtime"}, log("sim_a"));
  ChildProcess c({bin("foos-sim"), "--table-id", "t-b", "--clock", "realtime"}, log("sim_b"));
  Bus b;
  ASSERT_TRUE(eventually([&] { return b.state("t-a").has_value() && b.state("t-b").has_value(); }));
  ASSERT_TRUE(b.motor.wait_for_readers(2, 5000ms));
  for (int i = 0; i < 30; ++i)
    b.motor.write(motor("t-a", 0, 0.5f)), std::this_thread::sleep_for(10ms);
  EXPECT_TRUE(
      eventually([&] { return b.state("t-a")->rods()[3].lateral().position() > 0.02; }, 3s));
  EXPECT_EQ(b.state("t-b")->rods()[3].lateral().position(), 0.0);
  // t-b's guard counted t-a's commands as another table's, not as faults.
  EXPECT_TRUE(eventually(
      [&] { return b.guarded("foos-sim@t-b", bus::motor_command_topic(0), "foreign") >= 30; }, 3s))
      << b.guarded("foos-sim@t-b", bus::motor_command_topic(0), "foreign");
  EXPECT_EQ(b.dropped("foos-sim@t-b"), 0u);
}

// Two writers of one side's motor commands (a second control started by mistake, a stale
// one): only the stronger drives the rods (OWNERSHIP EXCLUSIVE, qos.h); the weaker's commands,
// written as often, move nothing. Once the stronger is gone, the weaker takes over.
TEST_F(Services, OnlyTheStrongestWriterOfASidesMotorCommandsDrivesItsRods) {
  ChildProcess sim({bin("foos-sim"), "--table-id", "t1", "--clock", "realtime"}, log("sim_own"));
  Bus b;
  ASSERT_TRUE(eventually([&] { return b.state("t1").has_value(); })) << sim.output();
  using MotorWriter = bus::Writer<msg::MotorCommand, msg::MotorCommandPubSubType>;
  auto strong = std::make_unique<MotorWriter>(b.p, bus::motor_command_topic(0), 20);
  auto weak = std::make_unique<MotorWriter>(b.p, bus::motor_command_topic(0), 10);
  ASSERT_TRUE(strong->wait_for_readers(1, 5000ms));
  ASSERT_TRUE(weak->wait_for_readers(1, 5000ms));
  auto lateral = [&] { return b.state("t1")->rods()[3].lateral().position(); };
  double lowest = 0;
  for (int i = 0; i < 40; ++i) {
    strong->write(motor("t1", 0, 0.5f));
    weak->write(motor("t1", 0, -0.5f));
    std::this_thread::sleep_for(10ms);
    lowest = std::min(lowest, lateral());
  }
  EXPECT_GT(lateral(), 0.02) << sim.output();
  EXPECT_GE(lowest, 0.0);  // never one step the weaker's way
  const double before = lateral();
  strong.reset();  // its writer deleted: the weaker owns the side now
  ASSERT_TRUE(eventually(
      [&] {
        weak->write(motor("t1", 0, -0.5f));
        return lateral() < before - 0.02;
      },
      3s))
      << sim.output();
}

TEST_F(Services, KilledControlsRodsHoldWithinTheWatchdogTime) {
  ChildProcess sim({bin("foos-sim"), "--table-id", "t1", "--clock", "lockstep",
                    "--lockstep-timeout-s", "0.5", "--wait-agents", "2"},
                   log("sim_kill"));
  ChildProcess home({bin("foos-control"), "--table-id", "t1", "--side", "home"},
                    log("control_kill_home"));
  ChildProcess away({bin("foos-control"), "--table-id", "t1", "--side", "away"},
                    log("control_kill_away"));
  Bus b;
  ASSERT_TRUE(b.home_commands.wait_for_readers(1, 5000ms));
  // A lockstep player for home: it answers every 2nd tick (each decision), sliding the attack rod
  // back and forth (0.35 m/s for 0.2 s each way: well inside the travel, so the rod never holds on
  // its own).
  msg::SimControl reg;
  reg.table_id("t1");
  reg.agent_id("test-player");
  reg.kind(0);
  reg.role(1);
  reg.side(0);
  reg.period_ticks(2);
  b.sim_control.write(reg);
  std::atomic<bool> stop{false};
  std::thread player([&] {
    uint64_t answered = UINT64_MAX;
    while (!stop) {
      auto s = b.state("t1");
      if (s && s->tick() % 2 == 0 && s->tick() != answered) {
        answered = s->tick();
        b.home_commands.write(
            rod_command("t1", 3, 1, (s->tick() / 20) % 2 ? 0.1 : -0.1, 0, s->tick()));
      }
      std::this_thread::sleep_for(50us);
    }
  });
  struct StopOnExit {  // also when an assertion returns early: no joinable thread destroyed
    std::atomic<bool>& stop;
    std::thread& thread;
    ~StopOnExit() {
      stop = true;
      if (thread.joinable()) thread.join();
    }
  } stop_player{stop, player};
  // Let the match run 2 s of table time with the rod moving, then kill the home control. The
  // rod is driven in a state after 2 s: on a loaded machine the player can miss the simulator's
  // 0.5 s lockstep wait, the table goes on without its command and the watchdog holds the rod
  // until the next one, so one sample may show it holding.
  ASSERT_TRUE(eventually(
      [&] {
        auto s = b.state("t1");
        return s && s->time_s() > 2.0 && !s->rods()[3].lateral().holding();
      },
      20s))
      << sim.output();
  home.kill(SIGKILL);
  home.wait();
  ASSERT_TRUE(eventually(
      [&] {
        auto s = b.state("t1");
        return s && s->rods()[3].lateral().holding() && s->rods()[3].lateral().velocity() == 0;
      },
      10s));
  stop = true;
  player.join();
  // In table time: from the last state with the rod driven to the first with it holding.
  std::lock_guard l(b.mutex);
  double last_driven = 0, first_held = 0;
  for (const auto& s : b.history)
    if (!s.rods()[3].lateral().holding()) last_driven = s.time_s();
  for (const auto& s : b.history)
    if (s.rods()[3].lateral().holding() && s.time_s() > last_driven) {
      first_held = s.time_s();
      break;
    }
  // The simulator's motor watchdog (0.05 s) plus the actuation latency (0.01 s) and a tick.
  EXPECT_GT(first_held, 2.0);
  EXPECT_LE(first_held - last_driven, 0.05 + 0.01 + 0.010 + 1e-9)
      << first_held << " " << last_driven;
  EXPECT_TRUE(sim.running()) << "the simulator must go on without the dead control";
}

// A reader killed without a goodbye (here a referee's, on the reliable keep-all table state)
// is unmatched a few seconds later (the participant lease), and the writer's history outlasts
// it: a table writing 2,500 states a second (a lockstep table: 1,000-2,100) never waits on it.
// With Fast DDS's own 20 s lease the 5,000-sample history filled after 2.5 s and every later
// write blocked a second and failed, stalling a lockstep match
// (Match.KilledRefereeIsRestartedAndTheScoreIsKept); with the 3 s lease and that history a write
// still blocked 0.98 s.
TEST_F(Services, KilledReaderIsUnmatchedWithinTheLeaseAndNeverBlocksTheTableState) {
  const std::string state_file = ::testing::TempDir() + "referee-lease.state";
  ChildProcess referee(
      {bin("foos-referee"), "--table-id", "t1", "--fresh", "--state-file", state_file},
      log("referee_lease"));
  bus::Participant p{"test-table"};
  bus::Writer<msg::TableState, msg::TableStatePubSubType> writer{p, bus::kTableStateTopic};
  ASSERT_TRUE(writer.wait_for_readers(1, 10000ms)) << referee.output();
  referee.kill(SIGKILL);
  referee.wait();
  msg::TableState s;
  s.table_id("t0");     // not the referee's table: it would only ack it
  const int n = 22500;  // 9 s at 2,500 states/s
  int failed = 0;
  double unmatched_s = -1, slowest_write_s = 0;
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  for (int i = 0; i < n; ++i) {
    s.tick(static_cast<uint64_t>(i));
    s.time_s(0.01 * i);
    const auto before = Clock::now();
    if (!writer.write(s)) ++failed;
    const auto after = Clock::now();
    slowest_write_s =
        std::max(slowest_write_s, std::chrono::duration<double>(after - before).count());
    if (unmatched_s < 0 && writer.matched() == 0)
      unmatched_s = std::chrono::duration<double>(after - start).count();
    std::this_thread::sleep_until(start + std::chrono::microseconds(400) * (i + 1));
  }
  EXPECT_EQ(failed, 0);
  // The slowest write, while the dead reader is still matched: 0.09-0.15 s on a quiet machine
  // (8 runs), 0.185 s in a CI run with a second test on the two cores. A write blocked on a full
  // history waits the writer's max_blocking_time, 1 s (with 5,000 samples: 0.98 s).
  EXPECT_LT(slowest_write_s, 0.5) << "a write waited on the dead reader (unmatched after "
                                  << unmatched_s << " s)";
  ASSERT_GT(unmatched_s, 0) << "the dead reader was never unmatched";
  // Fast DDS 2.9 found the dead participant 3.1-4.9 s after the kill in 16 of 18 runs, 6.9 s
  // once, and 10.3 s once in a run at 3,000 states/s whose writes were already blocking (its
  // writer checked the match only between writes): the 3 s lease, counted from the last
  // announcement (up to 1 s before the kill), and the lease check's own period.
  EXPECT_LT(unmatched_s, 2 * bus::kLeaseS + 1.5);
}

TEST_F(Services, ResetPutsTheTableInTheGivenState) {
  ChildProcess sim({bin("foos-sim"), "--table-id", "t1", "--clock", "realtime"}, log("sim_reset"));
  Bus b;
  ASSERT_TRUE(eventually([&] { return b.state("t1").has_value(); })) << sim.output();
  ASSERT_TRUE(b.acks.wait_for_readers(1, 5000ms));
  msg::SimControl c;
  c.table_id("t1");
  c.agent_id("experiment");
  c.kind(2);
  c.role(1);  // a player: it may reset
  c.action(3);
  c.ball_in_play(true);
  c.x_m(0.3);
  c.y_m(0.1);
  c.vx_mps(0.0);
  c.vy_mps(0.0);
  for (int r = 0; r < 8; ++r) c.rod_lateral_m()[r] = 0.01 * (r - 4), c.rod_angle_rad()[r] = 0.1 * r;
  c.tick(b.state("t1")->tick());
  b.acks.write(c);
  // The next states show it: ball at rest where placed, rods where asked (the ball is at rest,
  // the rods hold, so exactly).
  ASSERT_TRUE(eventually(
      [&] {
        auto s = b.state("t1");
        return s && s->ball().in_play();
      },
      5s))
      << sim.output();
  const msg::TableState s = *b.state("t1");
  EXPECT_EQ(s.ball().x_m(), 0.3);
  EXPECT_EQ(s.ball().y_m(), 0.1);
  for (int r = 0; r < 8; ++r) {
    EXPECT_EQ(s.rods()[r].lateral().position(), 0.01 * (r - 4)) << r;
    EXPECT_EQ(s.rods()[r].rotary().position(), 0.1 * r) << r;
  }
  // One Reset event says so, in the first state after it, with the tick the reset acked (the
  // agent that sent it holds until it sees it).
  {
    std::lock_guard l(b.mutex);
    int resets = 0;
    bool before_placed = true, in_first_placed = false;
    for (const msg::TableState& h : b.history) {
      const bool placed = h.ball().in_play() && h.ball().x_m() == 0.3;
      for (const msg::SimEvent& e : h.events()) {
        if (e.type() != static_cast<uint8_t>(sim2d::EventType::Reset)) continue;
        ++resets;
        EXPECT_EQ(e.value(), static_cast<double>(c.tick()));
        in_first_placed = placed && before_placed;
      }
      if (placed) before_placed = false;
    }
    EXPECT_EQ(resets, 1);
    EXPECT_TRUE(in_first_placed);
  }
  // A reset with a NaN is refused whole. (An action rides on the ack of the tick it answers; a
  // second one for the same tick would be a duplicate.)
  c.rod_angle_rad()[2] = std::nan("");
  c.x_m(0.0);
  c.tick(s.tick());
  b.acks.write(c);
  EXPECT_TRUE(eventually([&] { return b.dropped("foos-sim@t1") >= 1; }, 5s));
  EXPECT_EQ(b.state("t1")->ball().x_m(), 0.3);
}

TEST_F(Services, MalformedTableFileIsRefusedAtStartWithTheKeyPath) {
  const std::string table = ::testing::TempDir() + "bad_table.yaml";
  std::ofstream(table) << "table:\n  rods:\n    - {id: home.goalie, travel_m: -0.1}\n";
  for (const char* service : {"foos-sim", "foos-control", "foos-opponent", "foos-referee"}) {
    std::vector<std::string> argv = {bin(service), "--table", table};
    if (std::string(service) == "foos-control" || std::string(service) == "foos-opponent")
      argv.push_back("--side"), argv.push_back("home");
    ChildProcess p(argv, log(std::string("bad_table_") + service));
    EXPECT_EQ(p.wait(10s), 2) << service << ": " << p.output();
    EXPECT_NE(p.output().find("table.rods[0].travel_m: must be > 0, got -0.1"), std::string::npos)
        << service << ": " << p.output();
  }
}

}  // namespace
}  // namespace foos

namespace foos {
namespace {

// Each guarded reader announces the table it reads: a writer counts its own table's readers
// (and readers of every table), not another table's (foos-sim's --wait-readers).
TEST(Discovery, ReadersAreCountedPerTable) {
  testing::use_private_domain();
  bus::Participant readers("readers");
  auto ignore = [](msg::TableState&&) {};
  bus::Reader<msg::TableState, msg::TableStatePubSubType> a(
      readers, bus::kTableStateTopic, ignore, false, service::checked<msg::TableState>("t-a"));
  bus::Reader<msg::TableState, msg::TableStatePubSubType> b1(
      readers, bus::kTableStateTopic, ignore, false, service::checked<msg::TableState>("t-b"));
  bus::Reader<msg::TableState, msg::TableStatePubSubType> b2(
      readers, bus::kTableStateTopic, ignore, false, service::checked<msg::TableState>("t-b"));
  bus::Reader<msg::TableState, msg::TableStatePubSubType> any(readers, bus::kTableStateTopic,
                                                              ignore);
  bus::Participant writer("writer");
  EXPECT_TRUE(testing::eventually(
      [&] { return writer.readers_of(bus::kTableStateTopic, "t-b") == 3; }, 10s))
      << writer.readers_of(bus::kTableStateTopic, "t-b");
  EXPECT_EQ(writer.readers_of(bus::kTableStateTopic, "t-a"), 2);
  EXPECT_EQ(writer.readers_of(bus::kTableStateTopic, "t-c"), 1);
  EXPECT_EQ(writer.readers_of(bus::kRodFeedbackTopic, "t-a"), 0);
}

}  // namespace
}  // namespace foos

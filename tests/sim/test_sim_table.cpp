// foos-sim's table without the bus: registration and acks through the lockstep roster,
// sim_control's actions (place, remove, reset) and their refusals, pause, the drives'
// watchdog measured on the rods, and the simulated camera's frames released after their
// latency.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "foos/sim/sim_table.h"

namespace foos::sim {
namespace {

using lockstep::Action;
using lockstep::Kind;
using lockstep::Role;

class SimTableTest : public ::testing::Test {
 protected:
  sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  SimTable table{model, {}};
  std::vector<std::string> drops, logs;
  void SetUp() override {
    table.on_drop = [this](const char* kind, const std::string& r) {
      drops.push_back(std::string(kind) + ": " + r);
    };
    table.on_log = [this](const std::string& l) { logs.push_back(l); };
  }
  static ControlMessage message(const std::string& id, Kind kind, Role role, uint64_t tick = 0,
                                Action action = Action::None) {
    ControlMessage m;
    m.agent_id = id;
    m.kind = static_cast<uint8_t>(kind);
    m.role = static_cast<uint8_t>(role);
    m.tick = tick;
    m.action = static_cast<uint8_t>(action);
    return m;
  }
  ControlMessage place(uint64_t tick, double x, double y, double vx, double vy) {
    ControlMessage m = message("ref", Kind::Ack, Role::Referee, tick, Action::PlaceBall);
    m.x_m = x, m.y_m = y, m.vx_mps = vx, m.vy_mps = vy;
    return m;
  }
  void tick() {
    table.begin_tick();
    table.end_tick();
  }
};

TEST_F(SimTableTest, ATickWaitsForControlsAndTheRefereeNotForPlayers) {
  EXPECT_TRUE(table.answered());
  ControlMessage home = message("home", Kind::Register, Role::Control);
  home.side = 0;
  table.on_control(home);
  table.on_control(message("p", Kind::Register, Role::Player));
  table.on_control(message("ref", Kind::Register, Role::Referee));
  EXPECT_EQ(logs.size(), 3u);
  table.begin_tick();
  EXPECT_FALSE(table.answered());
  table.on_motor(0, {}, 0, 0);
  EXPECT_FALSE(table.answered());
  table.on_control(message("ref", Kind::Ack, Role::Referee, 0));
  EXPECT_TRUE(table.answered());
  table.end_tick();
  EXPECT_EQ(table.tick(), 1u);
  EXPECT_NEAR(table.state().time_s, 0.010, 1e-12);  // tick_steps 10 of 1 ms
  table.begin_tick();
  EXPECT_FALSE(table.answered());
  EXPECT_EQ(table.give_up().size(), 2u);  // the control and the referee
  EXPECT_TRUE(table.answered());
}

TEST_F(SimTableTest, BadBytesAreDroppedNamingTheField) {
  ControlMessage m = message("x", Kind::Register, Role::Player);
  m.kind = 9;
  table.on_control(m);
  m.kind = 0, m.role = 7;
  table.on_control(m);
  ASSERT_EQ(drops.size(), 2u);
  EXPECT_EQ(drops[0], "unknown value: sim_control kind 9 (0..4)");
  EXPECT_EQ(drops[1], "unknown value: sim_control role 7");
  EXPECT_TRUE(table.roster().agents().empty());
  table.on_control(message("ref", Kind::Ack, Role::Referee, 0, static_cast<Action>(6)));
  EXPECT_EQ(drops.back(), "unknown value: sim_control action 6 is unknown (0..3)");
}

// Registrations on sim_control, acks on their role's lockstep_ack topic: a message on another
// topic is dropped with its reason and does nothing.
TEST_F(SimTableTest, AMessageOnTheWrongTopicIsDroppedNamingIt) {
  table.on_control(message("ref", Kind::Register, Role::Referee), SimTable::Via::RefereeAck);
  EXPECT_TRUE(table.roster().agents().empty());
  ASSERT_EQ(drops.size(), 1u);
  EXPECT_EQ(drops.back(), "wrong topic: kind 0 from ref on an ack topic: only acks (2) go there");
  table.on_control(message("ref", Kind::Register, Role::Referee), SimTable::Via::SimControl);
  table.begin_tick();
  table.on_control(place(0, 0.1, -0.05, 1.0, 0.0), SimTable::Via::SimControl);
  EXPECT_EQ(drops.back(),
            "wrong topic: an ack from ref on foos/sim_control: acks go on "
            "foos/lockstep_ack/<role>");
  // A referee's ack on the players' topic (which a player's permissions grant).
  table.on_control(place(0, 0.1, -0.05, 1.0, 0.0), SimTable::Via::PlayerAck);
  EXPECT_EQ(drops.back(), "wrong topic: an ack of ref as referee on foos/lockstep_ack/player");
  EXPECT_FALSE(table.answered());
  EXPECT_FALSE(table.state().ball.in_play);
  table.on_control(place(0, 0.1, -0.05, 1.0, 0.0), SimTable::Via::RefereeAck);
  EXPECT_TRUE(table.answered());
  EXPECT_TRUE(table.state().ball.in_play);
}

// Each action only as its role allows: a player does not serve, a referee does not reset, a
// sensor and an observer take no action, only the referee pauses; an agent that registered in
// one role cannot claim another. Nothing refused is obeyed.
TEST_F(SimTableTest, AnActionOutsideItsRoleIsRefused) {
  ControlMessage player = message("p", Kind::Register, Role::Player);
  player.side = 0;
  table.on_control(player);
  table.on_control(message("vision", Kind::Register, Role::Sensor));
  table.begin_tick();
  ControlMessage serve = message("p", Kind::Ack, Role::Player, 0, Action::PlaceBall);
  serve.x_m = 0.1;
  table.on_control(serve, SimTable::Via::PlayerAck);
  EXPECT_EQ(drops.back(), "not allowed: place ball from p, a player");
  table.on_control(message("vision", Kind::Ack, Role::Sensor, 0, Action::RemoveBall),
                   SimTable::Via::SensorAck);
  EXPECT_EQ(drops.back(), "not allowed: remove ball from vision, a sensor");
  table.on_control(message("ref", Kind::Ack, Role::Referee, 0, Action::Reset),
                   SimTable::Via::RefereeAck);
  EXPECT_EQ(drops.back(), "not allowed: reset from ref, a referee");
  table.on_control(message("p", Kind::Pause, Role::Player), SimTable::Via::SimControl);
  EXPECT_EQ(drops.back(), "not allowed: pause from p, a player");
  EXPECT_FALSE(table.paused());
  table.on_control(message("obs", Kind::Ack, Role::Observer, 0), SimTable::Via::Any);
  EXPECT_EQ(drops.back(), "not allowed: an ack from obs, an observer");
  table.on_control(message("p", Kind::Register, Role::Referee), SimTable::Via::SimControl);
  EXPECT_EQ(drops.back(), "inconsistent: p registered as player, now claims referee");
  EXPECT_EQ(table.roster().find("p")->role, Role::Player);
  EXPECT_FALSE(table.state().ball.in_play);
  EXPECT_EQ(drops.size(), 6u);
}

// An agent's reset is an experiment's; in a refereed match (a referee registered) the ball and
// the score are the referee's, and a player's reset is refused.
TEST_F(SimTableTest, APlayersResetIsRefusedInARefereedMatch) {
  table.on_control(message("ref", Kind::Register, Role::Referee));
  table.begin_tick();
  ControlMessage reset = message("agent", Kind::Ack, Role::Player, 0, Action::Reset);
  reset.ball_in_play = true;
  reset.x_m = 0.5;
  table.on_control(reset, SimTable::Via::PlayerAck);
  EXPECT_EQ(drops.back(), "not allowed: reset from agent, a player, in a refereed match");
  EXPECT_FALSE(table.state().ball.in_play);
  table.end_tick();
  table.on_control(message("ref", Kind::Unregister, Role::Referee));
  table.begin_tick();
  reset.tick = 1;
  table.on_control(reset, SimTable::Via::PlayerAck);  // no referee now: an experiment's reset
  EXPECT_TRUE(table.state().ball.in_play);
  EXPECT_EQ(drops.size(), 1u);
  // A table started for a refereed match refuses it before any referee registered.
  SimTableConfig refereed;
  refereed.refereed = true;
  SimTable match(model, refereed);
  match.on_drop = table.on_drop;
  match.begin_tick();
  reset.tick = 0;
  match.on_control(reset, SimTable::Via::PlayerAck);
  EXPECT_EQ(drops.back(), "not allowed: reset from agent, a player, in a refereed match");
  EXPECT_FALSE(match.state().ball.in_play);
}

TEST_F(SimTableTest, AnAckPlacesTheBallOnceAndAFutureAckIsStale) {
  table.on_control(place(0, 0.1, -0.05, 1.0, 0.0));
  ASSERT_TRUE(table.state().ball.in_play);
  EXPECT_EQ(table.state().ball.x_m, 0.1);
  tick();  // the ball rolls on at 1 m/s: 10 mm in the tick (less its rolling deceleration)
  EXPECT_NEAR(table.state().ball.x_m, 0.11, 2e-4);
  table.on_control(place(0, 0.1, -0.05, 1.0, 0.0));  // the same ack again: not obeyed
  EXPECT_NEAR(table.state().ball.x_m, 0.11, 2e-4);
  table.on_control(place(5, 0.0, 0.0, 0.0, 0.0));  // tick 5 was never published
  EXPECT_EQ(drops.back(), "ahead of the table: sim_control ack of tick 5 > current 1");
  table.on_control(message("ref", Kind::Ack, Role::Referee, 1, Action::RemoveBall));
  EXPECT_FALSE(table.state().ball.in_play);
}

TEST_F(SimTableTest, ABallOutsideTheFieldNotFiniteOrTooFastIsRefused) {
  const double x_max = model.half_length_m - model.ball_radius_m;
  uint64_t t = 0;
  for (const ControlMessage& m :
       {place(t++, x_max + 0.001, 0, 0, 0), place(t++, 0, std::nan(""), 0, 0),
        place(t++, 0, 0, 15.0, 15.0)}) {
    table.on_control(m);
    tick();
  }
  EXPECT_EQ(drops.size(), 3u);
  EXPECT_FALSE(table.state().ball.in_play);
  table.on_control(place(t, x_max - 0.001, 0, 0, 0));
  EXPECT_TRUE(table.state().ball.in_play);
}

TEST_F(SimTableTest, AResetPlacesTheRodsKeepsTheClockAndIsAnnounced) {
  for (int i = 0; i < 3; ++i) tick();
  ControlMessage m = message("agent", Kind::Ack, Role::Player, 3, Action::Reset);
  m.rod_lateral_m[2] = 0.05;
  m.rod_angle_rad[2] = 1.2;
  m.ball_in_play = true;
  m.x_m = -0.1;
  table.on_control(m);
  EXPECT_EQ(table.state().rods[2].lateral.position, 0.05);
  EXPECT_EQ(table.state().rods[2].rotary.position, 1.2);
  EXPECT_EQ(table.state().ball.x_m, -0.1);
  EXPECT_NEAR(table.state().time_s, 0.030, 1e-12);
  const SimTable::TickStart start = table.begin_tick();
  ASSERT_EQ(start.events.size(), 1u);
  EXPECT_EQ(start.events[0].type, sim2d::EventType::Reset);
  EXPECT_EQ(start.events[0].value, 3.0);
  m.rod_angle_rad[5] = std::nan("");
  m.tick = 3;
  table.on_control(m);  // a repeat: ignored before it is checked
  m.tick = 4;
  table.end_tick();
  table.on_control(m);
  EXPECT_EQ(drops.back(), "not finite: reset with a non-finite position for away.defense");
}

// table_state at the decision rate: due on every state_ticks-th tick from tick 0; the events
// of the ticks in between (here a reset acked on tick 3) go with the next due one, none lost.
TEST(SimTableStateTicks, TheStateIsDueEveryStateTicksAndCarriesTheEventsBetween) {
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  SimTableConfig config;
  config.state_ticks = 2;
  SimTable table(model, config);
  std::vector<bool> due;
  std::vector<size_t> resets;
  for (uint64_t k = 0; k < 6; ++k) {
    const SimTable::TickStart start = table.begin_tick();
    due.push_back(start.state_due);
    size_t n = 0;
    for (const sim2d::Event& e : start.events) n += e.type == sim2d::EventType::Reset;
    resets.push_back(n);
    if (k == 3) {
      ControlMessage m;
      m.agent_id = "agent";
      m.kind = static_cast<uint8_t>(Kind::Ack);
      m.role = static_cast<uint8_t>(Role::Player);
      m.tick = 3;
      m.action = static_cast<uint8_t>(Action::Reset);
      table.on_control(m);
    }
    table.end_tick();
  }
  EXPECT_EQ(due, (std::vector<bool>{true, false, true, false, true, false}));
  EXPECT_EQ(resets, (std::vector<size_t>{0, 0, 0, 0, 1, 0}));
  config.state_ticks = 0;
  EXPECT_THROW(SimTable(model, config), std::invalid_argument);
}

TEST_F(SimTableTest, APausedTableDoesNotStepAndResumes) {
  table.on_control(message("ui", Kind::Pause, Role::Observer));
  tick();
  EXPECT_EQ(table.state().time_s, 0.0);
  EXPECT_EQ(table.tick(), 1u);  // ticks go on: agents keep answering
  table.on_control(message("ui", Kind::Resume, Role::Observer));
  tick();
  EXPECT_NEAR(table.state().time_s, 0.010, 1e-12);
}

TEST_F(SimTableTest, ASilentSidesRodsHoldAfterTheDrivesWatchdog) {
  control::SideMotors spin;
  spin.fill({sim2d::AxisCommand::hold_position(), sim2d::AxisCommand::power(0.5)});
  const int rod = 1;  // home.defense
  table.on_motor(0, spin, 0, 0);
  for (int i = 0; i < 4; ++i) tick();
  // After the 10 ms latency, the setpoint's 5 ms lag leaves 40 rad/s within 0.25 % after 30 ms
  // (1 - exp(-6)); the 4000 rad/s^2 acceleration limit is no bound at that pace.
  EXPECT_NEAR(table.state().rods[rod].rotary.velocity, 40.0, 0.5);
  // No more commands: the drives hold from the first tick more than 50 ms after the last
  // command (60 ms), then 10 ms of latency and 10 ms of braking: at rest well before 120 ms.
  for (int i = 0; i < 8; ++i) tick();
  EXPECT_EQ(table.state().rods[rod].rotary.velocity, 0.0);
  EXPECT_TRUE(table.motors().commands()[rod].rotary.hold);
}

TEST(SimTableCamera, FramesAreReleasedOnceTheirLatencyHasPassed) {
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  SimTableConfig c;
  c.camera = vision::load_sim_camera_config(std::string(FOOS_SOURCE_DIR) +
                                            "/vision/cameras/sim_below.yaml");
  SimTable table(model, c);
  table.on_control([] {
    ControlMessage m;
    m.agent_id = "vision";
    m.role = static_cast<uint8_t>(Role::Sensor);
    return m;
  }());
  const double latency = table.camera()->config().latency_s;
  const double period = 1.0 / table.camera()->config().fps;
  uint64_t frames = 0;
  for (int k = 0; k < 20; ++k) {
    const SimTable::TickStart start = table.begin_tick();
    EXPECT_EQ(table.tick_has_frames(), !start.frames.empty());
    EXPECT_EQ(table.answered(), start.frames.empty()) << "a sensor owes ticks with frames";
    for (const CapturedFrame& f : start.frames) {
      EXPECT_EQ(f.frame_index, frames++);
      EXPECT_LE(f.capture_time_s + latency, table.state().time_s + 1e-9);
      EXPECT_GT(f.capture_time_s + latency, table.state().time_s - 0.010 - 1e-9);  // one tick
      EXPECT_NEAR(f.capture_time_s, (f.frame_index + 1) * period, 1e-9);
      EXPECT_EQ(f.image.rows, table.camera()->config().height);
    }
    if (!start.frames.empty()) {
      ControlMessage ack;
      ack.agent_id = "vision";
      ack.role = static_cast<uint8_t>(Role::Sensor);
      ack.kind = static_cast<uint8_t>(Kind::Ack);
      ack.tick = table.tick();
      table.on_control(ack);
      EXPECT_TRUE(table.answered());
    }
    table.end_tick();
  }
  // 200 fps for 0.19 s of published ticks, less the frames still within their latency.
  EXPECT_EQ(frames, 37u);
}

}  // namespace
}  // namespace foos::sim

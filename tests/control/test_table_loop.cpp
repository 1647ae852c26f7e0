// The side controller and the in-process table loop on the simulated table: the away side's
// commands are mirrored, the travel limit and the watchdog hold whatever a player asks, the
// controllers run at the loop's control rate, the drives' watchdog holds a silent side, and
// the loop gives the same bits as rod controllers wired by hand (what the five table loops did
// before there was one).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "foos/control/table_loop.h"
#include "foos/sim2d/motor_inputs.h"

namespace foos::control {
namespace {

using sim2d::Role;

struct Table {
  sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  sim2d::TableState state = sim2d::initial_state(model);
  std::vector<sim2d::Event> events;
  void run(TableLoop& loop, double seconds) {
    for (long i = 0; i < std::lround(seconds / model.step_s); ++i) loop.step(model, state, &events);
  }
  int count(sim2d::EventType type) const {
    int n = 0;
    for (const sim2d::Event& e : events) n += e.type == type;
    return n;
  }
};

RodCommand target(double lateral_fraction, double angle_rad) {
  RodCommand c;
  c.mode = Mode::Target;
  c.lateral = lateral_fraction;
  c.rotary = angle_rad;
  return c;
}

TEST(TableLoop, TheAwaySidesCommandsAreMirroredIntoTheTableFrame) {
  Table t;
  TableLoop loop(t.model);
  const int rod = sim2d::rod_of(1, Role::Attack);  // away.attack, travel 0.118 m
  const double travel = t.model.rods[rod].travel_m;
  // +0.5 of the travel and +1 rad in the away side's frame: -0.059 m and -1 rad on the table.
  for (int k = 0; k < 25; ++k) {  // a player at 50 Hz for 0.5 s
    ASSERT_TRUE(loop.side(1).command(Role::Attack, target(0.5, 1.0), t.state.time_s).ok);
    t.run(loop, 0.02);
  }
  EXPECT_NEAR(t.state.rods[rod].lateral.position, -0.5 * travel, 1e-3);  // 1 mm
  EXPECT_NEAR(t.state.rods[rod].rotary.position, -1.0, 0.01);            // 10 mrad
  // The home side's rods were never commanded: they hold where they started.
  for (int r = 0; r < 4; ++r) {
    EXPECT_EQ(t.state.rods[r].lateral.position, 0.0) << sim2d::rod_id(r);
    EXPECT_EQ(t.state.rods[r].rotary.position, 0.0) << sim2d::rod_id(r);
  }
}

// The controller stops driving a rod outward once it is within the travel margin (5 mm) of
// its bumper. At 0.1 power (0.35 m/s) the rod runs on for the 10 ms latency (3.5 mm) and
// brakes at 100 m/s^2 (0.6 mm): it stops inside the margin without touching the bumper. The
// limit is a position check, not a braking-distance one: at full power the rod reaches the
// bumper (3.5 m/s x 10 ms alone is 35 mm), which this test states too.
TEST(TableLoop, PowerTowardTheBumperIsCutAtTheTravelMargin) {
  for (const double u : {0.1, 1.0}) {
    Table t;
    TableLoop loop(t.model);
    RodCommand push;
    push.mode = Mode::Power;
    push.lateral = u;  // side frame of the away side: toward -y of the table
    const int rod = sim2d::rod_of(1, Role::Goalie);
    const double edge = t.model.rods[rod].travel_m - 0.005;
    bool cut = false;
    for (int k = 0; k < 100; ++k) {
      loop.side(1).command(Role::Goalie, push, t.state.time_s);
      for (int i = 0; i < 20; ++i) {
        const bool past_edge = t.state.rods[rod].lateral.position <= -edge;
        loop.step(t.model, t.state, &t.events);
        if (past_edge) {
          EXPECT_TRUE(loop.motors()[rod].lateral.hold) << "u " << u << ", at step " << k * 20 + i;
          cut = true;
        }
      }
    }
    EXPECT_TRUE(cut) << u;
    if (u < 0.5) {
      EXPECT_EQ(t.count(sim2d::EventType::Bumper), 0);
      EXPECT_LT(t.state.rods[rod].lateral.position, -edge);
      EXPECT_GT(t.state.rods[rod].lateral.position, -edge - 0.0045);  // 3.5 + 0.6 mm, +0.4
    } else {
      EXPECT_GT(t.count(sim2d::EventType::Bumper), 0);
    }
  }
}

TEST(TableLoop, ASideWhoseCommandsStopHoldsAfterTheWatchdogTime) {
  Table t;
  TableLoop loop(t.model);
  RodCommand spin;
  spin.mode = Mode::Power;
  spin.rotary = 0.5;  // 40 rad/s
  loop.side(0).command(Role::Midfield, spin, t.state.time_s);
  const int rod = sim2d::rod_of(0, Role::Midfield);
  t.run(loop, 0.05);
  EXPECT_GT(std::abs(t.state.rods[rod].rotary.velocity), 30.0);  // spinning after 50 ms
  // watchdog 0.1 s + latency 10 ms + braking 40 / 4000 = 10 ms: at rest by 0.15 s, and held.
  t.run(loop, 0.10);
  EXPECT_EQ(t.state.rods[rod].rotary.velocity, 0.0);
  EXPECT_TRUE(loop.side(0).rod(Role::Midfield).watchdog_tripped());
  EXPECT_EQ(loop.watchdog_trips(), 1u);
  const double angle = t.state.rods[rod].rotary.position;
  t.run(loop, 0.2);
  EXPECT_EQ(t.state.rods[rod].rotary.position, angle);
}

TEST(TableLoop, ControllersRunAtTheControlRateAndHoldTheirOutputInBetween) {
  Table t;
  TableLoop loop(t.model, {}, {.control_steps = 10, .decision_steps = 20});
  const int rod = sim2d::rod_of(0, Role::Attack);
  loop.side(0).command(Role::Attack, target(0.8, 0.0), t.state.time_s);
  int changes = 0;
  float last_u = 0;
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(loop.decision_due(t.state), i % 20 == 0) << i;
    loop.step(t.model, t.state, &t.events);
    const float u = loop.motors()[rod].lateral.u;
    if (u != last_u) {
      ++changes;
      EXPECT_EQ(i % 10, 0) << "the output changed at step " << i;
    }
    last_u = u;
  }
  EXPECT_GE(changes, 3);  // the PID's output moves as the rod approaches its target
}

TEST(TableLoop, AnUndrivenRodHoldsWhateverItsControllerIsTold) {
  Table t;
  TableLoop loop(t.model);
  loop.drive_only({sim2d::rod_of(0, Role::Attack)});
  RodCommand spin;
  spin.mode = Mode::Power;
  spin.rotary = 0.5;
  loop.side(0).command(Role::Attack, spin, 0.0);
  loop.side(0).command(Role::Goalie, spin, 0.0);  // accepted, but the goalie is not driven
  t.run(loop, 0.05);
  EXPECT_GT(std::abs(t.state.rods[sim2d::rod_of(0, Role::Attack)].rotary.velocity), 30.0);
  EXPECT_EQ(t.state.rods[sim2d::rod_of(0, Role::Goalie)].rotary.position, 0.0);
  EXPECT_TRUE(loop.motors()[sim2d::rod_of(0, Role::Goalie)].rotary.hold);
  EXPECT_THROW(loop.drive_only({8}), std::out_of_range);
}

TEST(TableLoop, RefusesRatesBelowOne) {
  Table t;
  EXPECT_THROW(TableLoop(t.model, {}, {.control_steps = 0}), std::invalid_argument);
  EXPECT_THROW(TableLoop(t.model, {}, {.control_steps = 1, .decision_steps = 0}),
               std::invalid_argument);
}

TEST(SideController, RefusesAConfigInvalidForOneOfItsRodsNamingIt) {
  Table t;
  ControllerConfig c;
  c.limits.travel_margin_m = 0.07;  // more than the midfield's 0.060 m travel
  try {
    SideController s(t.model, 1, c);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rod away.midfield"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SideController(t.model, 2), std::invalid_argument);
}

TEST(SideController, ANanCommandIsRefusedAndTheRodKeepsHolding) {
  Table t;
  TableLoop loop(t.model);
  RodCommand c;
  c.mode = Mode::Power;
  c.lateral = std::nan("");
  const auto results = loop.side(1).command({RodCommand{}, c, RodCommand{}, RodCommand{}}, 0.0);
  EXPECT_TRUE(results[0].ok);
  EXPECT_FALSE(results[1].ok);
  EXPECT_NE(results[1].reason.find("lateral"), std::string::npos) << results[1].reason;
  EXPECT_EQ(loop.side(1).refused_commands(), 1u);
  t.run(loop, 0.1);
  EXPECT_EQ(t.state.rods[sim2d::rod_of(1, Role::Defense)].lateral.position, 0.0);
}

TEST(MotorInputs, TheDrivesHoldASilentSideAndKeepTheOther) {
  sim2d::MotorInputs m(0.05);
  sim2d::SideMotorCommands spin;
  spin.fill({sim2d::AxisCommand::power(0.3), sim2d::AxisCommand::power(-0.2)});
  m.set_side(0, spin, 1.0);
  m.set_side(1, spin, 1.04);
  m.expire(1.049);  // 49 ms after home's: not yet
  EXPECT_FALSE(m.commands()[0].lateral.hold);
  m.expire(1.051);
  for (int rod = 0; rod < 4; ++rod) {
    EXPECT_TRUE(m.commands()[rod].lateral.hold && m.commands()[rod].rotary.hold) << rod;
    EXPECT_FALSE(m.commands()[4 + rod].lateral.hold) << rod;
    EXPECT_EQ(m.commands()[4 + rod].rotary.u, -0.2f) << rod;
  }
  sim2d::MotorInputs never(0);  // no watchdog: commands stay in force
  never.set_side(0, spin, 0);
  never.expire(1e6);
  EXPECT_FALSE(never.commands()[0].lateral.hold);
}

uint64_t hash(const sim2d::TableState& s) {
  uint64_t h = 14695981039346656037ull;
  auto mix = [&](double v) {
    unsigned char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    for (unsigned char c : b) h = (h ^ c) * 1099511628211ull;
  };
  mix(s.time_s), mix(s.ball.x_m), mix(s.ball.y_m), mix(s.ball.vx_mps), mix(s.ball.vy_mps);
  for (const sim2d::RodState& r : s.rods)
    for (const sim2d::AxisState* a : {&r.lateral, &r.rotary})
      mix(a->position), mix(a->velocity), mix(a->drive);
  return h;
}

// A seeded stream of rod commands, the same for both runs below.
struct Commands {
  uint64_t rng = 12345;
  double next() {  // uniform in [-1, 1]
    rng = rng * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(rng >> 11) * 0x1.0p-52 - 1.0;
  }
  RodCommand at(int step) {
    if (step % 40 == 0) return target(next(), 2 * next());
    RodCommand p;
    p.mode = Mode::Power;
    p.lateral = next(), p.rotary = next();
    return p;
  }
};

TEST(TableLoop, GivesTheBitsOfRodControllersWiredByHand) {
  constexpr int kSteps = 3000;
  // The reference: one RodController per rod with its travel, every physics step its output
  // to the motors, then the step (the scenario runner, the match and the tasks did this).
  Table a;
  sim2d::place_ball(a.state, 0.0, 0.05, 2.5, 1.3);
  const sim2d::TableState start = a.state;
  std::vector<RodController> hand;
  for (int rod = 0; rod < sim2d::kRods; ++rod) {
    ControllerConfig c;
    c.limits.travel_m = a.model.rods[rod].travel_m;
    hand.emplace_back(c);
  }
  sim2d::MotorCommands motors = sim2d::hold_all();
  Commands ca;
  std::vector<uint64_t> reference;
  for (int i = 0; i < kSteps; ++i) {
    if (i % 20 == 0)
      for (int rod = 0; rod < sim2d::kRods; ++rod)
        ASSERT_TRUE(hand[rod].set_command(ca.at(i), a.state.time_s).ok);
    for (int rod = 0; rod < sim2d::kRods; ++rod) {
      const sim2d::RodState& r = a.state.rods[rod];
      const RodOutput o = hand[rod].update({a.state.time_s, r.lateral.position, r.rotary.position});
      motors[rod] = {to_motor(o.lateral), to_motor(o.rotary)};
    }
    sim2d::step(a.model, a.state, motors);
    reference.push_back(hash(a.state));
  }
  // The same through the loop, from the same state (one table at a time on this thread).
  Table b;
  b.state = start;
  TableLoop loop(b.model);
  Commands cb;
  for (int i = 0; i < kSteps; ++i) {
    if (i % 20 == 0)
      for (int rod = 0; rod < sim2d::kRods; ++rod)
        ASSERT_TRUE(loop.rod(rod).set_command(cb.at(i), b.state.time_s).ok);
    loop.step(b.model, b.state);
    ASSERT_EQ(hash(b.state), reference[i]) << "at step " << i;
  }
  EXPECT_GT(b.state.contact_steps, 0u);  // the ball met walls or figures: Box2D ran
}

}  // namespace
}  // namespace foos::control

// The control library driving the simulated motors through the table loop: PID step
// responses, limits and the watchdog measured on the table itself (latency, lag and
// acceleration limits included).
#include <gtest/gtest.h>

#include <cmath>

#include "foos/control/table_loop.h"
#include "table_fixture.h"

namespace foos::sim2d {
namespace {

using testing::Table;

class Controlled : public Table {
 protected:
  static constexpr int kRod = 3;  // home.attack, travel 0.118 m
  control::TableLoop loop{model};
  control::RodController& controller = loop.rod(kRod);
  // One control tick per physics step: the in-process loop's 1 kHz.
  void tick() { loop.step(model, state, &events); }
  void command(const control::RodCommand& c) {
    ASSERT_TRUE(controller.set_command(c, state.time_s).ok);
  }
  // Time until the axis stays within `band` of `target` for good, and the overshoot past it.
  struct Response {
    double settle_s = -1, overshoot = 0;
  };
  Response step_response(bool lateral, double target, double band, double seconds,
                         double resend_s = 0.02) {
    const double start =
        lateral ? state.rods[kRod].lateral.position : state.rods[kRod].rotary.position;
    const double t0 = state.time_s;
    control::RodCommand c;
    c.mode = control::Mode::Target;
    c.lateral = lateral ? target / model.rods[kRod].travel_m : 0.0;
    c.rotary = lateral ? 0.0 : target;
    Response r;
    double last_out = 0, next_send = t0;
    for (int i = 0; i < std::lround(seconds / model.step_s); ++i) {
      if (state.time_s >= next_send - 1e-9) command(c), next_send += resend_s;  // an agent at 50 Hz
      tick();
      const double x =
          lateral ? state.rods[kRod].lateral.position : state.rods[kRod].rotary.position;
      r.overshoot = std::max(r.overshoot, (x - target) / (target - start));
      if (std::abs(x - target) > band) last_out = state.time_s;
    }
    r.settle_s = last_out - t0;
    return r;
  }
};

TEST_F(Controlled, LateralTargetStepSettlesWithoutOvershoot) {
  const Response r = step_response(true, 0.1, 0.002, 0.5);
  // 0.1 m from rest: into a 2 % band within 150 ms (10 ms latency included), overshoot < 2 %.
  EXPECT_LT(r.settle_s, 0.150);
  EXPECT_LT(r.overshoot, 0.02);
  EXPECT_NEAR(state.rods[kRod].lateral.position, 0.1, 2e-4);
}

TEST_F(Controlled, RotaryTargetStepSettlesWithoutOvershoot) {
  const Response r = step_response(false, 1.5, 0.03, 0.5);
  // 1.5 rad: 2 % band within 150 ms, overshoot < 2 %, final error < 2 mrad.
  EXPECT_LT(r.settle_s, 0.150);
  EXPECT_LT(r.overshoot, 0.02);
  EXPECT_NEAR(state.rods[kRod].rotary.position, 1.5, 2e-3);
}

TEST_F(Controlled, TargetBeyondTravelStopsShortOfTheBumper) {
  control::RodCommand c;
  c.mode = control::Mode::Target;
  c.lateral = 1.0;  // the very end of travel
  for (int i = 0; i < 500; ++i) {
    if (i % 20 == 0) command(c);
    tick();
  }
  EXPECT_EQ(count(EventType::Bumper), 0);
  EXPECT_LT(state.rods[kRod].lateral.position, model.rods[kRod].travel_m);
}

TEST_F(Controlled, WatchdogHoldsTheRodWhenCommandsStop) {
  control::RodCommand c;
  c.mode = control::Mode::Power;
  c.lateral = 0.5;
  command(c);
  // No further command: after watchdog_s (0.1 s) plus latency and braking the rod is at rest.
  for (int i = 0; i < 200; ++i) tick();
  EXPECT_TRUE(controller.watchdog_tripped());
  EXPECT_EQ(state.rods[kRod].lateral.velocity, 0.0);
  EXPECT_TRUE(state.rods[kRod].lateral.holding);
  const double x = state.rods[kRod].lateral.position;
  for (int i = 0; i < 100; ++i) tick();
  EXPECT_EQ(state.rods[kRod].lateral.position, x);
}

TEST_F(Controlled, NanCommandIsRefusedAndNeverReachesTheMotor) {
  control::RodCommand c;
  c.mode = control::Mode::Power;
  c.rotary = std::nan("");
  EXPECT_FALSE(controller.set_command(c, state.time_s).ok);
  for (int i = 0; i < 50; ++i) tick();
  EXPECT_EQ(state.rods[kRod].rotary.position, 0.0);
  EXPECT_EQ(controller.refused_commands(), 1u);
}

}  // namespace
}  // namespace foos::sim2d

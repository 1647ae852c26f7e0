#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "foos/control/rod_controller.h"
#include "rod_plant.h"

namespace foos::control {
namespace {

using testing::ClosedLoop;
using testing::lateral_plant;
using testing::rotary_plant;

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDefenseTravel_m = 0.180;
constexpr double kMidfieldTravel_m = 0.060;

ControllerConfig config_for(double travel_m) {
  ControllerConfig c;
  c.limits.travel_m = travel_m;
  return c;
}

RodCommand make(Mode mode, double lateral, double rotary) {
  RodCommand c;
  c.mode = mode;
  c.lateral = lateral;
  c.rotary = rotary;
  return c;
}

RodFeedback at(double time_s, double lateral_m = 0, double angle_rad = 0) {
  return {time_s, lateral_m, angle_rad};
}

struct StepResponse {
  double settle_s = 0;     // last time outside the 2% band, from the command
  double overshoot = 0;    // past the target, as a fraction of the step
  double final_error = 0;  // at the end of the run, in the axis' unit
};

// Sends `command` at 50 Hz, as an agent would, and measures one axis against `target`.
StepResponse step_response(ClosedLoop& loop, const RodCommand& command, bool lateral, double start,
                           double target, double duration_s = 0.4) {
  StepResponse r;
  const double step = target - start;
  const double t0_s = loop.time_s;
  for (int i = 0; loop.time_s - t0_s < duration_s; ++i) {
    if (i % 20 == 0) {
      EXPECT_TRUE(loop.controller.set_command(command, loop.time_s).ok);
    }
    loop.tick();
    const double x = lateral ? loop.lateral_plant.position() : loop.rotary_plant.position();
    if (std::abs(x - target) > 0.02 * std::abs(step)) r.settle_s = loop.time_s - t0_s;
    r.overshoot = std::max(r.overshoot, (x - target) / step);
    r.final_error = x - target;
  }
  return r;
}

TEST(RodControllerTarget, LateralStepSettlesFastWithoutOvershoot) {
  ClosedLoop loop(config_for(kDefenseTravel_m), lateral_plant(kDefenseTravel_m), rotary_plant());
  const RodCommand cmd = make(Mode::Target, 0.1 / kDefenseTravel_m, 0);
  const StepResponse r = step_response(loop, cmd, true, 0, 0.1);
  // Measured 116 ms (10 ms of it latency) and 0% with the default gains; tolerance 130 ms, 2%.
  EXPECT_LT(r.settle_s, 0.130);
  EXPECT_LT(r.overshoot, 0.02);
  EXPECT_NEAR(r.final_error, 0, 1e-4);  // 0.1 mm
}

TEST(RodControllerTarget, RotaryStepSettlesFastWithoutOvershoot) {
  ClosedLoop loop(config_for(kDefenseTravel_m), lateral_plant(kDefenseTravel_m), rotary_plant());
  const StepResponse r = step_response(loop, make(Mode::Target, 0, 1.5), false, 0, 1.5);
  // Measured 108 ms and 0%; tolerance 125 ms, 2%.
  EXPECT_LT(r.settle_s, 0.125);
  EXPECT_LT(r.overshoot, 0.02);
  EXPECT_NEAR(r.final_error, 0, 1e-3);  // 1 mrad
}

TEST(RodControllerTarget, StaysStableWithDoubleTheLatency) {
  auto lateral = lateral_plant(kDefenseTravel_m);
  auto rotary = rotary_plant();
  lateral.latency_s = rotary.latency_s = 0.020;  // training randomises the latency
  ClosedLoop loop(config_for(kDefenseTravel_m), lateral, rotary);
  const StepResponse r =
      step_response(loop, make(Mode::Target, 0.1 / kDefenseTravel_m, 1.5), true, 0, 0.1);
  // Measured 133 ms and 8.5%; tolerance 160 ms, 12%.
  EXPECT_LT(r.settle_s, 0.160);
  EXPECT_LT(r.overshoot, 0.12);
}

TEST(RodControllerTarget, AngleGoesTheShortWayRound) {
  ClosedLoop loop(config_for(kDefenseTravel_m), lateral_plant(kDefenseTravel_m), rotary_plant());
  // 2π - 0.5 is 0.5 rad backwards, not 5.8 rad forwards.
  const StepResponse r = step_response(loop, make(Mode::Target, 0, 2 * kPi - 0.5), false, 0, -0.5);
  EXPECT_NEAR(r.final_error, 0, 1e-3);
  EXPECT_LT(r.overshoot, 0.02);
}

TEST(RodControllerTarget, AngleTargetIsReachedFromManyTurnsAway) {
  ClosedLoop loop(config_for(kDefenseTravel_m), lateral_plant(kDefenseTravel_m), rotary_plant());
  const double start = 10 * 2 * kPi + 0.1;
  loop.rotary_plant.set_position(start);
  const StepResponse r = step_response(loop, make(Mode::Target, 0, 0.3), false, start, start + 0.2);
  EXPECT_NEAR(r.final_error, 0, 1e-3);  // the nearest 0.3 rad, ten turns up
}

TEST(RodControllerTarget, TargetIsClampedInsideTheMargin) {
  ClosedLoop loop(config_for(kMidfieldTravel_m), lateral_plant(kMidfieldTravel_m), rotary_plant());
  const double edge_m = kMidfieldTravel_m - ControllerConfig{}.limits.travel_margin_m;
  const StepResponse r = step_response(loop, make(Mode::Target, 1.0, 0), true, 0, edge_m);
  EXPECT_NEAR(r.final_error, 0, 2e-4);  // stops 5 mm before the bumper, ±0.2 mm
}

TEST(WrapAngle, WrapsToHalfOpenInterval) {
  EXPECT_NEAR(wrap_angle(2 * kPi - 0.5), -0.5, 1e-12);
  EXPECT_NEAR(wrap_angle(-2 * kPi + 0.5), 0.5, 1e-12);
  EXPECT_NEAR(wrap_angle(kPi), -kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(21 * kPi), -kPi, 1e-9);
}

TEST(RodControllerModes, DiscreteZeroHoldsAndOnesRunAtFullPower) {
  RodController c(config_for(kDefenseTravel_m));
  ASSERT_TRUE(c.set_command(make(Mode::Discrete, 0, 1), 0).ok);
  RodOutput out = c.update(at(0.001));
  EXPECT_TRUE(out.lateral.hold);
  EXPECT_FALSE(out.rotary.hold);
  EXPECT_EQ(out.rotary.u, 1.0);
  ASSERT_TRUE(c.set_command(make(Mode::Discrete, -1, 0), 0.002).ok);
  out = c.update(at(0.002));
  EXPECT_FALSE(out.lateral.hold);
  EXPECT_EQ(out.lateral.u, -1.0);
  EXPECT_TRUE(out.rotary.hold);
}

TEST(RodControllerModes, PowerPassesThroughAndHoldHolds) {
  RodController c(config_for(kDefenseTravel_m));
  EXPECT_TRUE(c.update(at(0)).lateral.hold);  // no command yet
  ASSERT_TRUE(c.set_command(make(Mode::Power, 0.25, -0.5), 0).ok);
  RodOutput out = c.update(at(0.001));
  EXPECT_EQ(out.lateral.u, 0.25);
  EXPECT_EQ(out.rotary.u, -0.5);
  ASSERT_TRUE(c.set_command(make(Mode::Hold, 0, 0), 0.002).ok);
  out = c.update(at(0.002));
  EXPECT_TRUE(out.lateral.hold);
  EXPECT_TRUE(out.rotary.hold);
}

TEST(RodControllerLimits, PushingIntoTheTravelLimitBecomesHold) {
  RodController c(config_for(kDefenseTravel_m));
  const double inside_margin_m = kDefenseTravel_m - 0.002;  // default margin 5 mm
  ASSERT_TRUE(c.set_command(make(Mode::Power, 1, 0.5), 0).ok);
  RodOutput out = c.update(at(0.001, inside_margin_m));
  EXPECT_TRUE(out.lateral.hold);
  EXPECT_FALSE(out.rotary.hold);  // the rotary axis has no travel limit
  // Away from the bumper is allowed, and so is pushing outward short of the margin.
  ASSERT_TRUE(c.set_command(make(Mode::Discrete, -1, 0), 0.002).ok);
  EXPECT_EQ(c.update(at(0.002, inside_margin_m)).lateral.u, -1.0);
  ASSERT_TRUE(c.set_command(make(Mode::Discrete, -1, 0), 0.003).ok);
  EXPECT_TRUE(c.update(at(0.003, -inside_margin_m)).lateral.hold);
  ASSERT_TRUE(c.set_command(make(Mode::Power, 1, 0), 0.004).ok);
  EXPECT_EQ(c.update(at(0.004, kDefenseTravel_m - 0.006)).lateral.u, 1.0);
}

TEST(RodControllerLimits, FullPowerOnThePlantEndsHoldingAtTheEnd) {
  ClosedLoop loop(config_for(kMidfieldTravel_m), lateral_plant(kMidfieldTravel_m), rotary_plant());
  RodOutput out;
  for (int i = 0; i < 300; ++i) {
    if (i % 20 == 0) loop.controller.set_command(make(Mode::Discrete, 1, 0), loop.time_s);
    out = loop.tick();
  }
  EXPECT_TRUE(out.lateral.hold);
  // From full speed the rod brakes into the bumper zone: within the last 5 mm of travel.
  EXPECT_GT(loop.lateral_plant.position(), kMidfieldTravel_m - 0.005);
}

TEST(RodControllerLimits, SpeedLimitScalesThePowerDown) {
  ControllerConfig config = config_for(kDefenseTravel_m);
  config.limits.max_lateral_speed_mps = 1.75;    // half the motor's 3.5 m/s
  config.limits.max_angular_speed_radps = 20.0;  // a quarter of the motor's 80 rad/s
  RodController c(config);
  ASSERT_TRUE(c.set_command(make(Mode::Discrete, 1, -1), 0).ok);
  RodOutput out = c.update(at(0));
  EXPECT_DOUBLE_EQ(out.lateral.u, 0.5);
  EXPECT_DOUBLE_EQ(out.rotary.u, -0.25);
  // Below the limit a power is left as it is: u keeps meaning a fraction of the motor's speed.
  ASSERT_TRUE(c.set_command(make(Mode::Power, -0.3, 0.1), 0.001).ok);
  out = c.update(at(0.001));
  EXPECT_DOUBLE_EQ(out.lateral.u, -0.3);
  EXPECT_DOUBLE_EQ(out.rotary.u, 0.1);
}

TEST(RodControllerLimits, SpeedLimitHoldsInClosedLoopTargets) {
  ControllerConfig config = config_for(kDefenseTravel_m);
  config.limits.max_lateral_speed_mps = 1.0;
  ClosedLoop loop(config, lateral_plant(kDefenseTravel_m), rotary_plant());
  double peak_speed_mps = 0;
  for (int i = 0; i < 400; ++i) {
    if (i % 20 == 0) loop.controller.set_command(make(Mode::Target, -0.9, 0), loop.time_s);
    loop.tick();
    peak_speed_mps = std::max(peak_speed_mps, std::abs(loop.lateral_plant.speed()));
  }
  EXPECT_LE(peak_speed_mps, 1.0 + 1e-9);
  EXPECT_NEAR(loop.lateral_plant.position(), -0.9 * kDefenseTravel_m, 2e-4);
}

TEST(RodControllerCommands, RefusedCommandKeepsThePreviousOne) {
  RodController c(config_for(kDefenseTravel_m));
  ASSERT_TRUE(c.set_command(make(Mode::Power, 0.5, 0.5), 0).ok);
  const CommandResult r = c.set_command(make(Mode::Power, 0.2, kNaN), 0.01);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.reason, "rotary: not a finite number (nan)");
  EXPECT_FALSE(c.set_command(make(Mode::Target, -1.5, 0), 0.01).ok);
  EXPECT_FALSE(c.set_command(make(Mode::Power, 0, 0), kNaN).ok);
  EXPECT_EQ(c.refused_commands(), 3u);
  EXPECT_EQ(c.command().lateral, 0.5);
  const RodOutput out = c.update(at(0.02));
  EXPECT_EQ(out.lateral.u, 0.5);
  EXPECT_EQ(out.rotary.u, 0.5);
}

TEST(RodControllerWatchdog, TripsToHoldAfterWatchdogAndReArms) {
  ControllerConfig config = config_for(kDefenseTravel_m);
  config.watchdog_s = 0.05;
  RodController c(config);
  ASSERT_TRUE(c.set_command(make(Mode::Power, 0.5, -0.5), 1.0).ok);
  EXPECT_FALSE(c.update(at(1.05)).lateral.hold);  // exactly watchdog_s later: still in force
  EXPECT_FALSE(c.watchdog_tripped());
  const RodOutput tripped = c.update(at(1.051));
  EXPECT_TRUE(tripped.lateral.hold);
  EXPECT_TRUE(tripped.rotary.hold);
  EXPECT_TRUE(c.watchdog_tripped());
  EXPECT_EQ(c.watchdog_trips(), 1u);
  EXPECT_TRUE(c.update(at(1.2)).lateral.hold);
  EXPECT_EQ(c.watchdog_trips(), 1u);  // one trip, however long it lasts

  ASSERT_TRUE(c.set_command(make(Mode::Power, 0.5, -0.5), 1.2).ok);
  EXPECT_FALSE(c.watchdog_tripped());
  EXPECT_EQ(c.update(at(1.201)).lateral.u, 0.5);
}

TEST(RodControllerWatchdog, TripsWhenTheClockRestarts) {
  RodController c(config_for(kDefenseTravel_m));
  ASSERT_TRUE(c.set_command(make(Mode::Power, 0.5, 0), 100.0).ok);
  EXPECT_FALSE(c.update(at(100.01)).lateral.hold);
  // A simulator reset: the command from before it must not stay in force until t = 100.
  EXPECT_TRUE(c.update(at(0.0)).lateral.hold);
  EXPECT_TRUE(c.watchdog_tripped());
}

TEST(RodControllerPrimitives, RunOnScheduleFromArrivalAndHoldAfterEnd) {
  RodController c(config_for(kDefenseTravel_m));
  RodCommand cmd;
  cmd.mode = Mode::Primitives;
  cmd.lateral_primitives = {{{0.0, 0.5}, {0.02, -0.3}, {0.05, 1.0}}, 0.08};
  cmd.rotary_primitives = {{{0.01, 1.0}}, 0.03};
  const double t0 = 2.0;
  ASSERT_TRUE(c.set_command(cmd, t0).ok);
  struct Expect {
    double t_s;
    bool lateral_hold;
    double lateral_u;
    bool rotary_hold;
    double rotary_u;
  };
  // Each boundary probed 1 µs either side: the schedule is exact to far better than that.
  const double eps = 1e-6;
  const Expect schedule[] = {
      {0.0, false, 0.5, true, 0},           {0.010 - eps, false, 0.5, true, 0},
      {0.010 + eps, false, 0.5, false, 1},  {0.020 - eps, false, 0.5, false, 1},
      {0.020 + eps, false, -0.3, false, 1}, {0.030 - eps, false, -0.3, false, 1},
      {0.030 + eps, false, -0.3, true, 0},  {0.050 - eps, false, -0.3, true, 0},
      {0.050 + eps, false, 1.0, true, 0},   {0.080 - eps, false, 1.0, true, 0},
      {0.080 + eps, true, 0, true, 0},      {0.095, true, 0, true, 0},
  };
  for (const Expect& e : schedule) {
    const RodOutput out = c.update(at(t0 + e.t_s));
    SCOPED_TRACE(e.t_s);
    EXPECT_EQ(out.lateral.hold, e.lateral_hold);
    if (!e.lateral_hold) {
      EXPECT_EQ(out.lateral.u, e.lateral_u);
    }
    EXPECT_EQ(out.rotary.hold, e.rotary_hold);
    if (!e.rotary_hold) {
      EXPECT_EQ(out.rotary.u, e.rotary_u);
    }
  }
}

TEST(RodControllerPrimitives, WatchdogWaitsForALongSequenceToEnd) {
  RodController c(config_for(kDefenseTravel_m));  // watchdog 0.1 s
  RodCommand cmd;
  cmd.mode = Mode::Primitives;
  cmd.rotary_primitives = {{{0.0, 0.2}}, 0.5};
  ASSERT_TRUE(c.set_command(cmd, 0).ok);
  EXPECT_EQ(c.update(at(0.3)).rotary.u, 0.2);
  EXPECT_FALSE(c.watchdog_tripped());
  EXPECT_TRUE(c.update(at(0.5)).rotary.hold);  // the sequence's own end
  EXPECT_FALSE(c.watchdog_tripped());
  c.update(at(0.501));
  EXPECT_TRUE(c.watchdog_tripped());
}

TEST(RodControllerFeedback, EstimatesSpeedAndRefusesNonFiniteFeedback) {
  RodController c(config_for(kDefenseTravel_m));
  ASSERT_TRUE(c.set_command(make(Mode::Power, 0.5, 0.5), 0).ok);
  c.update(at(0.000, 0.010, 1.0));
  c.update(at(0.001, 0.011, 1.02));
  EXPECT_NEAR(c.lateral_speed_mps(), 1.0, 1e-9);
  EXPECT_NEAR(c.angular_speed_radps(), 20.0, 1e-9);
  const RodOutput out = c.update(at(0.002, kNaN, 1.04));
  EXPECT_TRUE(out.lateral.hold);
  EXPECT_TRUE(out.rotary.hold);
  EXPECT_EQ(c.bad_feedbacks(), 1u);
  EXPECT_NEAR(c.lateral_speed_mps(), 1.0, 1e-9);  // the bad sample changed nothing
}

TEST(RodControllerConfig, RefusesASpeedLimitAboveTheMotor) {
  ControllerConfig config;
  config.limits.max_lateral_speed_mps = 4.0;
  EXPECT_THROW(RodController{config}, std::invalid_argument);
  config = {};
  config.limits.travel_margin_m = config.limits.travel_m;
  EXPECT_THROW(RodController{config}, std::invalid_argument);
}

}  // namespace
}  // namespace foos::control

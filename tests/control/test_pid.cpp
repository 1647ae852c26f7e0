#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "foos/control/pid.h"

namespace foos::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(Pid, TargetStepGivesNoDerivativeKick) {
  Pid pid({.kp = 0.5, .ki = 0, .kd = 10.0, .integral_limit = 0});
  pid.update(0.0, 0.0, 0.001);
  // Derivative on the error would add kd·0.2/0.001 = 2000 here and saturate.
  const double u = pid.update(0.2, 0.0, 0.001);
  EXPECT_NEAR(u, 0.5 * 0.2, 1e-12);  // exactly the P term
}

TEST(Pid, DerivativeActsOnTheMeasurementRate) {
  Pid pid({.kp = 1.0, .ki = 0, .kd = 0.01, .integral_limit = 0});
  pid.update(0.1, 0.0, 0.001);
  // Measurement moving at +5 units/s toward the target brakes: 1·0.095 - 0.01·5.
  EXPECT_NEAR(pid.update(0.1, 0.005, 0.001), 0.095 - 0.05, 1e-9);
  EXPECT_NEAR(pid.update_error(0.095, 5.0, 0.001), 0.095 - 0.05, 1e-12);
}

TEST(Pid, OutputIsClampedToTheLimit) {
  Pid pid({.kp = 100.0, .ki = 0, .kd = 0, .integral_limit = 0});
  EXPECT_EQ(pid.update(1.0, 0.0, 0.001), 1.0);
  EXPECT_EQ(pid.update(-1.0, 0.0, 0.001), -1.0);
  Pid limited({.kp = 100.0, .ki = 0, .kd = 0, .integral_limit = 0}, 0.4);
  EXPECT_EQ(limited.update(1.0, 0.0, 0.001), 0.4);
  EXPECT_EQ(limited.update(-1.0, 0.0, 0.001), -0.4);
}

TEST(Pid, IntegralStaysWithinItsLimit) {
  Pid pid({.kp = 0, .ki = 10.0, .kd = 0, .integral_limit = 0.3});
  for (int i = 0; i < 10000; ++i) pid.update_error(0.05, 0.0, 0.001);
  EXPECT_NEAR(pid.integral_term(), 0.3, 1e-12);
}

// Drives a unit-speed integrator plant (x' = u) from 0 to `target` and returns the overshoot.
template <typename Controller>
double integrator_overshoot(Controller&& update, double target) {
  double x = 0, peak = 0;
  const double dt = 0.001;
  for (int i = 0; i < 20000; ++i) {
    x += update(target, x, dt) * dt;
    peak = std::max(peak, x - target);
  }
  return peak;
}

TEST(Pid, AntiWindupBoundsTheOvershootAfterLongSaturation) {
  const PidGains gains{.kp = 2.0, .ki = 2.0, .kd = 0, .integral_limit = 100.0};
  // Saturated for ~4.5 s on the way to 5: a naive integrator gathers ki·∫e ≈ 20 by then.
  Pid pid(gains);
  const double overshoot =
      integrator_overshoot([&](double t, double x, double dt) { return pid.update(t, x, dt); }, 5);

  double naive_integral = 0;
  const double naive_overshoot = integrator_overshoot(
      [&](double t, double x, double dt) {
        naive_integral += gains.ki * (t - x) * dt;
        return std::clamp(gains.kp * (t - x) + naive_integral, -1.0, 1.0);
      },
      5);
  // Measured 0.10 (2%) against the naive 4.05; tolerance 5% of the 5-unit step.
  EXPECT_LT(overshoot, 0.05 * 5);
  EXPECT_GT(naive_overshoot, 1.0);
}

TEST(Pid, BadTimeStepsAndInputsNeverGiveNaN) {
  Pid pid({.kp = 1.0, .ki = 5.0, .kd = 0.1, .integral_limit = 0.5});
  for (double dt : {0.0, -0.001, kNaN, kInf, 0.001}) {
    const double u = pid.update(0.3, 0.1, dt);
    EXPECT_TRUE(std::isfinite(u)) << "dt " << dt;
  }
  EXPECT_EQ(pid.update(kNaN, 0.1, 0.001), 0.0);
  EXPECT_EQ(pid.update(0.3, kInf, 0.001), 0.0);
  EXPECT_EQ(pid.update_error(0.1, kNaN, 0.001), 0.0);
  EXPECT_TRUE(std::isfinite(pid.integral_term()));
  EXPECT_TRUE(std::isfinite(pid.update(0.3, 0.1, 0.001)));
}

TEST(Pid, ZeroTimeStepDoesNotIntegrate) {
  Pid pid({.kp = 0, .ki = 1.0, .kd = 0, .integral_limit = 1.0});
  pid.update_error(0.5, 0.0, 0.0);
  pid.update_error(0.5, 0.0, -1.0);
  EXPECT_EQ(pid.integral_term(), 0.0);
}

TEST(Pid, ResetClearsIntegralAndRate) {
  Pid pid({.kp = 0, .ki = 1.0, .kd = 1.0, .integral_limit = 1.0});
  pid.update(1.0, 0.0, 0.01);
  pid.update(1.0, 0.5, 0.01);
  pid.reset();
  EXPECT_EQ(pid.integral_term(), 0.0);
  // After reset the first sample has no rate, whatever the jump from before.
  EXPECT_NEAR(pid.update(1.0, 0.9, 0.01), 0.1 * 0.01, 1e-12);
}

TEST(Pid, RefusesBadGains) {
  EXPECT_THROW(Pid({.kp = -1, .ki = 0, .kd = 0, .integral_limit = 0}), std::invalid_argument);
  EXPECT_THROW(Pid({.kp = kNaN, .ki = 0, .kd = 0, .integral_limit = 0}), std::invalid_argument);
  EXPECT_THROW(Pid({}, 1.5), std::invalid_argument);
  EXPECT_THROW(Pid({}, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace foos::control

// Paper 000's lock: the feedback classification on hand-built ball tracks, eq. 1's updates on
// given feedback sequences, the ball model's prediction, and the spread of the right waiting
// parameters the rig's per-figure errors give.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "foos/starkick/experiment.h"

namespace foos::starkick {
namespace {

// A ball at x0 moving at v until t_stop, then as `after` says; angle 1.0 rad throughout.
std::vector<LockTrackSample> track(double x0, double v, double t_stop,
                                   const std::function<double(double)>& after, double t_end) {
  std::vector<LockTrackSample> out;
  const double x_stop = x0 + v * t_stop;
  for (double t = 0; t <= t_end + 1e-9; t += 0.005)
    out.push_back({t, t < t_stop ? x0 + v * t : after(t - t_stop), t < t_stop ? 1.2 : 0.97});
  (void)x_stop;
  return out;
}

TEST(LockClassification, BallStoppedUnderTheFigureIsLockedWithItsAngleAndPosition) {
  // Runs in at 0.6 m/s from -40 mm, stops at 44 mm (t = 0.14 s) and stays.
  const auto t = track(
      -0.040, 0.6, 0.14, [](double) { return 0.044; }, 0.4);
  const LockFeedback fb = classify_lock_track(t, 0.10);
  ASSERT_EQ(fb.outcome, LockOutcome::Locked);
  EXPECT_NEAR(fb.x_l_m, 0.044, 0.0005);  // the rest window reaches back into the last 4 mm
  EXPECT_NEAR(fb.a_l_rad, 0.97, 1e-9);
}

TEST(LockClassification, BallRunningPastTheUntouchableLineIsUntouched) {
  const auto t = track(
      -0.040, 0.6, 10, [](double) { return 0.0; }, 0.4);
  EXPECT_EQ(classify_lock_track(t, 0.10).outcome, LockOutcome::Untouched);
}

TEST(LockClassification, BallBouncedBackIsTooFast) {
  // Reaches 20 mm at t = 0.1 s, then comes back at 0.3 m/s.
  const auto t = track(
      -0.040, 0.6, 0.10, [](double s) { return 0.020 - 0.3 * s; }, 0.4);
  EXPECT_EQ(classify_lock_track(t, 0.08).outcome, LockOutcome::TooFast);
}

TEST(LockClassification, NoisyStopWithinTheBandIsStillLocked) {
  // +-1.5 mm of alternating noise on a stopped ball stays inside the 4 mm rest band.
  const auto t = track(
      -0.040, 0.6, 0.14,
      [](double s) { return 0.044 + (static_cast<int>(s / 0.005) % 2 ? 0.0015 : -0.0015); }, 0.4);
  EXPECT_EQ(classify_lock_track(t, 0.10).outcome, LockOutcome::Locked);
}

LockLearnerConfig deterministic() {
  LockLearnerConfig c;
  c.stochastic_rounding = false;
  return c;
}

TEST(LockLearnerEq1, UntouchedLowersTheAngleByOneUnitAndTooFastRaisesIt) {
  LockLearner l(deterministic(), 1.00, 0.040, 1);
  const double s_a = l.config().s_a_rad;
  l.update({LockOutcome::Untouched});
  EXPECT_NEAR(l.a_w(), 1.00 - s_a, 1e-12);
  l.update({LockOutcome::Untouched});
  EXPECT_NEAR(l.a_w(), 1.00 - 2 * s_a, 1e-12);
  const LockUpdate up = l.update({LockOutcome::TooFast});
  EXPECT_EQ(up.f_a, 1);
  EXPECT_EQ(up.d_a, 1);  // never locked here: not discounted
  EXPECT_NEAR(l.a_w(), 1.00 - s_a, 1e-12);
  EXPECT_NEAR(l.x_w(), 0.040, 1e-12);  // d_x = 0 while the angle stays within its limits
}

TEST(LockLearnerEq1, NewBestLockKeepsTheAngleAndStepsXwTowardXl) {
  LockLearner l(deterministic(), 1.00, 0.040, 1);
  const LockUpdate up = l.update({LockOutcome::Locked, 1.02, 0.050});
  EXPECT_EQ(up.f_a, 0);
  EXPECT_EQ(up.d_x, 1);
  EXPECT_NEAR(l.a_w(), 1.00, 1e-12);
  EXPECT_NEAR(l.x_w(), 0.040 + l.config().s_x_m, 1e-12);
  EXPECT_EQ(l.state().best_x_l_m, 0.050);
}

TEST(LockLearnerEq1, LockBeyondTheBestPointLowersTheAngleDiscountedByLocks) {
  LockLearner l(deterministic(), 1.00, 0.040, 1);
  l.update({LockOutcome::Locked, 1.02, 0.040});  // best at x_l = 40 mm; x_w stays (|dx| < s_x/2)
  EXPECT_NEAR(l.x_w(), 0.040, 1e-12);
  // Locked 20 mm beyond the best with a lower a_l: f_a = -0.5 (saturated), d_a = 1/(1 + 1).
  const LockUpdate up = l.update({LockOutcome::Locked, 0.98, 0.060});
  EXPECT_DOUBLE_EQ(up.f_a, -0.5);
  EXPECT_DOUBLE_EQ(up.d_a, 0.5);
  EXPECT_EQ(up.angle_units, 0);  // round(-0.25) = 0: a well-tried set barely moves
  EXPECT_EQ(l.locks_here(), 2);
  // Failing at a set locked twice: d_a = 1/3, round(1/3) = 0, the set is kept.
  l.update({LockOutcome::Untouched});
  EXPECT_NEAR(l.a_w(), 1.00, 1e-12);
}

TEST(LockLearnerEq1, AngleLimitTurnsTheUpdateIntoXw) {
  LockLearnerConfig c = deterministic();
  c.a_max_rad = 1.01;
  LockLearner l(c, 1.00, 0.040, 1);
  const LockUpdate up = l.update({LockOutcome::TooFast});
  EXPECT_EQ(up.d_x, 1);
  EXPECT_NEAR(l.a_w(), 1.00, 1e-12);
  EXPECT_NEAR(l.x_w(), 0.040 + c.s_x_m, 1e-12);
}

TEST(LockLearnerEq1, StochasticRoundingKeepsTheExpectedStep) {
  // From a set locked once, a failure moves d_a * f_a = 0.5 units on average.
  LockLearnerConfig c;
  int moved = 0;
  for (uint64_t seed = 0; seed < 400; ++seed) {
    LockLearner l(c, 1.00, 0.040, seed);
    l.update({LockOutcome::Locked, 1.0, 0.040});
    l.update({LockOutcome::Untouched});
    moved += l.a_w() < 1.0 - 1e-9;
  }
  EXPECT_NEAR(moved / 400.0, 0.5, 0.08);
}

TEST(LockInitialGuess, FromFigureAndBallGeometry) {
  // Toe's lower edge at the top of the ball: cos a = (78 - 35 - 7) / 74.
  const auto [a, x] = initial_lock_guess(0.078, 0.074, 0.014, 0.035);
  EXPECT_NEAR(a, std::acos(36.0 / 74.0), 1e-12);
  EXPECT_NEAR(x, 0.074 * std::sin(a) - 0.0175, 1e-12);
}

TEST(BallModel, PredictsAtConstantSpeed) {
  BallEstimate e;
  e.visible = true;
  e.capture_time_s = 1.0;
  e.x_m = 0.1;
  e.vx_mps = 0.5;
  EXPECT_DOUBLE_EQ(predict_x(e, 1.04), 0.12);
}

TEST(BallModel, SensorEstimateFollowsARollingBallWithinNoise) {
  RigConfig rc;
  TableRig rig(rc, 3);
  rig.reset(0, 1.5708);
  rig.pass(0.6, 0);
  rig.run(0.2);
  const BallEstimate e = rig.sensor().estimate(rig.time_s());
  ASSERT_TRUE(e.visible);
  // The estimate is latency_s old; projected to now it lands on the true ball within 3 mm.
  EXPECT_NEAR(predict_x(e, rig.time_s()), rig.state().ball.x_m, 0.003);
  EXPECT_NEAR(e.vx_mps, rig.state().ball.vx_mps, 0.05);
}

TEST(LockOnTheRig, InitialGuessLocksAMediumPassOnAnErrorFreeFigure) {
  RigConfig rc;
  rc.angle_error_range_rad = rc.x_error_range_m = 0;
  TableRig rig(rc, 1);
  const auto [a0, x0] = initial_lock_guess(rig.model());
  const LockTrial t = run_lock(rig, LockActionConfig{}, a0, x0, 0.55);
  EXPECT_TRUE(t.turned);
  EXPECT_EQ(t.feedback.outcome, LockOutcome::Locked);
  EXPECT_TRUE(t.truly_pinned);  // the classification agrees with the simulator
}

TEST(LockOnTheRig, AFirmPassIsTooFastAtTheInitialGuessAndLocksWhenTheFigureTurnsLater) {
  // The paper's "too fast": a 1.05 m/s pass meets the foot coming down in front of it at the
  // initial guess and bounces off; waiting a little higher and turning later (x_w 65 mm) the
  // foot lands on the ball instead. Ten trials each, with the drives' non-repeatability.
  RigConfig rc;
  rc.angle_error_range_rad = rc.x_error_range_m = 0;
  TableRig rig(rc, 1);
  const auto [a0, x0] = initial_lock_guess(rig.model());
  int too_fast_at_guess = 0, locked_later = 0;
  for (int k = 0; k < 10; ++k) {
    too_fast_at_guess +=
        run_lock(rig, LockActionConfig{}, a0, x0, 1.05).feedback.outcome == LockOutcome::TooFast;
    locked_later += run_lock(rig, LockActionConfig{}, 1.10, 0.065, 1.05).feedback.outcome ==
                    LockOutcome::Locked;
  }
  EXPECT_GE(too_fast_at_guess, 9);
  EXPECT_GE(locked_later, 7);
}

TEST(Repeatability, ACommandStartsWithinTheDrawnDelayAndTheRodStopsNearItsTarget) {
  RigConfig rc;
  TableRig rig(rc, 3);
  control::RodCommand turn;
  turn.mode = control::Mode::Primitives;
  turn.rotary_primitives.steps = {{0.0, -0.5}};
  turn.rotary_primitives.end_s = 0.05;
  double first = 1, last = 0, lateral_sd = 0;
  for (int k = 0; k < 40; ++k) {
    rig.reset(0.0, 1.0);
    lateral_sd += std::pow(rig.feedback().lateral_m, 2) / 40;
    const double t0 = rig.time_s(), a0 = rig.feedback().angle_rad;
    ASSERT_TRUE(rig.command(turn).ok);
    while (rig.feedback().angle_rad > a0 - 0.005 && rig.time_s() - t0 < 0.05)
      rig.run(rig.model().step_s);
    // The drive's own 10 ms latency and lag come on top of the drawn delay.
    const double moved_s = rig.time_s() - t0;
    first = std::min(first, moved_s), last = std::max(last, moved_s);
  }
  EXPECT_GT(last - first, 0.0025);  // the drawn delay spans 0-4 ms, in 1 ms physics steps
  EXPECT_LT(last - first, 0.0055);
  EXPECT_NEAR(std::sqrt(lateral_sd), rc.repeatability.lateral_sigma_m, 0.0004);
}

TEST(PerFigureErrors, RightWaitingParametersSpreadAsThePaperMeasured) {
  // The extremes of the error ranges move the right (a_w, x_w) of a figure by about as much as
  // the paper's spread across figures: a_w over 0.31 rad (0.74-1.05), x_w over 32 mm (29-61).
  RigConfig rc;
  TableRig rig(rc, 1);
  auto& f = const_cast<sim2d::FigureModel&>(rig.model().figures[rig.figure()]);
  const std::vector<double> speeds{0.45, 0.65, 0.85};
  std::vector<double> a, x;
  for (double sa : {-1.0, 1.0})
    for (double sx : {-1.0, 1.0}) {
      f.angle_offset_rad = sa * rc.angle_error_range_rad;
      f.x_offset_m = sx * rc.x_error_range_m;
      const RightLockParameters r =
          right_lock_parameters(rig, LockActionConfig{}, speeds, 0.08, 0.010);
      a.push_back(r.a_w_rad);
      x.push_back(r.x_w_m);
    }
  const double a_spread =
      *std::max_element(a.begin(), a.end()) - *std::min_element(a.begin(), a.end());
  const double x_spread =
      *std::max_element(x.begin(), x.end()) - *std::min_element(x.begin(), x.end());
  std::printf("right a_w %.3f..%.3f rad, x_w %.1f..%.1f mm\n",
              *std::min_element(a.begin(), a.end()), *std::max_element(a.begin(), a.end()),
              1e3 * *std::min_element(x.begin(), x.end()),
              1e3 * *std::max_element(x.begin(), x.end()));
  EXPECT_GT(a_spread, 0.20);  // the paper: 0.31 rad
  EXPECT_LT(a_spread, 0.45);
  EXPECT_GT(x_spread, 0.020);  // the paper: 32 mm
  EXPECT_LT(x_spread, 0.045);
}

}  // namespace
}  // namespace foos::starkick

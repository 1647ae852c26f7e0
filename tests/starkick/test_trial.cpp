// The Star-Kick trial state machine without a table (what the in-process experiment and
// foos-starkick both run): the turn when the prediction reaches x_w, giving up on a ball that
// never comes, the slide-kick only after a lock, its end on a goal, and the learners updated
// once per trial.
#include <gtest/gtest.h>

#include "foos/starkick/trial.h"

namespace foos::starkick {
namespace {

class Trial : public ::testing::Test {
 protected:
  ExperimentConfig config;
  Demonstration demo = synthesise_human_slide_kick();
  LockLearner lock{config.lock_learner, 1.0, 0.050, 7};
  SlideKickLearner slide{config.slide_kick, demo};
  static constexpr double kRodX = 0.225;
  TrialMachine machine{config, 3, 1, 10, kRodX, 0.0, lock, slide};

  // A ball rolling at v along +x, seen with no delay.
  static BallEstimate ball_at(double t, double x0, double v) {
    return {true, x0 + v * t, 0.0, v, 0.0, t};
  }
};

TEST_F(Trial, TurnsWhenThePredictionReachesTheWaitingPosition) {
  const TrialSetup setup = machine.start(1, 0.8);
  EXPECT_EQ(setup.a_w_rad, 1.0);
  EXPECT_EQ(setup.speed_mps, 0.8);
  EXPECT_EQ(machine.phase(), TrialMachine::Phase::Resetting);
  EXPECT_FALSE(machine.step({0.0, ball_at(0, -0.075, 0.8)}));  // not before the table is ready
  machine.table_ready(0.0);
  // x_w = 50 mm past the rod, 35 ms ahead: the turn is due once x(t + 0.035) >= 0.275.
  const double due = (kRodX + 0.050 + 0.075) / 0.8 - config.lock.prediction_dt_s;
  double turned_at = -1;
  for (int k = 0; k < 200 && turned_at < 0; ++k) {
    const double t = 0.005 * k;
    if (auto c = machine.step({t, ball_at(t, -0.075, 0.8), 0.0, 1.0})) {
      EXPECT_EQ(c->mode, control::Mode::Primitives);
      EXPECT_EQ(c->rotary_primitives.steps[0].u, config.lock.turn_power);
      turned_at = t;
    }
  }
  EXPECT_NEAR(turned_at, due, 0.005 + 1e-9);  // on the first frame at or after it
}

TEST_F(Trial, ABallThatNeverComesEndsTheTrialUntouchedAfterTheGiveUpTime) {
  machine.start(1, 0.4);
  machine.table_ready(10.0);
  int steps = 0;
  for (double t = 10.0; !machine.done() && t < 20; t += 0.02, ++steps)
    machine.step({t, BallEstimate{}, 0.0, 1.0});
  ASSERT_TRUE(machine.done());
  EXPECT_EQ(machine.record().lock.outcome, LockOutcome::Untouched);
  EXPECT_FALSE(machine.record().slide_kick);
  EXPECT_EQ(steps, 101);              // 2.0 s of 20 ms decisions, and the one at 2.0 s
  EXPECT_EQ(lock.state().trials, 1);  // the lock learner learned from it, once
}

TEST_F(Trial, ALockedBallIsSlideKickedAfterTheSettleTimeAndAGoalEndsIt) {
  machine.start(1, 0.6);
  machine.table_ready(0.0);
  // The ball comes, is stopped under the foot (x 45 mm past the rod) and stays: locked.
  double t = 0;
  for (; machine.phase() == TrialMachine::Phase::Locking; t += 0.005) {
    const double x = std::min(-0.075 + 0.6 * t, kRodX + 0.045);
    machine.step(
        {t, {true, x, 0.0, x < kRodX + 0.045 ? 0.6 : 0.0, 0.0, t}, 0.0, 1.0, nullptr, true, 10});
  }
  ASSERT_EQ(machine.record().lock.outcome, LockOutcome::Locked);
  EXPECT_TRUE(machine.record().truly_pinned);
  ASSERT_EQ(machine.phase(), TrialMachine::Phase::Settling);
  const double locked_at = t - 0.005;
  std::optional<control::RodCommand> kick;
  for (; !kick; t += 0.001) kick = machine.step({t, {}, 0.01, 1.0});
  EXPECT_NEAR(t - 0.001 - locked_at, config.settle_s, 1e-6);
  EXPECT_EQ(kick->mode, control::Mode::Primitives);
  ASSERT_EQ(machine.phase(), TrialMachine::Phase::Kicking);
  for (int k = 0; k < 30; ++k, t += 0.001) machine.step({t, {}, 0.01 + 0.001 * k, 1.0});
  const std::vector<sim2d::Event> goal{{sim2d::EventType::Goal, t, -1, -1, 0, 5.0}};
  const auto hold = machine.step({t, {}, 0.04, 1.0, &goal, false});
  ASSERT_TRUE(machine.done());
  EXPECT_EQ(hold->mode, control::Mode::Hold);
  EXPECT_TRUE(machine.record().goal);
  EXPECT_EQ(machine.record().reward, 1.0);
  EXPECT_EQ(machine.record().feedback.t_s.size(), 4u);  // 0, 10, 20, 30 ms of encoder samples
  EXPECT_EQ(slide.state().trials, 1);
}

}  // namespace
}  // namespace foos::starkick

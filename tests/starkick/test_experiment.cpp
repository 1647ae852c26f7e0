// The experiment loop: trials run, the slide-kick follows a lock, a saved session resumes, and
// the shipped demonstration file loads.
#include <gtest/gtest.h>

#include <filesystem>

#include "foos/starkick/files.h"

namespace foos::starkick {
namespace {

TEST(Experiment, SlideKickRunsOnlyAfterALockAndRewardsFollowThePaper) {
  Experiment e(ExperimentConfig{}, synthesise_human_slide_kick(), 5);
  for (int i = 0; i < 8; ++i) {
    const TrialRecord r = e.run_trial();
    EXPECT_EQ(r.slide_kick, r.lock.outcome == LockOutcome::Locked);
    EXPECT_TRUE(r.reward == 0 || r.reward == 0.5 || r.reward == 1);
    EXPECT_EQ(r.reward == 1, r.goal);
    if (r.slide_kick) {
      EXPECT_GT(r.feedback.t_s.size(), 50u);
    }
  }
  EXPECT_EQ(e.lock_learner().state().trials, 8);
}

TEST(Experiment, ASavedSessionResumesWhereItStopped) {
  Experiment a(ExperimentConfig{}, synthesise_human_slide_kick(), 6);
  for (int i = 0; i < 6; ++i) a.run_trial();
  const std::string path =
      (std::filesystem::temp_directory_path() / "foos_starkick_session.pb").string();
  save_learned_state(path, a.learned());
  Experiment b(ExperimentConfig{}, synthesise_human_slide_kick(), 6, load_learned_state(path));
  EXPECT_EQ(b.lock_learner().a_w(), a.lock_learner().a_w());
  EXPECT_EQ(b.lock_learner().x_w(), a.lock_learner().x_w());
  EXPECT_EQ(b.lock_learner().state().trials, 6);
  EXPECT_EQ(b.slide_kick_learner().state().trials, a.slide_kick_learner().state().trials);
  EXPECT_EQ(b.slide_kick_learner().command().rotary_primitives.steps.size(),
            a.slide_kick_learner().command().rotary_primitives.steps.size());
}

TEST(ShippedDemonstration, LoadsAndIsLabelledSynthesised) {
  const Demonstration d = load_demonstration(FOOS_SOURCE_DIR "/learning/demos/slide_kick_synth.pb");
  EXPECT_EQ(d, synthesise_human_slide_kick());
}

}  // namespace
}  // namespace foos::starkick

namespace foos::starkick {
namespace {

TEST(Experiment, ASeedsSessionRunsItsTrialsThenEvaluatesBothParameterSets) {
  const Demonstration demo = synthesise_human_slide_kick();
  const SeedRun run = run_seed(ExperimentConfig{}, demo, 3, 4, 3);
  ASSERT_EQ(run.trials.size(), 4u);
  EXPECT_EQ(run.trials.back().trial, 4);
  EXPECT_EQ(run.learned.lock.trials, 4);
  ASSERT_TRUE(run.first && run.final);
  EXPECT_EQ(run.final->a_w_rad, run.learned.lock.a_w_rad);  // the learned parameters, frozen
  EXPECT_GE(run.first->lock_rate, 0.0);
  EXPECT_LE(run.first->lock_rate, 1.0);
  ExperimentConfig baseline;
  baseline.learn = false;
  EXPECT_FALSE(run_seed(baseline, demo, 3, 2, 3).first);  // nothing learned: nothing to compare
  EXPECT_EQ(smooth({0, 3, 6}, 1), (std::vector<double>{1.5, 3, 4.5}));
  double m = 0, sd = 0;
  mean_sd({{1, 2}, {3}}, 0, m, sd);
  EXPECT_EQ(m, 2.0);
  EXPECT_NEAR(sd, std::sqrt(2.0), 1e-12);
  EXPECT_EQ(window_mean({{1, 2, 3}, {5}}, 0, 2), 8.0 / 3);
}

}  // namespace
}  // namespace foos::starkick

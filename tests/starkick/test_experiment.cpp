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

// A Star-Kick session as foos-starkick runs it on DDS, here against an in-process table loop
// (control::TableLoop, the controllers at foos-control's 10 ms, decisions every 20 ms): it sets
// each trial's table up, plays and classifies the trials, learns, saves its state after every
// trial, is done after its trials, and the next session continues from the file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "foos/control/table_loop.h"
#include "foos/starkick/files.h"
#include "foos/starkick/session.h"

namespace foos::starkick {
namespace {

class SessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    state_file_ = ::testing::TempDir() + "starkick-session-" + std::to_string(::getpid()) + ".pb";
    std::filesystem::remove(state_file_);
  }
  void TearDown() override { std::filesystem::remove(state_file_); }

  // Plays the session to its end on the loop; returns the finished trials and the table time
  // each took, from its reset to its end.
  std::vector<std::pair<TrialRecord, double>> play(Session& s) {
    control::TableLoop loop(model_, {}, {10, 20});
    sim2d::TableState state;
    std::vector<sim2d::Event> events;
    std::vector<std::pair<TrialRecord, double>> trials;
    double trial_start = 0;
    for (int steps = 0; !s.done() && steps < 2'000'000; ++steps) {
      if (!loop.decision_due(state)) {
        loop.step(model_, state, &events);
        continue;
      }
      if (s.wants_reset()) {
        const double t = state.time_s;
        state = s.next_trial();
        state.time_s = t;  // the table's clock runs on, as foos-sim's does
        loop.reset();
        events.clear();
        s.table_ready(t);
        trial_start = t;
      }
      const auto& rod = state.rods[kRod];
      BallEstimate ball;
      if (state.ball.in_play)
        ball = {true,        state.ball.x_m, state.ball.y_m, state.ball.vx_mps, state.ball.vy_mps,
                state.time_s};
      const Session::Step step =
          s.step({state.time_s, ball, rod.lateral.position, rod.rotary.position, &events,
                  state.ball.in_play, state.ball.pinned_by});
      events.clear();
      EXPECT_EQ(step.save_error, "");
      if (step.command) {
        const control::CommandResult ok = loop.rod(kRod).set_command(*step.command, state.time_s);
        EXPECT_TRUE(ok.ok) << ok.reason;
      }
      if (step.finished) trials.emplace_back(*step.finished, state.time_s - trial_start);
      loop.step(model_, state, &events);
    }
    return trials;
  }

  static constexpr int kRod = 3;  // home.attack, RigConfig's
  ExperimentConfig config_;
  sim2d::TableModel model_ = sim2d::build_model(sim2d::TableConfig::defaults(), 11);
  Demonstration demo_ = synthesise_human_slide_kick();
  std::string state_file_;
};

TEST_F(SessionTest, PlaysItsTrialsLearnsSavesAfterEachAndTheNextSessionContinues) {
  Session first(config_, model_, demo_, {8, 1, 1, state_file_}, std::nullopt);
  const auto [a0, x0] = initial_lock_guess(model_);
  EXPECT_EQ(first.lock().a_w(), a0);
  EXPECT_TRUE(first.wants_reset());
  const auto trials = play(first);
  ASSERT_TRUE(first.done());
  ASSERT_EQ(trials.size(), 8u);
  EXPECT_EQ(first.played(), 8);
  int locks = 0, goals = 0;
  for (size_t i = 0; i < trials.size(); ++i) {
    const TrialRecord& r = trials[i].first;
    EXPECT_EQ(r.trial, static_cast<int>(i) + 1);
    // Each trial's pass from the pass distribution's range, ended within the lock's give-up,
    // observation and slide-kick times (and a decision period).
    EXPECT_GE(r.pass_speed_mps, config_.rig.pass.speed_min_mps);
    EXPECT_LE(r.pass_speed_mps, config_.rig.pass.speed_max_mps);
    EXPECT_LE(trials[i].second, config_.lock.give_up_s + config_.lock.observe_s + config_.settle_s +
                                    config_.evaluate_s + 0.02 + 1e-9);
    locks += r.lock.outcome == LockOutcome::Locked;
    goals += r.goal;
    EXPECT_EQ(r.slide_kick, r.lock.outcome == LockOutcome::Locked) << "trial " << r.trial;
  }
  // It plays the paper's trials: on this table (seed 11) 6 of the 8 lock and 3 score; at
  // least one of each shows the lock turns the figure down and the slide-kick kicks.
  EXPECT_GT(locks, 0);
  EXPECT_GT(goals, 0);
  EXPECT_EQ(first.locks(), locks);
  EXPECT_EQ(first.goals(), goals);
  // It learned: the lock learner counted every trial and left the initial guess.
  EXPECT_EQ(first.lock().state().trials, 8);
  EXPECT_TRUE(first.lock().a_w() != a0 || first.lock().x_w() != x0);

  // The file is the state after the last trial; a session from it goes on at trial 9.
  ASSERT_TRUE(std::filesystem::exists(state_file_));
  const LearnedState saved = load_learned_state(state_file_);
  EXPECT_EQ(saved.lock.trials, 8);
  EXPECT_EQ(saved.lock.a_w_rad, first.lock().a_w());
  Session next(config_, model_, demo_, {2, 1, 1, state_file_}, saved);
  EXPECT_EQ(next.trial(), 8);
  EXPECT_EQ(next.lock().a_w(), first.lock().a_w());
  const auto more = play(next);
  ASSERT_EQ(more.size(), 2u);
  EXPECT_EQ(more[0].first.trial, 9);
  EXPECT_EQ(load_learned_state(state_file_).lock.trials, 10);
}

TEST_F(SessionTest, WithoutLearningItKeepsTheInitialGuess) {
  ExperimentConfig frozen = config_;
  frozen.learn = false;
  Session s(frozen, model_, demo_, {5, 1, 1, ""}, std::nullopt);
  const auto [a0, x0] = initial_lock_guess(model_);
  ASSERT_EQ(play(s).size(), 5u);
  EXPECT_EQ(s.lock().a_w(), a0);
  EXPECT_EQ(s.lock().x_w(), x0);
  EXPECT_FALSE(std::filesystem::exists(state_file_));
}

TEST(PassSpeed, DrawsFromTheTruncatedDistribution) {
  PassConfig p;
  std::mt19937_64 rng(3);
  double sum = 0;
  for (int i = 0; i < 2000; ++i) {
    const double v = draw_pass_speed(p, rng);
    ASSERT_GE(v, p.speed_min_mps);
    ASSERT_LE(v, p.speed_max_mps);
    sum += v;
  }
  // The truncated normal's mean, mu + sigma (phi(a) - phi(b)) / (Phi(b) - Phi(a)) = 0.781 m/s
  // here, within 3 standard errors of the sample mean (sd about 0.24 m/s, so 0.016 m/s).
  const double a = (p.speed_min_mps - p.speed_mean_mps) / p.speed_sigma_mps;
  const double b = (p.speed_max_mps - p.speed_mean_mps) / p.speed_sigma_mps;
  auto phi = [](double z) { return std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI); };
  auto Phi = [](double z) { return 0.5 * (1 + std::erf(z / std::sqrt(2.0))); };
  const double mean = p.speed_mean_mps + p.speed_sigma_mps * (phi(a) - phi(b)) / (Phi(b) - Phi(a));
  EXPECT_NEAR(mean, 0.781, 0.001);
  EXPECT_NEAR(sum / 2000, mean, 0.016);
  p.speed_min_mps = p.speed_max_mps = 5.0;  // out of reach: the mean
  EXPECT_EQ(draw_pass_speed(p, rng), p.speed_mean_mps);
}

}  // namespace
}  // namespace foos::starkick

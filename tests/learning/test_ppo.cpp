// PPO learns a tiny task within a small step budget, from a fixed seed.
#include <gtest/gtest.h>

#include <cmath>

#include "foos/learning/ppo.h"

namespace foos::learning {
namespace {

// One "rod" on a line: its position p and the ball's g in [-1, 1] are observed; the first
// ternary action moves p by -0.1, 0 or +0.1 (the second is ignored). Reward +1 for each step
// that ends within 0.1 of the ball, 20 steps an episode: a random policy earns about 2, the
// best about 17.
class ReachTask : public Task {
 public:
  std::string name() const override { return "reach"; }
  int observation_size() const override { return 2; }
  int controlled_rods() const override { return 1; }
  void reset(uint64_t seed) override {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    p_ = u(rng);
    g_ = u(rng);
    steps_ = 0;
  }
  StepResult step(const Action& a) override {
    p_ = std::clamp(p_ + 0.1 * (a.discrete.at(0) - 1), -1.0, 1.0);
    ++steps_;
    StepResult r;
    r.reward = std::abs(p_ - g_) < 0.1 ? 1.0 : 0.0;
    r.truncated = steps_ >= 20;
    return r;
  }
  void observe(float* out) const override {
    out[0] = static_cast<float>(p_);
    out[1] = static_cast<float>(g_);
  }
  const sim2d::TableState& state() const override { return state_; }
  const sim2d::TableModel& model() const override { return model_; }
  ActionSpace action_space() const override { return ActionSpace::Discrete; }
  int side() const override { return 0; }
  ObservationLayout layout() const override { return {}; }  // not a table's observation
  std::vector<control::Role> controlled_roles() const override { return {}; }

 private:
  double p_ = 0, g_ = 0;
  int steps_ = 0;
  sim2d::TableModel model_{};
  sim2d::TableState state_{};
};

TEST(Ppo, LearnsToReachTheBallWithinASmallBudget) {
  Hyperparameters hp;
  hp.num_envs = 16;
  hp.buffer_size = 16 * 64;
  hp.batch_size = 256;
  hp.num_epoch = 4;
  hp.hidden_units = 32;
  hp.num_layers = 2;
  hp.learning_rate = 3e-3;
  hp.beta = 1e-3;
  hp.max_steps = 60000;
  hp.gamma = 0.9;
  hp.seed = 3;
  TaskBatch batch(
      hp.num_envs, [](int) { return std::make_unique<ReachTask>(); }, hp.seed, 1);
  Ppo ppo(hp, batch);
  ppo.iterate();
  const double first = ppo.stats().mean_return;
  while (ppo.stats().steps < hp.max_steps) ppo.iterate();
  RecordProperty("first_return", std::to_string(first));
  RecordProperty("last_return", std::to_string(ppo.stats().mean_return));
  // From about 2 (random) to well past half the best.
  EXPECT_LT(first, 5.0);
  EXPECT_GT(ppo.stats().mean_return, 10.0) << "first " << first;
  EXPECT_GT(ppo.stats().entropy, 0.0);
}

TEST(Ppo, RefusesABufferThatIsNotAMultipleOfTheTables) {
  Hyperparameters hp;
  hp.buffer_size = 100;
  hp.batch_size = 50;
  TaskBatch batch(
      3, [](int) { return std::make_unique<ReachTask>(); }, 1, 1);
  EXPECT_THROW(Ppo(hp, batch), std::invalid_argument);
}

}  // namespace
}  // namespace foos::learning

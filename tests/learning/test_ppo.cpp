// PPO learns tiny tasks within a small step budget, from a fixed seed, with discrete and
// continuous actions; checkpoints restore the learner bit-exactly and refuse another run's shape.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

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

// A one-dimensional reach with a continuous action: the goal g in [-1, 1] is observed and the
// first action is the position to go to (clamped to [-1, 1] as a task's PID target; the second
// is ignored). Reward -|position - g| per step, 10 steps an episode: the initial Gaussian
// (mean 0, sigma 1) earns about -7, the best 0.
class ContinuousReachTask : public ReachTask {
 public:
  std::string name() const override { return "continuous_reach"; }
  void reset(uint64_t seed) override {
    std::mt19937_64 rng(seed);
    g_ = std::uniform_real_distribution<double>(-1, 1)(rng);
    steps_ = 0;
  }
  StepResult step(const Action& a) override {
    const double p = std::clamp<double>(a.continuous.at(0), -1.0, 1.0);
    ++steps_;
    StepResult r;
    r.reward = -std::abs(p - g_);
    r.truncated = steps_ >= 10;
    return r;
  }
  void observe(float* out) const override {
    out[0] = static_cast<float>(g_);
    out[1] = static_cast<float>(steps_) / 10.f;
  }
  ActionSpace action_space() const override { return ActionSpace::Continuous; }

 private:
  double g_ = 0;
  int steps_ = 0;
};

Hyperparameters continuous_hp() {
  Hyperparameters hp;
  hp.action_space = ActionSpace::Continuous;
  hp.num_envs = 16;
  hp.buffer_size = 16 * 32;
  hp.batch_size = 128;
  hp.num_epoch = 4;
  hp.hidden_units = 32;
  hp.num_layers = 2;
  hp.learning_rate = 3e-3;
  hp.beta = 0;
  hp.max_steps = 30000;
  hp.gamma = 0.5;
  hp.seed = 5;
  return hp;
}

TEST(Ppo, ContinuousActionsLearnAOneDimensionalReach) {
  const Hyperparameters hp = continuous_hp();
  TaskBatch batch(
      hp.num_envs, [](int) { return std::make_unique<ContinuousReachTask>(); }, hp.seed, 1);
  Ppo ppo(hp, batch);
  ASSERT_TRUE(ppo.continuous());
  // The initial means: lateral 0, rotation (odd outputs) mid-range 0.5; sigma 1.
  const Eigen::MatrixXf probe = Eigen::MatrixXf::Zero(2, 1);
  const std::vector<Action> greedy = ppo.act_greedy(probe);
  ASSERT_EQ(greedy[0].continuous.size(), 2u);
  EXPECT_NEAR(greedy[0].continuous[0], 0.0, 0.05);
  EXPECT_NEAR(greedy[0].continuous[1], 0.5, 0.05);
  EXPECT_EQ(ppo.log_std(), Eigen::VectorXf::Zero(2));
  ppo.iterate();
  const double first = ppo.stats().mean_return;
  while (ppo.stats().steps < hp.max_steps) ppo.iterate();
  RecordProperty("first_return", std::to_string(first));
  RecordProperty("last_return", std::to_string(ppo.stats().mean_return));
  EXPECT_LT(first, -5.0);
  EXPECT_GT(ppo.stats().mean_return, -2.0) << "first " << first;
  // The reached action's log std went down (less exploration where it pays).
  EXPECT_LT(ppo.log_std()(0), -0.3);
  // The greedy action goes to the goal.
  Eigen::MatrixXf obs(2, 2);
  obs << -0.6f, 0.5f, 0.f, 0.f;
  const std::vector<Action> to_goal = ppo.act_greedy(obs);
  EXPECT_NEAR(to_goal[0].continuous[0], -0.6, 0.25);
  EXPECT_NEAR(to_goal[1].continuous[0], 0.5, 0.25);
  // The exported policy carries the Gaussian.
  const Policy p = ppo.export_policy();
  EXPECT_EQ(p.action_space, ActionSpace::Continuous);
  EXPECT_EQ(p.continuous_size, 2);
  EXPECT_TRUE(p.discrete_branches.empty());
  ASSERT_EQ(p.log_std.size(), 2u);
  EXPECT_EQ(p.log_std[0], ppo.log_std()(0));
  EXPECT_EQ(check_policy(p), "");
}

// Resuming from a checkpoint, what is checked: learner A trains k iterations and writes a
// checkpoint file, then trains m more. Learner B ran the same k iterations on an identical batch
// of tables (same seed, so its tables are in the same state as A's were at the checkpoint), had
// its whole learner state overwritten by a third, unrelated run's checkpoint (other seed: other
// networks, Adam moments, generator, counters), then restored A's file and trained the same m
// iterations. Everything the learning depends on (both networks, log std, both Adam states,
// normaliser, generator, step / update / episode counters, hence the learning-rate schedule)
// must then equal A's bit for bit. The tables' state is not in a checkpoint (a resumed `foos
// train` runs fresh tables); B's tables equal A's only because both ran the same k iterations.
void check_resume_is_bit_exact(const Hyperparameters& hp, const TaskBatch::Factory& make) {
  const std::string path = ::testing::TempDir() + "ppo-resume-" + std::to_string(getpid()) + "-" +
                           to_string(hp.action_space) + ".pb";
  TaskBatch batch_a(hp.num_envs, make, 11, 1), batch_b(hp.num_envs, make, 11, 1);
  Ppo a(hp, batch_a), b(hp, batch_b);
  for (int i = 0; i < 3; ++i) a.iterate(), b.iterate();
  save_checkpoint(path, a.checkpoint());
  for (int i = 0; i < 3; ++i) a.iterate();

  Hyperparameters other = hp;
  other.seed = hp.seed + 1000;
  TaskBatch batch_z(hp.num_envs, make, 99, 1);
  Ppo z(other, batch_z);
  for (int i = 0; i < 2; ++i) z.iterate();
  b.restore(z.checkpoint());
  ASSERT_NE(b.policy().parameters(), a.policy().parameters());
  b.restore(load_checkpoint(path));
  for (int i = 0; i < 3; ++i) b.iterate();

  Checkpoint ca = a.checkpoint(), cb = b.checkpoint();
  EXPECT_EQ(ca.steps, 6u * hp.buffer_size);
  EXPECT_EQ(ca.updates, 6u);
  ca.wall_time_s = cb.wall_time_s = 0;  // the one thing that may differ
  EXPECT_TRUE(ca.policy.policy_network == cb.policy.policy_network);
  EXPECT_TRUE(ca.policy.value_network == cb.policy.value_network);
  EXPECT_EQ(ca.policy.log_std, cb.policy.log_std);
  EXPECT_TRUE(ca.policy.normalizer == cb.policy.normalizer);
  EXPECT_TRUE(ca.policy_adam == cb.policy_adam);
  EXPECT_TRUE(ca.value_adam == cb.value_adam);
  EXPECT_EQ(ca.rng_state, cb.rng_state);
  EXPECT_TRUE(ca == cb);
  std::filesystem::remove(path);
}

TEST(Ppo, CheckpointRestoreIterateIsBitExactDiscrete) {
  Hyperparameters hp;
  hp.num_envs = 8;
  hp.buffer_size = 8 * 16;
  hp.batch_size = 64;
  hp.hidden_units = 16;
  hp.num_layers = 2;
  hp.normalize = true;
  hp.max_steps = 2000;
  hp.seed = 7;
  check_resume_is_bit_exact(hp, [](int) { return std::make_unique<ReachTask>(); });
}

TEST(Ppo, CheckpointRestoreIterateIsBitExactContinuous) {
  Hyperparameters hp = continuous_hp();
  hp.num_envs = 8;
  hp.buffer_size = 8 * 16;
  hp.batch_size = 64;
  hp.normalize = true;
  hp.beta = 5e-3;
  hp.max_steps = 2000;
  check_resume_is_bit_exact(hp, [](int) { return std::make_unique<ContinuousReachTask>(); });
}

TEST(Ppo, RestoreRefusesAnotherRunsShape) {
  Hyperparameters hp;
  hp.num_envs = 4;
  hp.buffer_size = 64;
  hp.batch_size = 32;
  hp.hidden_units = 8;
  TaskBatch batch(
      4, [](int) { return std::make_unique<ReachTask>(); }, 1, 1);
  Ppo ppo(hp, batch);
  const Checkpoint good = ppo.checkpoint();
  auto refusal = [&](const Checkpoint& c) -> std::string {
    try {
      ppo.restore(c);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(refusal(good), "");

  Checkpoint task = good;
  task.policy.task = "tick_tack";
  EXPECT_NE(refusal(task).find("it trains the task 'tick_tack', this run 'reach'"),
            std::string::npos);

  Hyperparameters wide = hp;
  wide.hidden_units = 16;
  TaskBatch other_batch(
      4, [](int) { return std::make_unique<ReachTask>(); }, 1, 1);
  const Checkpoint wider = Ppo(wide, other_batch).checkpoint();
  EXPECT_NE(refusal(wider).find("its policy network has layers [2, 16, 16, 6], this run's [2, 8, "
                                "8, 6]"),
            std::string::npos)
      << refusal(wider);

  TaskBatch continuous_batch(
      4, [](int) { return std::make_unique<ContinuousReachTask>(); }, 1, 1);
  Hyperparameters chp = hp;
  chp.action_space = ActionSpace::Continuous;
  Checkpoint continuous = Ppo(chp, continuous_batch).checkpoint();
  continuous.policy.task = "reach";
  EXPECT_NE(refusal(continuous).find("its action space is continuous, this run's discrete"),
            std::string::npos)
      << refusal(continuous);

  Hyperparameters normalized = hp;
  normalized.normalize = true;
  TaskBatch norm_batch(
      4, [](int) { return std::make_unique<ReachTask>(); }, 1, 1);
  EXPECT_NE(refusal(Ppo(normalized, norm_batch).checkpoint()).find("normalize"), std::string::npos);
  // A refused checkpoint leaves the learner as it was.
  EXPECT_EQ(ppo.policy().parameters(), Ppo(hp, batch).policy().parameters());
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

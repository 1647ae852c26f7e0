// PolicyRunner: a trained policy outside training gives the same greedy actions as the
// trainer, refuses bad observations and bad policies, and runs continuous (Gaussian) policies
// from the Policy struct's layout.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "foos/learning/policy_runner.h"
#include "foos/learning/ppo.h"
#include "foos/learning/task_factory.h"

namespace foos::learning {
namespace {

Hyperparameters tiny_hp(bool normalize) {
  Hyperparameters hp;
  hp.num_envs = 4;
  hp.buffer_size = 4 * 32;
  hp.batch_size = 64;
  hp.num_epoch = 2;
  hp.hidden_units = 16;
  hp.num_layers = 2;
  hp.normalize = normalize;
  hp.learning_rate = 3e-3;
  hp.seed = 5;
  hp.threads = 1;
  return hp;
}

// Observations of tick-tack episodes played by the runner itself (so they cover what the
// policy meets), and the trainer's greedy actions on them.
void expect_same_greedy_actions(bool normalize) {
  const Hyperparameters hp = tiny_hp(normalize);
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  TaskBatch batch(
      hp.num_envs, [&](int) { return make_task(hp, model); }, hp.seed, 1);
  Ppo ppo(hp, batch);
  for (int i = 0; i < 2; ++i) ppo.iterate();
  const Policy policy = ppo.export_policy();
  if (normalize) {
    ASSERT_FALSE(policy.normalizer.mean.empty());
  }
  PolicyRunner runner(policy);
  ASSERT_EQ(runner.rods(), 1);

  auto task = make_task(hp, model);
  std::vector<float> obs(task->observation_size());
  int compared = 0, moving = 0;
  for (uint64_t episode = 0; episode < 3; ++episode) {
    task->reset(100 + episode);
    for (int t = 0; t < 60; ++t) {
      task->observe(obs.data());
      const Action mine = runner.act(obs);
      const Eigen::Map<const Eigen::MatrixXf> column(obs.data(), obs.size(), 1);
      const Action theirs = ppo.act_greedy(column).at(0);
      ASSERT_EQ(mine.discrete, theirs.discrete) << "episode " << episode << " step " << t;
      ++compared;
      moving += mine.discrete[0] != 1 || mine.discrete[1] != 1;
      if (task->step(mine).terminal) break;
    }
  }
  EXPECT_GT(compared, 20);
  (void)moving;
}

TEST(PolicyRunner, GreedyActionsEqualTheTrainersWithoutNormalizer) {
  expect_same_greedy_actions(false);
}

TEST(PolicyRunner, GreedyActionsEqualTheTrainersWithNormalizer) {
  expect_same_greedy_actions(true);
}

TEST(PolicyRunner, NormalizesAsPpoDoes) {
  RunningNormalizer ref;
  ref.init(3);
  Eigen::MatrixXf batch(3, 4);
  batch << 1, 2, 3, 4, -1, 0.5f, 7, 2, 100, 0, -100, 1e-3f;
  ref.update(batch);
  Policy p;
  p.task = "hand_made";
  p.observation_size = 3;
  p.discrete_branches = {3, 3};
  p.policy_network = {{3, 6}, Activation::kTanh, std::vector<float>(6 * 4, 0.1f)};
  p.value_network = {{3, 1}, Activation::kTanh, std::vector<float>(4, 0.f)};
  p.normalizer.count = ref.count;
  p.normalizer.mean.assign(ref.mean.data(), ref.mean.data() + 3);
  p.normalizer.var.assign(ref.var.data(), ref.var.data() + 3);
  PolicyRunner runner(p);
  Eigen::MatrixXf x(3, 1);
  x << 2.5f, 1e6f, -0.25f;  // the second is clipped to +10
  const std::vector<float> mine = runner.normalized(std::vector<float>(x.data(), x.data() + 3));
  ref.apply(x);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(mine[i], x(i)) << i;
  EXPECT_EQ(mine[1], 10.f);
}

Policy hand_made_continuous() {
  // One rod: 2 inputs -> 2 means, linear: mean = W x + b.
  Policy p;
  p.task = "tick_tack";
  p.action_space = ActionSpace::Continuous;
  p.observation_size = 2;
  p.continuous_size = 2;
  // W column-major (outputs x inputs): W = [[1, 2], [3, 4]], b = [0.5, -0.5].
  p.policy_network = {{2, 2}, Activation::kTanh, {1, 3, 2, 4, 0.5f, -0.5f}};
  p.value_network = {{2, 1}, Activation::kTanh, {0, 0, 0}};
  p.log_std = {std::log(0.1f), std::log(0.2f)};
  return p;
}

TEST(PolicyRunner, ContinuousGreedyActionsAreTheMeans) {
  PolicyRunner runner(hand_made_continuous());
  EXPECT_EQ(runner.rods(), 1);
  const Action a = runner.act(std::vector<float>{1.f, -1.f});
  ASSERT_EQ(a.continuous.size(), 2u);
  EXPECT_FLOAT_EQ(a.continuous[0], 1 - 2 + 0.5f);
  EXPECT_FLOAT_EQ(a.continuous[1], 3 - 4 - 0.5f);
  EXPECT_TRUE(a.discrete.empty());
}

TEST(PolicyRunner, ContinuousStochasticActionsSpreadByTheStd) {
  PolicyRunner runner(hand_made_continuous(), 42);
  const int n = 4000;
  double sum[2] = {0, 0}, sq[2] = {0, 0};
  for (int i = 0; i < n; ++i) {
    const Action a = runner.act(std::vector<float>{0.f, 0.f}, false);
    for (int k = 0; k < 2; ++k)
      sum[k] += a.continuous[k], sq[k] += a.continuous[k] * a.continuous[k];
  }
  const double mean0 = sum[0] / n, mean1 = sum[1] / n;
  EXPECT_NEAR(mean0, 0.5, 0.01);
  EXPECT_NEAR(mean1, -0.5, 0.02);
  EXPECT_NEAR(std::sqrt(sq[0] / n - mean0 * mean0), 0.1, 0.01);
  EXPECT_NEAR(std::sqrt(sq[1] / n - mean1 * mean1), 0.2, 0.02);
  // The same seed, the same draws.
  PolicyRunner a(hand_made_continuous(), 7), b(hand_made_continuous(), 7);
  EXPECT_EQ(a.act(std::vector<float>{0.3f, 0.1f}, false).continuous,
            b.act(std::vector<float>{0.3f, 0.1f}, false).continuous);
}

TEST(PolicyRunner, DiscreteStochasticActionsFollowTheSoftmax) {
  // Logits independent of the input: branch 0 = [0, log 3, 0] -> p = [0.2, 0.6, 0.2].
  Policy p;
  p.task = "hand_made";
  p.observation_size = 1;
  p.discrete_branches = {3, 3};
  std::vector<float> params(6 * 1 + 6, 0.f);
  params[6 + 1] = std::log(3.f);
  params[6 + 5] = 5.f;  // branch 1 almost surely 2
  p.policy_network = {{1, 6}, Activation::kTanh, params};
  p.value_network = {{1, 1}, Activation::kTanh, {0, 0}};
  PolicyRunner runner(p, 3);
  EXPECT_EQ(runner.act(std::vector<float>{0.f}).discrete, std::vector<int>({1, 2}));
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 3000; ++i) ++counts[runner.act(std::vector<float>{0.f}, false).discrete[0]];
  EXPECT_NEAR(counts[1] / 3000.0, 0.6, 0.04);
  EXPECT_NEAR(counts[0] / 3000.0, 0.2, 0.04);
}

TEST(PolicyRunner, RefusesNonFiniteAndWrongSizedObservations) {
  PolicyRunner runner(hand_made_continuous());
  for (float bad :
       {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    try {
      runner.act(std::vector<float>{0.f, bad});
      FAIL() << "a non-finite observation was acted on";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("observation[1]"), std::string::npos) << e.what();
    }
  }
  try {
    runner.act(std::vector<float>{0.f, 1.f, 2.f});
    FAIL() << "a wrong-sized observation was acted on";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("3 values"), std::string::npos) << e.what();
  }
}

TEST(PolicyRunner, RefusesAnInconsistentPolicy) {
  Policy p = hand_made_continuous();
  p.policy_network.parameters.pop_back();
  EXPECT_THROW(PolicyRunner{p}, std::invalid_argument);
  p = hand_made_continuous();
  p.log_std[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(PolicyRunner{p}, std::invalid_argument);
}

TEST(PolicyRunner, LoadNamesTheFile) {
  const std::string dir = ::testing::TempDir() + "policy-runner-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const std::string good = dir + "/good.pb", bad = dir + "/bad.pb";
  save_policy(good, hand_made_continuous());
  EXPECT_EQ(PolicyRunner::load(good).policy(), hand_made_continuous());
  std::ofstream(bad) << "not a policy";
  try {
    PolicyRunner::load(bad);
    FAIL() << "a corrupt file loaded";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace foos::learning

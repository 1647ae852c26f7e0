// PPO (Schulman et al. 2017) as ML-Agents runs it, on a TaskBatch: rollouts of time_horizon
// decision steps on every table (buffer_size = time_horizon x tables), GAE(lambda) advantages
// with bootstrapping at the horizon and at truncation, num_epoch passes over the buffer in
// minibatches of batch_size: clipped surrogate, value loss, entropy bonus; advantage
// normalisation per minibatch, optional running observation normalisation, linear or constant
// learning rate, global gradient-norm clipping. Separate policy and value networks
// (hidden_units x num_layers). Discrete ternary actions (two per controlled rod).
#pragma once

#include <chrono>
#include <deque>
#include <random>

#include "foos/learning/checkpoint.h"
#include "foos/learning/distributions.h"
#include "foos/learning/hyperparameters.h"
#include "foos/learning/mlp.h"
#include "foos/learning/task_batch.h"

namespace foos::learning {

// Running mean and variance of the observations (Chan et al.'s parallel update).
struct RunningNormalizer {
  Eigen::VectorXd mean, var;
  double count = 1e-4;
  void init(int size);
  void update(const Eigen::Ref<const Eigen::MatrixXf>& batch);  // size x n
  void apply(Eigen::Ref<Eigen::MatrixXf> batch) const;          // in place, clipped to +-10
};

struct PpoStats {
  int64_t steps = 0;  // decision steps, all tables
  int updates = 0;
  int64_t episodes = 0;
  double mean_return = 0;  // over the last 100 episodes
  double mean_length = 0;
  double policy_loss = 0, value_loss = 0, entropy = 0, approx_kl = 0, clip_fraction = 0;
  double learning_rate = 0;
  double sim_s = 0, inference_s = 0, update_s = 0;  // wall time spent in each, cumulative
};

class Ppo {
 public:
  using Matrix = Eigen::MatrixXf;
  Ppo(const Hyperparameters& hp, TaskBatch& batch);

  // One rollout and one update.
  void iterate();
  const PpoStats& stats() const { return stats_; }

  const Mlp<float>& policy() const { return policy_; }
  const Mlp<float>& value() const { return value_; }
  const RunningNormalizer& normalizer() const { return normalizer_; }
  int branches() const { return dist_.num_branches(); }
  // The trained policy as a file's content (checkpoint.h), for foos eval and foos-agent.
  Policy export_policy() const;

  // The most likely actions for raw observations (observation size x n), as the task's
  // Action (discrete indices 0..2).
  std::vector<Action> act_greedy(const Eigen::Ref<const Matrix>& observations) const;

 private:
  void rollout();
  void update();
  Matrix normalized(const Eigen::Ref<const Matrix>& obs) const;

  Hyperparameters hp_;
  TaskBatch& batch_;
  int obs_size_, n_, horizon_;
  Mlp<float> policy_, value_;
  MultiCategorical<float> dist_;
  Adam<float> policy_adam_, value_adam_;
  RunningNormalizer normalizer_;
  std::mt19937_64 rng_;
  ParallelFor pool_;  // the update's policy and value steps side by side

  // The rollout buffer, one column per (step, table), step-major.
  Matrix obs_;               // normalised observations
  Eigen::MatrixXi actions_;  // branches x T n
  Eigen::RowVectorXf logp_, values_, rewards_, advantages_, returns_;
  std::vector<uint8_t> dones_;
  std::vector<float> current_obs_;  // tables x obs, row-major (TaskBatch's layout)

  mutable MlpWorkspace<float> policy_ws_, value_ws_;
  MlpGradients<float> policy_grad_, value_grad_;
  std::deque<double> recent_returns_, recent_lengths_;
  PpoStats stats_;
};

}  // namespace foos::learning

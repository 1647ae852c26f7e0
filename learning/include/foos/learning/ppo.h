// PPO (Schulman et al. 2017) as ML-Agents runs it, on a TaskBatch: rollouts of time_horizon
// decision steps on every table (buffer_size = time_horizon x tables), GAE(lambda) advantages
// with bootstrapping at the horizon and at truncation, num_epoch passes over the buffer in
// minibatches of batch_size: clipped surrogate, value loss, entropy bonus; advantage
// normalisation per minibatch, optional running observation normalisation, linear or constant
// learning rate, global gradient-norm clipping. Separate policy and value networks
// (hidden_units x num_layers). Discrete ternary actions (two per controlled rod) or continuous
// ones: a diagonal Gaussian whose means are the policy network's outputs and whose log standard
// deviations are a learned, state-independent vector (ML-Agents), initially 0 (sigma 1, as
// ML-Agents); samples are stored raw (log-probs are of the unclamped sample) and the task clamps
// them. Each rod's rotation mean starts mid-range: the output bias of the odd outputs (rotation
// targets in [0, 1]) is initialised to 0.5, so the exported network carries the offset itself.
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
  double wall_s = 0;  // wall time spent in iterate(), cumulative (restored from checkpoints)
  // Task::metric_names() and the mean of each Task::metrics() over the last 100 episodes.
  std::vector<std::string> metric_names;
  std::vector<double> mean_metrics;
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
  bool continuous() const { return continuous_; }
  // The Gaussian's log std (continuous; empty for discrete).
  const Eigen::VectorXf& log_std() const { return log_std_; }
  // The trained policy as a file's content (checkpoint.h), for foos eval and foos-agent.
  Policy export_policy() const;

  // Everything the learner needs to go on: the policy (with the normaliser), both Adam states
  // (the policy's over the network's parameters then log_std), steps, episodes, updates, the
  // sampling generator's state, to_yaml() of the hyperparameters, stats().wall_s. `lesson` is
  // left 0 for the trainer to fill in.
  Checkpoint checkpoint() const;
  // Replaces the learner's state by a checkpoint's (what checkpoint() wrote). The tables are not
  // part of it and go on as they are: a resumed trainer runs fresh tables (the episodes that were
  // in flight at the kill are lost, nothing before the checkpoint). The last-100-episode windows
  // of stats() start empty. Refuses (std::invalid_argument, "checkpoint: ...") a checkpoint of
  // another task, action space, observation size, action shape, network shape or activation, or
  // normalisation setting, leaving this learner untouched.
  void restore(const Checkpoint& checkpoint);
  // Resets every table now (a lesson change with require_reset). Between iterate() calls only.
  void reset_tables();
  // The episodes that ended during the last iterate() (for the curriculum).
  const std::vector<EpisodeEnd>& last_episodes() const { return last_episodes_; }

  // The most likely actions for raw observations (observation size x n), as the task's
  // Action: discrete indices 0..2, or the Gaussian's means (unclamped) for continuous.
  std::vector<Action> act_greedy(const Eigen::Ref<const Matrix>& observations) const;

 private:
  void rollout();
  void update();
  Matrix normalized(const Eigen::Ref<const Matrix>& obs) const;

  Hyperparameters hp_;
  TaskBatch& batch_;
  int obs_size_, n_, horizon_;
  bool continuous_;
  int dims_;  // continuous action dimensions (2 per controlled rod)
  Mlp<float> policy_, value_;
  MultiCategorical<float> dist_;
  DiagonalGaussian<float> gauss_;
  Eigen::VectorXf log_std_, log_std_grad_;
  Adam<float> policy_adam_, value_adam_;
  RunningNormalizer normalizer_;
  std::mt19937_64 rng_;
  ParallelFor pool_;  // the update's policy and value steps side by side

  // The rollout buffer, one column per (step, table), step-major.
  Matrix obs_;                 // normalised observations
  Eigen::MatrixXi actions_;    // branches x T n (discrete)
  Matrix continuous_actions_;  // dims x T n, raw samples (continuous)
  Eigen::RowVectorXf logp_, values_, rewards_, advantages_, returns_;
  std::vector<uint8_t> dones_;
  std::vector<float> current_obs_;  // tables x obs, row-major (TaskBatch's layout)

  mutable MlpWorkspace<float> policy_ws_, value_ws_;
  MlpGradients<float> policy_grad_, value_grad_;
  std::deque<double> recent_returns_, recent_lengths_;
  std::deque<std::vector<double>> recent_metrics_;
  std::vector<EpisodeEnd> last_episodes_;
  PpoStats stats_;
};

}  // namespace foos::learning

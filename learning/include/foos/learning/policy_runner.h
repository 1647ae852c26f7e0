// Runs a trained policy (checkpoint.h's Policy) outside training: `foos eval` on in-process
// tables and the `foos-agent` service on DDS. No DDS here. The observation goes through the
// policy's saved normaliser exactly as Ppo applies it ((x - mean) / sqrt(var + 1e-8), clipped
// to +-10), then the policy network; greedy actions are the most likely ones (argmax per ternary
// branch, the Gaussian's means), stochastic ones are drawn from a seeded generator.
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "foos/learning/checkpoint.h"
#include "foos/learning/mlp.h"
#include "foos/learning/observation.h"

namespace foos::learning {

class PolicyRunner {
 public:
  // Refuses an inconsistent policy (check_policy) with std::invalid_argument naming the field;
  // also a normaliser with a non-finite mean or a negative or non-finite variance. `seed`
  // drives the stochastic actions only.
  explicit PolicyRunner(Policy policy, uint64_t seed = 0);
  // load_policy(path) then the checks above; every error names the path.
  static PolicyRunner load(const std::string& path, uint64_t seed = 0);

  const Policy& policy() const { return policy_; }
  int observation_size() const { return policy_.observation_size; }
  ActionSpace action_space() const { return policy_.action_space; }
  // Rods the actions drive: two values (lateral, rotation) per rod.
  int rods() const;

  // The action for one raw observation (observation_size() floats). Throws
  // std::invalid_argument for a wrong size or a non-finite entry (naming its index): such an
  // observation is never acted on.
  Action act(std::span<const float> observation, bool greedy = true);
  // The observation as the network sees it (normalised and clipped; a copy when the policy has
  // no normaliser). Same checks as act().
  std::vector<float> normalized(std::span<const float> observation) const;
  // The policy network's raw outputs (logits or means) for one observation.
  std::vector<float> outputs(std::span<const float> observation);

  void seed(uint64_t seed) { rng_.seed(seed); }

 private:
  void check(std::span<const float> observation) const;
  Policy policy_;
  Mlp<float> net_;
  MlpWorkspace<float> workspace_;
  Eigen::VectorXf mean_, inv_std_;  // empty without a normaliser
  std::mt19937_64 rng_;
};

}  // namespace foos::learning

#include "foos/learning/policy_runner.h"

#include <cmath>
#include <stdexcept>

#include "foos/learning/distributions.h"

namespace foos::learning {

namespace {

// The policy network as an Mlp, after the policy's checks (which run first: an inconsistent
// policy never reaches Mlp's constructor).
MlpConfig checked_config(const Policy& p) {
  if (const std::string e = check_policy(p); !e.empty())
    throw std::invalid_argument("policy: " + e);
  const ObservationNormalizer& n = p.normalizer;
  for (size_t i = 0; i < n.mean.size(); ++i) {
    if (!std::isfinite(n.mean[i]))
      throw std::invalid_argument("policy: normalizer.mean[" + std::to_string(i) + "]: not finite");
    if (!(std::isfinite(n.var[i]) && n.var[i] >= 0))
      throw std::invalid_argument("policy: normalizer.var[" + std::to_string(i) +
                                  "]: must be finite and >= 0");
  }
  for (size_t i = 0; i < p.log_std.size(); ++i)
    if (!std::isfinite(p.log_std[i]))
      throw std::invalid_argument("policy: log_std[" + std::to_string(i) + "]: not finite");
  if (p.action_space == ActionSpace::Discrete && p.discrete_branches.size() % 2 != 0)
    throw std::invalid_argument("policy: discrete_branches: two per rod, got " +
                                std::to_string(p.discrete_branches.size()));
  if (p.action_space == ActionSpace::Continuous && p.continuous_size % 2 != 0)
    throw std::invalid_argument("policy: continuous_size: two per rod, got " +
                                std::to_string(p.continuous_size));
  MlpConfig c;
  c.layer_sizes = p.policy_network.layer_sizes;
  c.activation = p.policy_network.activation;
  c.init = Init::kScaledUniform;  // overwritten by the policy's parameters
  return c;
}

}  // namespace

PolicyRunner::PolicyRunner(Policy policy, uint64_t seed)
    : policy_(std::move(policy)), net_(checked_config(policy_)), rng_(seed) {
  net_.set_parameters(policy_.policy_network.parameters);
  const ObservationNormalizer& n = policy_.normalizer;
  if (!n.mean.empty()) {
    // As RunningNormalizer::apply (ppo.cpp): the mean cast to float, 1 / sqrt(var + 1e-8) in
    // double then cast.
    const Eigen::Map<const Eigen::VectorXd> mean(n.mean.data(), n.mean.size());
    const Eigen::Map<const Eigen::VectorXd> var(n.var.data(), n.var.size());
    mean_ = mean.cast<float>();
    inv_std_ = (var.array() + 1e-8).rsqrt().cast<float>().matrix();
  }
}

PolicyRunner PolicyRunner::load(const std::string& path, uint64_t seed) {
  Policy p = load_policy(path);  // its errors start with the path
  try {
    return PolicyRunner(std::move(p), seed);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

int PolicyRunner::rods() const {
  return policy_.action_space == ActionSpace::Discrete
             ? static_cast<int>(policy_.discrete_branches.size()) / 2
             : policy_.continuous_size / 2;
}

void PolicyRunner::check(std::span<const float> obs) const {
  if (static_cast<int>(obs.size()) != policy_.observation_size)
    throw std::invalid_argument("observation: " + std::to_string(obs.size()) +
                                " values, the policy takes " +
                                std::to_string(policy_.observation_size));
  for (size_t i = 0; i < obs.size(); ++i)
    if (!std::isfinite(obs[i]))
      throw std::invalid_argument("observation[" + std::to_string(i) + "]: not finite (" +
                                  std::to_string(obs[i]) + ")");
}

std::vector<float> PolicyRunner::normalized(std::span<const float> obs) const {
  check(obs);
  std::vector<float> out(obs.begin(), obs.end());
  if (mean_.size() > 0) {
    Eigen::Map<Eigen::VectorXf> x(out.data(), static_cast<Eigen::Index>(out.size()));
    x = ((x - mean_).array() * inv_std_.array()).cwiseMax(-10.f).cwiseMin(10.f).matrix();
  }
  return out;
}

std::vector<float> PolicyRunner::outputs(std::span<const float> obs) {
  const std::vector<float> x = normalized(obs);
  const Eigen::Map<const Eigen::MatrixXf> input(x.data(), static_cast<Eigen::Index>(x.size()), 1);
  const auto y = net_.forward(input, workspace_);
  return std::vector<float>(y.data(), y.data() + y.size());
}

Action PolicyRunner::act(std::span<const float> obs, bool greedy) {
  const std::vector<float> y = outputs(obs);
  const Eigen::Map<const Eigen::MatrixXf> out(y.data(), static_cast<Eigen::Index>(y.size()), 1);
  Action a;
  if (policy_.action_space == ActionSpace::Discrete) {
    const MultiCategorical<float> dist(policy_.discrete_branches);
    Eigen::MatrixXi choice(dist.num_branches(), 1);
    if (greedy)
      dist.mode(out, choice);
    else
      dist.sample(out, rng_, choice);
    a.discrete.assign(choice.data(), choice.data() + choice.size());
    return a;
  }
  if (greedy) {
    a.continuous = y;
    return a;
  }
  const DiagonalGaussian<float> dist(policy_.continuous_size);
  const Eigen::Map<const Eigen::VectorXf> log_std(
      policy_.log_std.data(), static_cast<Eigen::Index>(policy_.log_std.size()));
  Eigen::MatrixXf sample(policy_.continuous_size, 1);
  dist.sample(out, log_std, rng_, sample);
  a.continuous.assign(sample.data(), sample.data() + sample.size());
  return a;
}

}  // namespace foos::learning

// The action distributions of the PPO policies, batched (one sample per column): independent
// categoricals over discrete branches (paper 001's ternary lateral / rotation actions) and a
// diagonal Gaussian with a learned, state-independent log std (its continuous PID targets).
// Each gives log-prob, entropy, sampling from a caller's engine, and the gradients PPO needs
// w.r.t. the network outputs (logits, mean) and the log std.
//
// Gradient calls take per-sample upstream weights (dLoss/dLogProb or dLoss/dEntropy, 1 x batch)
// and ADD their vector-Jacobian product to the output, so the policy and entropy terms of the
// PPO loss accumulate into one dLoss/dLogits before Mlp::backward.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace foos::learning {

// Uniform in [0, 1) from the top 53 bits of a 64-bit engine draw: the same numbers on every
// standard library (std::uniform_real_distribution's are not specified bit for bit).
template <typename Engine>
double uniform01(Engine& engine) {
  static_assert(Engine::min() == 0 && Engine::max() == std::numeric_limits<std::uint64_t>::max(),
                "a 64-bit engine such as std::mt19937_64");
  return static_cast<double>(engine() >> 11) * 0x1.0p-53;
}

// Standard normal by Box-Muller (two draws per number; no state kept between calls).
template <typename Engine>
double standard_normal(Engine& engine) {
  const double u1 = 1.0 - uniform01(engine);  // (0, 1]: log stays finite
  const double u2 = uniform01(engine);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

// Independent categoricals, one per branch; the logits of branch k are rows
// [offset(k), offset(k) + size(k)) of the logits matrix. Actions are indices 0..size(k)-1 in a
// branches x batch int matrix; for a ternary action {-1, hold, +1} is the task's mapping.
template <typename Scalar>
class MultiCategorical {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using RowVector = Eigen::Matrix<Scalar, 1, Eigen::Dynamic>;
  using Actions = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic>;

  explicit MultiCategorical(std::vector<int> branch_sizes) : sizes_(std::move(branch_sizes)) {
    if (sizes_.empty()) throw std::invalid_argument("branch_sizes: must not be empty");
    int offset = 0;
    for (std::size_t k = 0; k < sizes_.size(); ++k) {
      if (sizes_[k] < 2) {
        throw std::invalid_argument("branch_sizes[" + std::to_string(k) + "]: must be >= 2 (got " +
                                    std::to_string(sizes_[k]) + ")");
      }
      offsets_.push_back(offset);
      offset += sizes_[k];
    }
    logits_size_ = offset;
  }
  // `branches` three-way choices: two per controlled rod in paper 001 (lateral, rotation).
  static MultiCategorical ternary(int branches) {
    return MultiCategorical(std::vector<int>(static_cast<std::size_t>(branches), 3));
  }

  int num_branches() const { return static_cast<int>(sizes_.size()); }
  int logits_size() const { return logits_size_; }  // rows of the logits = network outputs
  int branch_size(int k) const { return sizes_[k]; }
  int branch_offset(int k) const { return offsets_[k]; }

  // out(b) = sum over branches of log p(actions(k, b)).
  void log_prob(const Eigen::Ref<const Matrix>& logits, const Eigen::Ref<const Actions>& actions,
                Eigen::Ref<RowVector> out) const {
    for (Eigen::Index b = 0; b < logits.cols(); ++b) {
      Scalar sum = 0;
      for (int k = 0; k < num_branches(); ++k) {
        const auto z = logits.col(b).segment(offsets_[k], sizes_[k]);
        sum += z(actions(k, b)) - log_sum_exp(z);
      }
      out(b) = sum;
    }
  }

  // out(b) = sum over branches of the branch's entropy (nats).
  void entropy(const Eigen::Ref<const Matrix>& logits, Eigen::Ref<RowVector> out) const {
    for (Eigen::Index b = 0; b < logits.cols(); ++b) {
      Scalar sum = 0;
      for (int k = 0; k < num_branches(); ++k) {
        const auto z = logits.col(b).segment(offsets_[k], sizes_[k]);
        const Scalar lse = log_sum_exp(z);
        for (int i = 0; i < sizes_[k]; ++i) {
          const Scalar log_p = z(i) - lse;
          sum -= std::exp(log_p) * log_p;
        }
      }
      out(b) = sum;
    }
  }

  template <typename Engine>
  void sample(const Eigen::Ref<const Matrix>& logits, Engine& engine,
              Eigen::Ref<Actions> actions) const {
    for (Eigen::Index b = 0; b < logits.cols(); ++b) {
      for (int k = 0; k < num_branches(); ++k) {
        const auto z = logits.col(b).segment(offsets_[k], sizes_[k]);
        const Scalar lse = log_sum_exp(z);
        const double u = uniform01(engine);
        double cumulative = 0.0;
        int chosen = sizes_[k] - 1;  // if rounding leaves the sum of p below u
        for (int i = 0; i < sizes_[k]; ++i) {
          cumulative += std::exp(static_cast<double>(z(i) - lse));
          if (u < cumulative) {
            chosen = i;
            break;
          }
        }
        actions(k, b) = chosen;
      }
    }
  }

  // The most likely action of each branch (evaluation without exploration).
  void mode(const Eigen::Ref<const Matrix>& logits, Eigen::Ref<Actions> actions) const {
    for (Eigen::Index b = 0; b < logits.cols(); ++b) {
      for (int k = 0; k < num_branches(); ++k) {
        Eigen::Index best = 0;
        logits.col(b).segment(offsets_[k], sizes_[k]).maxCoeff(&best);
        actions(k, b) = static_cast<int>(best);
      }
    }
  }

  // d_logits(:, b) += d_log_prob(b) * (onehot(action) - softmax(logits)) per branch.
  void add_log_prob_gradient(const Eigen::Ref<const Matrix>& logits,
                             const Eigen::Ref<const Actions>& actions,
                             const Eigen::Ref<const RowVector>& d_log_prob,
                             Eigen::Ref<Matrix> d_logits) const {
    for (Eigen::Index b = 0; b < logits.cols(); ++b) {
      for (int k = 0; k < num_branches(); ++k) {
        const auto z = logits.col(b).segment(offsets_[k], sizes_[k]);
        const Scalar lse = log_sum_exp(z);
        for (int i = 0; i < sizes_[k]; ++i) {
          const Scalar p = std::exp(z(i) - lse);
          const Scalar onehot = i == actions(k, b) ? Scalar(1) : Scalar(0);
          d_logits(offsets_[k] + i, b) += d_log_prob(b) * (onehot - p);
        }
      }
    }
  }

  // dH/dz_i = -p_i (log p_i + H) per branch, times d_entropy(b).
  void add_entropy_gradient(const Eigen::Ref<const Matrix>& logits,
                            const Eigen::Ref<const RowVector>& d_entropy,
                            Eigen::Ref<Matrix> d_logits) const {
    for (Eigen::Index b = 0; b < logits.cols(); ++b) {
      for (int k = 0; k < num_branches(); ++k) {
        const auto z = logits.col(b).segment(offsets_[k], sizes_[k]);
        const Scalar lse = log_sum_exp(z);
        Scalar h = 0;
        for (int i = 0; i < sizes_[k]; ++i) h -= std::exp(z(i) - lse) * (z(i) - lse);
        for (int i = 0; i < sizes_[k]; ++i) {
          const Scalar log_p = z(i) - lse;
          d_logits(offsets_[k] + i, b) -= d_entropy(b) * std::exp(log_p) * (log_p + h);
        }
      }
    }
  }

 private:
  template <typename Segment>
  static Scalar log_sum_exp(const Segment& z) {
    const Scalar m = z.maxCoeff();
    return m + std::log((z.array() - m).exp().sum());
  }

  std::vector<int> sizes_;
  std::vector<int> offsets_;
  int logits_size_ = 0;
};

// N(mean, diag(exp(log_std))^2): mean from the network (dims x batch), log_std a learned
// parameter vector (dims), the same for every state, as in ML-Agents and baselines' PPO.
// Actions are unbounded samples; clipping them to the target's range is the task's business
// (and log-probs are of the unclipped sample).
template <typename Scalar>
class DiagonalGaussian {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using RowVector = Eigen::Matrix<Scalar, 1, Eigen::Dynamic>;

  explicit DiagonalGaussian(int dims) : dims_(dims) {
    if (dims < 1) {
      throw std::invalid_argument("dims: must be >= 1 (got " + std::to_string(dims) + ")");
    }
  }
  int dims() const { return dims_; }

  // out(b) = sum_i -((x - mu) / sigma)^2 / 2 - log sigma - log(2 pi) / 2
  void log_prob(const Eigen::Ref<const Matrix>& mean, const Eigen::Ref<const Vector>& log_std,
                const Eigen::Ref<const Matrix>& actions, Eigen::Ref<RowVector> out) const {
    const Vector inv_std = (-log_std.array()).exp().matrix();
    const Scalar constant = -log_std.sum() - Scalar(0.5 * dims_ * kLog2Pi);
    out = (((actions - mean).array().colwise() * inv_std.array()).square().colwise().sum() *
               Scalar(-0.5) +
           constant)
              .matrix();
  }

  // Entropy in nats, the same for every state: sum_i log sigma_i + (1 + log(2 pi)) / 2.
  Scalar entropy(const Eigen::Ref<const Vector>& log_std) const {
    return log_std.sum() + Scalar(0.5 * dims_ * (1.0 + kLog2Pi));
  }

  template <typename Engine>
  void sample(const Eigen::Ref<const Matrix>& mean, const Eigen::Ref<const Vector>& log_std,
              Engine& engine, Eigen::Ref<Matrix> actions) const {
    for (Eigen::Index b = 0; b < mean.cols(); ++b) {
      for (int i = 0; i < dims_; ++i) {
        actions(i, b) = mean(i, b) + std::exp(log_std(i)) * Scalar(standard_normal(engine));
      }
    }
  }

  // With z = (x - mu) / sigma: dlogp/dmu = z / sigma, dlogp/dlog_sigma = z^2 - 1.
  // d_mean(:, b) += d_log_prob(b) * dlogp/dmu; d_log_std += sum_b d_log_prob(b) * dlogp/dlogs.
  void add_log_prob_gradient(const Eigen::Ref<const Matrix>& mean,
                             const Eigen::Ref<const Vector>& log_std,
                             const Eigen::Ref<const Matrix>& actions,
                             const Eigen::Ref<const RowVector>& d_log_prob,
                             Eigen::Ref<Matrix> d_mean, Eigen::Ref<Vector> d_log_std) const {
    const Vector inv_std = (-log_std.array()).exp().matrix();
    for (Eigen::Index b = 0; b < mean.cols(); ++b) {
      const auto z = ((actions.col(b) - mean.col(b)).array() * inv_std.array()).eval();
      d_mean.col(b).array() += d_log_prob(b) * z * inv_std.array();
      d_log_std.array() += d_log_prob(b) * (z.square() - Scalar(1));
    }
  }

  // dH/dlog_sigma_i = 1 per sample; the mean does not enter the entropy.
  void add_entropy_gradient(const Eigen::Ref<const RowVector>& d_entropy,
                            Eigen::Ref<Vector> d_log_std) const {
    d_log_std.array() += d_entropy.sum();
  }

 private:
  static constexpr double kLog2Pi = 1.8378770664093453;  // log(2 pi)
  int dims_;
};

}  // namespace foos::learning

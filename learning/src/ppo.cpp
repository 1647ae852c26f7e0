#include "foos/learning/ppo.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace foos::learning {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

MlpConfig net_config(const Hyperparameters& hp, int in, int out, double output_gain,
                     uint64_t seed) {
  MlpConfig c;
  c.layer_sizes.push_back(in);
  for (int i = 0; i < hp.num_layers; ++i) c.layer_sizes.push_back(hp.hidden_units);
  c.layer_sizes.push_back(out);
  c.activation = hp.activation;
  c.output_gain = output_gain;
  c.seed = seed;
  return c;
}

AdamConfig adam_config(const Hyperparameters& hp) {
  AdamConfig a;
  a.learning_rate = hp.learning_rate;
  a.max_grad_norm = hp.max_grad_norm;
  return a;
}

}  // namespace

void RunningNormalizer::init(int size) {
  mean = Eigen::VectorXd::Zero(size);
  var = Eigen::VectorXd::Ones(size);
  count = 1e-4;
}

void RunningNormalizer::update(const Eigen::Ref<const Eigen::MatrixXf>& batch) {
  const double n = static_cast<double>(batch.cols());
  if (n == 0) return;
  const Eigen::MatrixXd b = batch.cast<double>();
  const Eigen::VectorXd m = b.rowwise().mean();
  const Eigen::VectorXd v = (b.colwise() - m).array().square().rowwise().mean();
  const Eigen::VectorXd delta = m - mean;
  const double total = count + n;
  mean += delta * (n / total);
  var = (var * count + v * n + delta.array().square().matrix() * (count * n / total)) / total;
  count = total;
}

void RunningNormalizer::apply(Eigen::Ref<Eigen::MatrixXf> batch) const {
  const Eigen::VectorXf m = mean.cast<float>();
  const Eigen::VectorXf inv = (var.array() + 1e-8).rsqrt().cast<float>().matrix();
  batch = ((batch.colwise() - m).array().colwise() * inv.array()).cwiseMax(-10.f).cwiseMin(10.f);
}

Ppo::Ppo(const Hyperparameters& hp, TaskBatch& batch)
    : hp_(hp),
      batch_(batch),
      obs_size_(batch.observation_size()),
      n_(batch.size()),
      horizon_(hp.buffer_size / std::max(1, batch.size())),
      policy_(net_config(hp, batch.observation_size(), 3 * 2 * batch.task(0).controlled_rods(),
                         0.01, hp.seed * 2 + 1)),
      value_(net_config(hp, batch.observation_size(), 1, 1.0, hp.seed * 2 + 2)),
      dist_(MultiCategorical<float>::ternary(2 * batch.task(0).controlled_rods())),
      policy_adam_(policy_.parameter_count(), adam_config(hp)),
      value_adam_(value_.parameter_count(), adam_config(hp)),
      rng_(hp.seed),
      pool_(std::min(2, hp.threads <= 0 ? 2 : hp.threads)),
      policy_grad_(policy_),
      value_grad_(value_) {
  if (hp.action_space != ActionSpace::Discrete)
    throw std::invalid_argument("Ppo: only the discrete action space is implemented so far");
  if (horizon_ < 1 || hp.buffer_size % batch.size() != 0)
    throw std::invalid_argument("Ppo: buffer_size (" + std::to_string(hp.buffer_size) +
                                ") must be a positive multiple of the tables (" +
                                std::to_string(batch.size()) + ")");
  normalizer_.init(obs_size_);
  const int total = horizon_ * n_;
  obs_.resize(obs_size_, total);
  actions_.resize(dist_.num_branches(), total);
  logp_.resize(total);
  values_.resize(total);
  rewards_.resize(total);
  advantages_.resize(total);
  returns_.resize(total);
  dones_.assign(total, 0);
  batch_.reset(current_obs_);
}

Ppo::Matrix Ppo::normalized(const Eigen::Ref<const Matrix>& obs) const {
  Matrix m = obs;
  if (hp_.normalize) normalizer_.apply(m);
  return m;
}

std::vector<Action> Ppo::act_greedy(const Eigen::Ref<const Matrix>& observations) const {
  const Matrix x = normalized(observations);
  const Matrix logits = policy_.forward(x, policy_ws_);
  Eigen::MatrixXi a(dist_.num_branches(), x.cols());
  dist_.mode(logits, a);
  std::vector<Action> out(x.cols());
  for (Eigen::Index b = 0; b < x.cols(); ++b)
    for (int k = 0; k < a.rows(); ++k) out[b].discrete.push_back(a(k, b));
  return out;
}

void Ppo::rollout() {
  std::vector<float> rewards;
  std::vector<uint8_t> terminal, truncated;
  std::vector<EpisodeEnd> ended;
  std::vector<Action> acts(n_);
  Eigen::MatrixXi a(dist_.num_branches(), n_);
  Eigen::RowVectorXf lp(n_);
  for (int t = 0; t < horizon_; ++t) {
    auto t0 = Clock::now();
    const Eigen::Map<const Matrix> raw(current_obs_.data(), obs_size_, n_);
    if (hp_.normalize) normalizer_.update(raw);
    const Matrix x = normalized(raw);
    const Matrix logits = policy_.forward(x, policy_ws_);
    dist_.sample(logits, rng_, a);
    dist_.log_prob(logits, a, lp);
    const Matrix v = value_.forward(x, value_ws_);
    const int col = t * n_;
    obs_.middleCols(col, n_) = x;
    actions_.middleCols(col, n_) = a;
    logp_.segment(col, n_) = lp;
    values_.segment(col, n_) = v.row(0);
    for (int i = 0; i < n_; ++i) {
      acts[i].discrete.resize(a.rows());
      for (int k = 0; k < a.rows(); ++k) acts[i].discrete[k] = a(k, i);
    }
    stats_.inference_s += since(t0);
    t0 = Clock::now();
    batch_.step(acts, current_obs_, rewards, terminal, truncated, ended);
    stats_.sim_s += since(t0);
    t0 = Clock::now();
    // A truncated episode did not end: its last state's value stands in for the rest.
    bool any_truncated = false;
    for (int i = 0; i < n_; ++i) any_truncated |= truncated[i] && !terminal[i];
    Eigen::RowVectorXf bootstrap = Eigen::RowVectorXf::Zero(n_);
    if (any_truncated) {
      const Eigen::Map<const Matrix> fin(batch_.final_obs().data(), obs_size_, n_);
      bootstrap = value_.forward(normalized(fin), value_ws_).row(0);
    }
    for (int i = 0; i < n_; ++i) {
      float r = static_cast<float>(hp_.strength) * rewards[i];
      if (truncated[i] && !terminal[i]) r += static_cast<float>(hp_.gamma) * bootstrap(i);
      rewards_(col + i) = r;
      dones_[col + i] = terminal[i] || truncated[i];
    }
    stats_.inference_s += since(t0);
  }
  stats_.steps += static_cast<int64_t>(horizon_) * n_;
  for (const EpisodeEnd& e : ended) {
    recent_returns_.push_back(e.episode_return);
    recent_lengths_.push_back(e.length);
    if (recent_returns_.size() > 100) recent_returns_.pop_front(), recent_lengths_.pop_front();
    ++stats_.episodes;
  }
  if (!recent_returns_.empty()) {
    stats_.mean_return = std::accumulate(recent_returns_.begin(), recent_returns_.end(), 0.0) /
                         recent_returns_.size();
    stats_.mean_length = std::accumulate(recent_lengths_.begin(), recent_lengths_.end(), 0.0) /
                         recent_lengths_.size();
  }
  // GAE(lambda), backwards per table, bootstrapped with the value after the horizon.
  const Eigen::Map<const Matrix> raw(current_obs_.data(), obs_size_, n_);
  const Eigen::RowVectorXf last = value_.forward(normalized(raw), value_ws_).row(0);
  const float gamma = static_cast<float>(hp_.gamma), lambda = static_cast<float>(hp_.lambd);
  for (int i = 0; i < n_; ++i) {
    float next_value = last(i), next_adv = 0;
    for (int t = horizon_ - 1; t >= 0; --t) {
      const int c = t * n_ + i;
      const float keep = dones_[c] ? 0.f : 1.f;
      const float delta = rewards_(c) + gamma * next_value * keep - values_(c);
      next_adv = delta + gamma * lambda * keep * next_adv;
      advantages_(c) = next_adv;
      next_value = values_(c);
    }
  }
  returns_ = advantages_ + values_;
}

void Ppo::update() {
  const auto t0 = Clock::now();
  const int total = horizon_ * n_;
  const int mb = std::min(hp_.batch_size, total);
  // Progress at the start of this rollout: the update's own steps are not yet trained on.
  const double progress = std::min(
      1.0, double(stats_.steps - total) / static_cast<double>(std::max<int64_t>(1, hp_.max_steps)));
  const double lr = hp_.learning_rate_schedule == LearningRateSchedule::kLinear
                        ? hp_.learning_rate * std::max(0.0, 1.0 - progress)
                        : hp_.learning_rate;
  policy_adam_.set_learning_rate(lr);
  value_adam_.set_learning_rate(lr);
  stats_.learning_rate = lr;
  std::vector<int> order(total);
  std::iota(order.begin(), order.end(), 0);
  Matrix x(obs_size_, mb), d_logits, d_value(1, mb);
  Eigen::MatrixXi a(dist_.num_branches(), mb);
  Eigen::RowVectorXf old_lp(mb), adv(mb), ret(mb), lp(mb), ent(mb), d_lp(mb), d_ent(mb);
  double pl = 0, vl = 0, en = 0, kl = 0, clipped = 0;
  int batches = 0;
  const float eps = static_cast<float>(hp_.epsilon);
  for (int epoch = 0; epoch < hp_.num_epoch; ++epoch) {
    std::shuffle(order.begin(), order.end(), rng_);
    for (int start = 0; start + mb <= total; start += mb) {
      for (int j = 0; j < mb; ++j) {
        const int c = order[start + j];
        x.col(j) = obs_.col(c);
        a.col(j) = actions_.col(c);
        old_lp(j) = logp_(c);
        adv(j) = advantages_(c);
        ret(j) = returns_(c);
      }
      const float mean = adv.mean();
      const float sd = std::sqrt((adv.array() - mean).square().mean()) + 1e-8f;
      adv = (adv.array() - mean) / sd;
      // The policy's and the value's steps are independent (own networks, workspaces and
      // Adams): on two threads at once, the update takes half the time.
      const auto policy_step = [&] {
        // Policy: clipped surrogate and entropy bonus.
        const Matrix logits = policy_.forward(x, policy_ws_);
        dist_.log_prob(logits, a, lp);
        dist_.entropy(logits, ent);
        for (int j = 0; j < mb; ++j) {
          const float ratio = std::exp(lp(j) - old_lp(j));
          const float unclipped = ratio * adv(j);
          const float clip = std::clamp(ratio, 1 - eps, 1 + eps) * adv(j);
          pl -= std::min(unclipped, clip) / mb;
          // The gradient flows through the unclipped term only where it is the smaller one.
          const bool active = unclipped <= clip;
          d_lp(j) = active ? -adv(j) * ratio / mb : 0.f;
          clipped += (std::abs(ratio - 1) > eps) / double(mb);
          kl += (old_lp(j) - lp(j)) / double(mb);
        }
        en += ent.mean();
        d_ent.setConstant(static_cast<float>(-hp_.beta / mb));
        d_logits.setZero(logits.rows(), mb);
        dist_.add_log_prob_gradient(logits, a, d_lp, d_logits);
        dist_.add_entropy_gradient(logits, d_ent, d_logits);
        policy_grad_.set_zero();
        policy_.backward(d_logits, policy_ws_, policy_grad_);
        policy_adam_.step(policy_, policy_grad_);
      };
      const auto value_step = [&] {
        // Value: squared error to the returns.
        const Matrix v = value_.forward(x, value_ws_);
        const Eigen::RowVectorXf err = v.row(0) - ret;
        vl += err.squaredNorm() / mb;
        d_value.row(0) = err * static_cast<float>(2 * hp_.value_loss_coef / mb);
        value_grad_.set_zero();
        value_.backward(d_value, value_ws_, value_grad_);
        value_adam_.step(value_, value_grad_);
      };
      pool_.run(2, [&](int i) { i == 0 ? policy_step() : value_step(); });
      ++batches;
    }
  }
  if (batches) {
    stats_.policy_loss = pl / batches;
    stats_.value_loss = vl / batches;
    stats_.entropy = en / batches;
    stats_.approx_kl = kl / batches;
    stats_.clip_fraction = clipped / batches;
  }
  ++stats_.updates;
  stats_.update_s += since(t0);
}

Policy Ppo::export_policy() const {
  Policy p;
  p.task = batch_.task(0).name();
  p.action_space = ActionSpace::Discrete;
  p.observation_size = obs_size_;
  p.discrete_branches.assign(dist_.num_branches(), 3);
  auto net = [](const Mlp<float>& m) {
    NetworkParameters n;
    n.layer_sizes = m.config().layer_sizes;
    n.activation = m.config().activation;
    n.parameters.assign(m.parameters().data(), m.parameters().data() + m.parameter_count());
    return n;
  };
  p.policy_network = net(policy_);
  p.value_network = net(value_);
  if (hp_.normalize) {
    p.normalizer.count = normalizer_.count;
    p.normalizer.mean.assign(normalizer_.mean.data(), normalizer_.mean.data() + obs_size_);
    p.normalizer.var.assign(normalizer_.var.data(), normalizer_.var.data() + obs_size_);
  }
  return p;
}

void Ppo::iterate() {
  rollout();
  update();
}

}  // namespace foos::learning

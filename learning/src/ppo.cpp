#include "foos/learning/ppo.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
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
      continuous_(hp.action_space == ActionSpace::Continuous),
      dims_(2 * batch.task(0).controlled_rods()),
      policy_(net_config(hp, batch.observation_size(), continuous_ ? dims_ : 3 * dims_, 0.01,
                         hp.seed * 2 + 1)),
      value_(net_config(hp, batch.observation_size(), 1, 1.0, hp.seed * 2 + 2)),
      dist_(MultiCategorical<float>::ternary(dims_)),
      gauss_(dims_),
      policy_adam_(policy_.parameter_count() + (continuous_ ? dims_ : 0), adam_config(hp)),
      value_adam_(value_.parameter_count(), adam_config(hp)),
      rng_(hp.seed),
      pool_(std::min(2, hp.threads <= 0 ? 2 : hp.threads)),
      policy_grad_(policy_),
      value_grad_(value_) {
  if (batch.task(0).action_space() != hp.action_space)
    throw std::invalid_argument("Ppo: the tasks' action space is " +
                                to_string(batch.task(0).action_space()) +
                                ", the hyperparameters' " + to_string(hp.action_space));
  if (horizon_ < 1 || hp.buffer_size % batch.size() != 0)
    throw std::invalid_argument("Ppo: buffer_size (" + std::to_string(hp.buffer_size) +
                                ") must be a positive multiple of the tables (" +
                                std::to_string(batch.size()) + ")");
  normalizer_.init(obs_size_);
  const int total = horizon_ * n_;
  obs_.resize(obs_size_, total);
  if (continuous_) {
    // ML-Agents starts log sigma at 0. The rotation targets live in [0, 1]: their means start
    // mid-range (0.5, the figures upright) through the output layer's bias.
    log_std_ = Eigen::VectorXf::Zero(dims_);
    log_std_grad_ = Eigen::VectorXf::Zero(dims_);
    auto bias = policy_.bias(policy_.num_layers() - 1);
    for (int k = 1; k < dims_; k += 2) bias(k) = 0.5f;
    continuous_actions_.resize(dims_, total);
  } else {
    actions_.resize(dist_.num_branches(), total);
  }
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
  if (continuous_) {
    std::vector<Action> out(x.cols());
    for (Eigen::Index b = 0; b < x.cols(); ++b)
      out[b].continuous.assign(logits.col(b).data(), logits.col(b).data() + dims_);
    return out;
  }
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
  Matrix ca(dims_, n_);
  Eigen::RowVectorXf lp(n_);
  last_episodes_.clear();
  for (int t = 0; t < horizon_; ++t) {
    auto t0 = Clock::now();
    const Eigen::Map<const Matrix> raw(current_obs_.data(), obs_size_, n_);
    if (hp_.normalize) normalizer_.update(raw);
    const Matrix x = normalized(raw);
    const Matrix logits = policy_.forward(x, policy_ws_);
    const int col = t * n_;
    if (continuous_) {
      gauss_.sample(logits, log_std_, rng_, ca);
      gauss_.log_prob(logits, log_std_, ca, lp);
      continuous_actions_.middleCols(col, n_) = ca;
      for (int i = 0; i < n_; ++i)
        acts[i].continuous.assign(ca.col(i).data(), ca.col(i).data() + dims_);
    } else {
      dist_.sample(logits, rng_, a);
      dist_.log_prob(logits, a, lp);
      actions_.middleCols(col, n_) = a;
      for (int i = 0; i < n_; ++i) {
        acts[i].discrete.resize(a.rows());
        for (int k = 0; k < a.rows(); ++k) acts[i].discrete[k] = a(k, i);
      }
    }
    const Matrix v = value_.forward(x, value_ws_);
    obs_.middleCols(col, n_) = x;
    logp_.segment(col, n_) = lp;
    values_.segment(col, n_) = v.row(0);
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
  if (stats_.metric_names.empty()) {
    stats_.metric_names = batch_.task(0).metric_names();
    stats_.mean_metrics.assign(stats_.metric_names.size(), 0.0);
  }
  for (const EpisodeEnd& e : ended) {
    recent_returns_.push_back(e.episode_return);
    recent_lengths_.push_back(e.length);
    recent_metrics_.push_back(e.metrics);
    if (recent_returns_.size() > 100) {
      recent_returns_.pop_front(), recent_lengths_.pop_front();
      recent_metrics_.pop_front();
    }
    ++stats_.episodes;
  }
  if (!recent_metrics_.empty()) {
    for (size_t k = 0; k < stats_.metric_names.size(); ++k) {
      double sum = 0;
      int count = 0;
      for (const std::vector<double>& m : recent_metrics_)
        if (k < m.size()) sum += m[k], ++count;
      stats_.mean_metrics[k] = count ? sum / count : 0.0;
    }
  }
  last_episodes_ = std::move(ended);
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
  Matrix ca(dims_, mb);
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
        if (continuous_)
          ca.col(j) = continuous_actions_.col(c);
        else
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
        if (continuous_) {
          gauss_.log_prob(logits, log_std_, ca, lp);
          ent.setConstant(gauss_.entropy(log_std_));
        } else {
          dist_.log_prob(logits, a, lp);
          dist_.entropy(logits, ent);
        }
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
        policy_grad_.set_zero();
        if (continuous_) {
          log_std_grad_.setZero();
          gauss_.add_log_prob_gradient(logits, log_std_, ca, d_lp, d_logits, log_std_grad_);
          gauss_.add_entropy_gradient(d_ent, log_std_grad_);
          policy_.backward(d_logits, policy_ws_, policy_grad_);
          // One Adam over the network's parameters then log_std (AdamState's layout).
          const ParameterBlock<float> blocks[2] = {
              parameter_block(policy_, policy_grad_),
              {log_std_.data(), log_std_grad_.data(), log_std_.size()}};
          policy_adam_.step(std::span<const ParameterBlock<float>>(blocks, 2));
        } else {
          dist_.add_log_prob_gradient(logits, a, d_lp, d_logits);
          dist_.add_entropy_gradient(logits, d_ent, d_logits);
          policy_.backward(d_logits, policy_ws_, policy_grad_);
          policy_adam_.step(policy_, policy_grad_);
        }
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
  p.action_space = hp_.action_space;
  p.discrete_power = batch_.task(0).discrete_power();
  p.observation_size = obs_size_;
  if (continuous_) {
    p.continuous_size = dims_;
    p.log_std.assign(log_std_.data(), log_std_.data() + dims_);
  } else {
    p.discrete_branches.assign(dist_.num_branches(), 3);
  }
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
  const auto t0 = Clock::now();
  rollout();
  update();
  stats_.wall_s += since(t0);
}

void Ppo::reset_tables() {
  batch_.reset(current_obs_);
}

namespace {

AdamState adam_state(const Adam<float>& a) {
  AdamState s;
  s.m.assign(a.first_moment().data(), a.first_moment().data() + a.parameter_count());
  s.v.assign(a.second_moment().data(), a.second_moment().data() + a.parameter_count());
  s.step = static_cast<uint64_t>(a.step_count());
  return s;
}

std::string join(const std::vector<int>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

}  // namespace

Checkpoint Ppo::checkpoint() const {
  Checkpoint c;
  c.policy = export_policy();
  c.policy_adam = adam_state(policy_adam_);
  c.value_adam = adam_state(value_adam_);
  c.steps = static_cast<uint64_t>(stats_.steps);
  c.episodes = static_cast<uint64_t>(stats_.episodes);
  c.updates = static_cast<uint64_t>(stats_.updates);
  std::ostringstream rng;
  rng << rng_;
  c.rng_state = rng.str();
  c.hyperparameters_yaml = to_yaml(hp_);
  c.wall_time_s = stats_.wall_s;
  return c;
}

void Ppo::restore(const Checkpoint& c) {
  const Policy& p = c.policy;
  auto refuse = [](const std::string& why) { throw std::invalid_argument("checkpoint: " + why); };
  if (auto e = check_checkpoint(c); !e.empty()) refuse("inconsistent: " + e);
  const std::string task = batch_.task(0).name();
  if (p.task != task) refuse("it trains the task '" + p.task + "', this run '" + task + "'");
  if (p.action_space != hp_.action_space)
    refuse("its action space is " + to_string(p.action_space) + ", this run's " +
           to_string(hp_.action_space));
  if (p.observation_size != obs_size_)
    refuse("its observation has " + std::to_string(p.observation_size) + " values, this task's " +
           std::to_string(obs_size_));
  const Policy mine = export_policy();
  if (p.discrete_branches != mine.discrete_branches || p.continuous_size != mine.continuous_size)
    refuse("its actions have another shape (" + std::to_string(p.continuous_size) +
           " continuous, " + std::to_string(p.discrete_branches.size()) + " branches; this run " +
           std::to_string(mine.continuous_size) + " continuous, " +
           std::to_string(mine.discrete_branches.size()) + " branches)");
  auto same_net = [&](const NetworkParameters& a, const NetworkParameters& b,
                      const std::string& which) {
    if (a.layer_sizes != b.layer_sizes)
      refuse(which + " network has layers " + join(a.layer_sizes) + ", this run's " +
             join(b.layer_sizes) + " (hidden_units, num_layers)");
    if (a.activation != b.activation)
      refuse(which + " network's activation is " + to_string(a.activation) + ", this run's " +
             to_string(b.activation));
  };
  same_net(p.policy_network, mine.policy_network, "its policy");
  same_net(p.value_network, mine.value_network, "its value");
  if (hp_.normalize != !p.normalizer.mean.empty())
    refuse(std::string("it was trained with normalize ") + (hp_.normalize ? "off" : "on") +
           ", this run has it " + (hp_.normalize ? "on" : "off"));
  const size_t policy_moments = policy_.parameter_count() + (continuous_ ? dims_ : 0);
  if (c.policy_adam.m.size() != policy_moments ||
      c.value_adam.m.size() != static_cast<size_t>(value_.parameter_count()))
    refuse("its Adam states do not cover the networks' parameters");
  std::mt19937_64 rng;
  std::istringstream in(c.rng_state);
  in >> rng;
  if (!in) refuse("its generator state cannot be read");

  // Checked: now change the learner.
  policy_.set_parameters(p.policy_network.parameters);
  value_.set_parameters(p.value_network.parameters);
  if (continuous_) log_std_ = Eigen::Map<const Eigen::VectorXf>(p.log_std.data(), dims_);
  policy_adam_.restore(c.policy_adam.m, c.policy_adam.v,
                       static_cast<std::int64_t>(c.policy_adam.step));
  value_adam_.restore(c.value_adam.m, c.value_adam.v, static_cast<std::int64_t>(c.value_adam.step));
  if (hp_.normalize) {
    normalizer_.count = p.normalizer.count;
    normalizer_.mean = Eigen::Map<const Eigen::VectorXd>(p.normalizer.mean.data(), obs_size_);
    normalizer_.var = Eigen::Map<const Eigen::VectorXd>(p.normalizer.var.data(), obs_size_);
  }
  rng_ = rng;
  stats_ = PpoStats{};
  stats_.steps = static_cast<int64_t>(c.steps);
  stats_.episodes = static_cast<int64_t>(c.episodes);
  stats_.updates = static_cast<int>(c.updates);
  stats_.wall_s = c.wall_time_s;
  recent_returns_.clear();
  recent_lengths_.clear();
  recent_metrics_.clear();
  last_episodes_.clear();
}

}  // namespace foos::learning

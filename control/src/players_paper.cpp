#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "foos/control/policy_paper.h"

namespace foos::control {

namespace {

constexpr double kPi = std::numbers::pi;
// A decision gap longer than this is a pause (a reset, a lost message), not motion to make up.
constexpr double kMaxDecisionGap_s = 0.1;

double normal_cdf(double z) {
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

}  // namespace

double lateral_to_cover(const RodGeometry& rod, double y_m, double from_lateral_m) {
  const double reach_m = rod.travel_m - kTravelMargin_m;
  double best_m = 0, best_move_m = std::numeric_limits<double>::infinity();
  double closest_m = 0, closest_miss_m = std::numeric_limits<double>::infinity();
  for (int k = 0; k < rod.figures; ++k) {
    const double need_m = y_m - rod.figure_y_m[k];
    if (std::abs(need_m) <= reach_m) {
      const double move_m = std::abs(need_m - from_lateral_m);
      if (move_m < best_move_m) best_move_m = move_m, best_m = need_m;
    } else {
      const double miss_m = std::abs(need_m) - reach_m;
      if (miss_m < closest_miss_m)
        closest_miss_m = miss_m, closest_m = std::copysign(reach_m, need_m);
    }
  }
  return std::isfinite(best_move_m) ? best_m : closest_m;
}

double GaussianMixture::truncated_cdf(double x) const {
  auto mixture = [&](double v) {
    return 0.5 * normal_cdf((v - mean[0]) / stddev[0]) +
           0.5 * normal_cdf((v - mean[1]) / stddev[1]);
  };
  const double lo = mixture(-1.0), hi = mixture(1.0);
  return std::clamp((mixture(std::clamp(x, -1.0, 1.0)) - lo) / (hi - lo), 0.0, 1.0);
}

// --- oscillating ------------------------------------------------------------------------------

OscillatingPolicy::OscillatingPolicy(const OscillatingParams& params) : params_(params) {
  reset(0);
}

void OscillatingPolicy::reset(uint64_t seed) {
  random_.seed(seed);
  omega_radps_ = random_.uniform(params_.min_frequency_radps, params_.max_frequency_radps);
  phase_rad_ = random_.uniform(0.0, 2 * kPi);
  started_ = false;
}

double OscillatingPolicy::target_at(double time_s) const {
  return params_.amplitude * std::sin(omega_radps_ * (time_s - t0_s_) + phase_rad_);
}

double OscillatingPolicy::start_lateral() const {
  return params_.amplitude * std::sin(phase_rad_);
}

RodCommand OscillatingPolicy::decide(const PlayerView& view) {
  if (!started_) t0_s_ = view.time_s, started_ = true;
  return target_command(target_at(view.time_s), params_.angle_rad);
}

// --- tracking ---------------------------------------------------------------------------------

TrackingPolicy::TrackingPolicy(const PlayerGeometry& geometry, Role role,
                               const TrackingParams& params)
    : rod_(geometry.own[static_cast<int>(role)]), params_(params) {
  reset(0);
}

void TrackingPolicy::reset(uint64_t seed) {
  random_.seed(seed);
  start_lateral_ = random_.uniform(-1.0, 1.0);
  target_m_ = start_lateral_ * rod_.travel_m;
  started_ = false;
}

void TrackingPolicy::take_over(double lateral_m, double time_s) {
  target_m_ = lateral_m;
  last_time_s_ = time_s;
  started_ = true;
}

RodCommand TrackingPolicy::decide(const PlayerView& view) {
  if (!started_) last_time_s_ = view.time_s, started_ = true;
  const double dt_s = std::clamp(view.time_s - last_time_s_, 0.0, kMaxDecisionGap_s);
  last_time_s_ = view.time_s;
  if (view.ball.visible) {
    const double want_m = lateral_to_cover(rod_, view.ball.y_m, target_m_);
    const double step_m = params_.max_speed_mps * dt_s;
    target_m_ += std::clamp(want_m - target_m_, -step_m, step_m);
  }
  return target_command(target_m_ / rod_.travel_m, params_.angle_rad);
}

// --- biased random ----------------------------------------------------------------------------

BiasedRandomPolicy::BiasedRandomPolicy(const PlayerGeometry& geometry, Role role,
                                       const BiasedRandomParams& params)
    : rod_(geometry.own[static_cast<int>(role)]), role_(static_cast<int>(role)), params_(params) {
  reset(0);
}

double BiasedRandomPolicy::draw_target() {
  ++targets_drawn_;
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const int k = random_.chance(0.5) ? 1 : 0;
    const double v = random_.normal(mixture_.mean[k], mixture_.stddev[k]);
    if (std::abs(v) <= 1.0) return v;
  }
  return std::clamp(mixture_.mean[0], -1.0, 1.0);  // only for means far outside the travel
}

void BiasedRandomPolicy::reset(uint64_t seed) {
  random_.seed(seed);
  for (int k = 0; k < 2; ++k) {
    mixture_.mean[k] = random_.uniform(params_.min_mean, params_.max_mean);
    mixture_.stddev[k] = random_.uniform(params_.min_stddev, params_.max_stddev);
  }
  targets_drawn_ = 0;
  target_ = start_lateral_ = draw_target();
  started_ = false;
}

RodCommand BiasedRandomPolicy::decide(const PlayerView& view) {
  if (!started_) drawn_at_s_ = view.time_s, started_ = true;
  // The controller stops short of the bumper: a target at the very end counts as reached there.
  const double reachable_m = std::clamp(target_ * rod_.travel_m, -(rod_.travel_m - kTravelMargin_m),
                                        rod_.travel_m - kTravelMargin_m);
  const bool reached = std::abs(view.own[role_].lateral_m - reachable_m) < params_.reached_m;
  if (reached || view.time_s - drawn_at_s_ >= params_.hold_s) {
    target_ = draw_target();
    drawn_at_s_ = view.time_s;
  }
  return target_command(target_, params_.angle_rad);
}

// --- deceptive --------------------------------------------------------------------------------

DeceptivePolicy::DeceptivePolicy(const PlayerGeometry& geometry, Role role,
                                 const DeceptiveParams& params)
    : rod_(geometry.own[static_cast<int>(role)]),
      role_(static_cast<int>(role)),
      params_(params),
      oscillating_(params.oscillating),
      tracker_(geometry, role, params.tracking) {}

void DeceptivePolicy::reset(uint64_t seed) {
  oscillating_.reset(derive_seed(seed, 0));
  tracker_.reset(derive_seed(seed, 1));
  tracking_ = false;
  passes_seen_ = 0;
}

bool DeceptivePolicy::pass_in_progress(const PlayerView& view) const {
  return view.ball.visible && view.ball.x_m > rod_.x_m &&
         view.ball.vx_mps < -params_.pass_speed_mps;
}

RodCommand DeceptivePolicy::decide(const PlayerView& view) {
  const bool pass = pass_in_progress(view);
  if (pass) last_pass_s_ = view.time_s;
  if (!tracking_ && pass) {
    tracking_ = true;
    ++passes_seen_;
    tracker_.take_over(view.own[role_].lateral_m, view.time_s);
  } else if (tracking_ && view.time_s - last_pass_s_ >= params_.rearm_s) {
    tracking_ = false;
  }
  // The sine keeps its own clock, so the disguise resumes in phase.
  const RodCommand disguise = oscillating_.decide(view);
  return tracking_ ? tracker_.decide(view) : disguise;
}

// --- factories and the four-rod player --------------------------------------------------------

const char* to_string(PaperPolicy policy) {
  switch (policy) {
    case PaperPolicy::Oscillating:
      return "oscillating";
    case PaperPolicy::Tracking:
      return "tracking";
    case PaperPolicy::BiasedRandom:
      return "biased_random";
    case PaperPolicy::Deceptive:
      return "deceptive";
  }
  return "unknown";
}

PaperPolicy parse_paper_policy(const std::string& name) {
  for (PaperPolicy p : {PaperPolicy::Oscillating, PaperPolicy::Tracking, PaperPolicy::BiasedRandom,
                        PaperPolicy::Deceptive})
    if (name == to_string(p)) return p;
  throw std::invalid_argument("unknown paper policy '" + name +
                              "' (oscillating, tracking, biased_random, deceptive)");
}

std::unique_ptr<RodPolicy> make_paper_policy(PaperPolicy policy, const PlayerGeometry& geometry,
                                             Role role) {
  switch (policy) {
    case PaperPolicy::Oscillating:
      return std::make_unique<OscillatingPolicy>();
    case PaperPolicy::Tracking:
      return std::make_unique<TrackingPolicy>(geometry, role);
    case PaperPolicy::BiasedRandom:
      return std::make_unique<BiasedRandomPolicy>(geometry, role);
    case PaperPolicy::Deceptive:
      return std::make_unique<DeceptivePolicy>(geometry, role);
  }
  throw std::invalid_argument("make_paper_policy: unknown policy");
}

RodPolicyPlayer::RodPolicyPlayer(std::string name,
                                 std::array<std::unique_ptr<RodPolicy>, kRodsPerSide> rods)
    : name_(std::move(name)), rods_(std::move(rods)) {
  for (const auto& r : rods_)
    if (!r) throw std::invalid_argument("RodPolicyPlayer: every rod needs a policy");
}

void RodPolicyPlayer::reset(uint64_t seed) {
  for (int i = 0; i < kRodsPerSide; ++i) rods_[i]->reset(derive_seed(seed, i));
}

std::array<RodCommand, kRodsPerSide> RodPolicyPlayer::decide(const PlayerView& view) {
  std::array<RodCommand, kRodsPerSide> out;
  for (int i = 0; i < kRodsPerSide; ++i) out[i] = rods_[i]->decide(view);
  return out;
}

std::unique_ptr<RodPolicyPlayer> make_paper_opponent(PaperPolicy policy,
                                                     const PlayerGeometry& geometry, Role role) {
  std::array<std::unique_ptr<RodPolicy>, kRodsPerSide> rods;
  for (int i = 0; i < kRodsPerSide; ++i)
    rods[i] = i == static_cast<int>(role) ? make_paper_policy(policy, geometry, role)
                                          : std::make_unique<FixedPolicy>(0.0, kPi / 2);
  return std::make_unique<RodPolicyPlayer>(std::string("paper_") + to_string(policy),
                                           std::move(rods));
}

}  // namespace foos::control

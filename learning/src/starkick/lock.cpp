#include "foos/starkick/lock.h"

#include <algorithm>
#include <cmath>

namespace foos::starkick {

const char* to_string(LockOutcome o) {
  switch (o) {
    case LockOutcome::TooFast:
      return "too_fast";
    case LockOutcome::Untouched:
      return "untouched";
    case LockOutcome::Locked:
      return "locked";
  }
  return "?";
}

LockFeedback classify_lock_track(const std::vector<LockTrackSample>& track, double t_turn_s,
                                 const LockClassifierConfig& c) {
  double peak_x = -1e9;
  size_t first = 0;
  while (first < track.size() && track[first].t_s < t_turn_s) ++first;
  for (size_t i = first; i < track.size(); ++i) {
    const LockTrackSample& s = track[i];
    if (s.ball_x_m > c.far_line_m) return {LockOutcome::Untouched};
    peak_x = std::max(peak_x, s.ball_x_m);
    if (s.ball_x_m < c.near_line_m || s.ball_x_m < peak_x - c.bounce_m)
      return {LockOutcome::TooFast};
    // Stopped: every sample of the last rest_time_s within the band.
    double lo = s.ball_x_m, hi = s.ball_x_m, sum = 0;
    int n = 0;
    size_t j = i + 1;
    while (j-- > first) {
      lo = std::min(lo, track[j].ball_x_m);
      hi = std::max(hi, track[j].ball_x_m);
      if (hi - lo > c.rest_band_m) break;
      sum += track[j].ball_x_m;
      ++n;
      if (s.t_s - track[j].t_s >= c.rest_time_s) {
        LockFeedback fb;
        fb.outcome = LockOutcome::Locked;
        fb.a_l_rad = s.rod_angle_rad;
        fb.x_l_m = sum / n;
        return fb;
      }
      if (j == first) break;
    }
  }
  // Still moving at the end of the track: forward is untouched, backward bounced.
  if (track.size() >= first + 2 && track.back().ball_x_m < track[track.size() - 2].ball_x_m - 1e-3)
    return {LockOutcome::TooFast};
  return {LockOutcome::Untouched};
}

std::pair<double, double> initial_lock_guess(double axis_height_m, double foot_length_m,
                                             double foot_thickness_m, double ball_diameter_m) {
  const double c = (axis_height_m - ball_diameter_m - foot_thickness_m / 2) / foot_length_m;
  const double a = std::acos(std::clamp(c, -1.0, 1.0));
  return {a, foot_length_m * std::sin(a) - ball_diameter_m / 2};
}

LockLearner::LockLearner(const LockLearnerConfig& config, double a_w0, double x_w0, uint64_t seed)
    : config_(config), rng_(seed) {
  state_.a_w_rad = state_.a0_rad = a_w0;
  state_.x_w_m = state_.x0_m = x_w0;
}

LockLearner::LockLearner(const LockLearnerConfig& config, const LockState& state, uint64_t seed)
    : config_(config), state_(state), rng_(seed) {}

std::pair<int, int> LockLearner::set_key() const {
  return {static_cast<int>(std::lround((state_.a_w_rad - state_.a0_rad) / config_.s_a_rad)),
          static_cast<int>(std::lround((state_.x_w_m - state_.x0_m) / config_.s_x_m))};
}

int LockLearner::locks_here() const {
  const auto it = state_.locks_per_set.find(set_key());
  return it == state_.locks_per_set.end() ? 0 : it->second;
}

int LockLearner::round_units(double v) {
  if (!config_.stochastic_rounding) return static_cast<int>(std::lround(v));
  const double lo = std::floor(v);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return static_cast<int>(lo) + (u(rng_) < v - lo ? 1 : 0);
}

LockUpdate LockLearner::update(const LockFeedback& fb) {
  LockUpdate up;
  const int n_l = locks_here();
  // The more often this set locked, the less one trial moves it; never locked: undiscounted.
  up.d_a = 1.0 / (1.0 + n_l);
  ++state_.trials;
  bool new_best = false;
  switch (fb.outcome) {
    case LockOutcome::Untouched:
      up.f_a = -1;  // waited too high or turned too late
      break;
    case LockOutcome::TooFast:
      up.f_a = 1;  // too low or too early: the ball bounced off
      break;
    case LockOutcome::Locked: {
      ++state_.locks;
      ++state_.locks_per_set[set_key()];
      if (!state_.has_best || std::abs(fb.a_l_rad) > std::abs(state_.best_a_l_rad)) {
        state_.has_best = true;
        state_.best_a_l_rad = fb.a_l_rad;
        state_.best_x_l_m = fb.x_l_m;
        new_best = true;
        up.f_a = 0;
      } else {
        // Locked beyond the best point: the foot came late, so wait lower; and vice versa.
        const double e = (fb.x_l_m - state_.best_x_l_m) / config_.f_a_scale_m;
        up.f_a = -0.5 * std::clamp(e, -1.0, 1.0);
      }
      break;
    }
  }
  up.angle_units = round_units(up.d_a * up.f_a);
  double a = state_.a_w_rad + up.angle_units * config_.s_a_rad;
  if (a > config_.a_max_rad + 1e-12) {
    a -= config_.s_a_rad * std::ceil((a - config_.a_max_rad) / config_.s_a_rad - 1e-9);
    up.d_x = 1;  // too fast at the highest angle allowed: turn later instead
  } else if (a < config_.a_min_rad - 1e-12) {
    a += config_.s_a_rad * std::ceil((config_.a_min_rad - a) / config_.s_a_rad - 1e-9);
    up.d_x = -1;  // untouched at the lowest angle allowed: turn earlier
  }
  if (new_best && std::abs(fb.x_l_m - state_.x_w_m) > config_.s_x_m / 2)
    up.d_x = fb.x_l_m > state_.x_w_m ? 1 : -1;
  up.f_x = config_.s_x_m;
  state_.a_w_rad = a;
  double x = state_.x_w_m + up.d_x * up.f_x;
  if (x > config_.x_max_m + 1e-12 || x < config_.x_min_m - 1e-12) x = state_.x_w_m;
  state_.x_w_m = x;
  return up;
}

}  // namespace foos::starkick

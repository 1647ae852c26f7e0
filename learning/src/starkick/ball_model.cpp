#include "foos/starkick/ball_model.h"

#include <algorithm>

namespace foos::starkick {

double predict_x(const BallEstimate& e, double at_time_s) {
  return e.x_m + e.vx_mps * (at_time_s - e.capture_time_s);
}

BallSensor::BallSensor(const BallSensorConfig& config, const sim2d::TableModel& model,
                       uint64_t seed)
    : config_(config),
      tracker_(
          [&] {
            vision::TrackerConfig tc;
            tc.measurement_sigma_m = config.noise_sigma_m;
            return tc;
          }(),
          vision::TrackerGeometry::of(model)),
      rng_(seed) {}

void BallSensor::reset() {
  tracker_.reset();
  pending_.clear();
  next_frame_s_ = 0;
}

void BallSensor::observe(const sim2d::TableState& s) {
  if (s.time_s + 1e-9 >= next_frame_s_) {
    next_frame_s_ = s.time_s + config_.frame_period_s;
    if (s.ball.in_play)
      pending_.push_back({s.time_s, s.ball.x_m + config_.noise_sigma_m * noise_(rng_),
                          s.ball.y_m + config_.noise_sigma_m * noise_(rng_)});
  }
  // Deliver what the latency lets through, in capture order.
  size_t used = 0;
  while (used < pending_.size() && pending_[used].t + config_.latency_s <= s.time_s + 1e-9) {
    tracker_.update(pending_[used].t, Eigen::Vector2d(pending_[used].x, pending_[used].y));
    ++used;
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<long>(used));
}

BallEstimate BallSensor::estimate(double /*now_s*/) const {
  BallEstimate e;
  if (!tracker_.initialised()) return e;
  const vision::BallEstimateV v = tracker_.estimate();
  e.visible = !v.lost || v.detected;
  e.capture_time_s = v.capture_time_s;
  e.x_m = v.state[0];
  e.y_m = v.state[1];
  e.vx_mps = v.state[2];
  e.vy_mps = v.state[3];
  return e;
}

}  // namespace foos::starkick

// The ball as the robot knows it (paper 000): noisy, late camera detections through vision's
// Kalman tracker, and the paper's ball model x(t + dt) = x(t) + v(t) dt on top of it.
#pragma once

#include <random>

#include "foos/control/players.h"
#include "foos/sim2d/table_state.h"
#include "foos/vision/tracker.h"

namespace foos::starkick {

struct BallSensorConfig {
  double frame_period_s = 0.005;  // 200 fps camera (docs/spec.md)
  double latency_s = 0.010;       // capture to estimate: exposure, transfer, detection
  double noise_sigma_m = 0.001;   // per coordinate, per detection
};

// What the robot's ball model says at one time.
// The project's ball estimate (control/players.h), in the table frame here.
using BallEstimate = control::BallEstimate;

// x predicted dt_s after the estimate's capture: the paper's ball model (constant speed).
double predict_x(const BallEstimate& e, double at_time_s);

// Ground truth turned into what a camera and vision's tracker would give: a detection every
// frame period with Gaussian noise, seen latency_s after capture. Seeded; no image is rendered.
class BallSensor {
 public:
  BallSensor(const BallSensorConfig& config, const sim2d::TableModel& model, uint64_t seed);
  void reset();
  // Called every physics step with the true state; takes a detection when a frame is due.
  void observe(const sim2d::TableState& truth);
  // The estimate available at `now_s` (detections older than the latency only).
  BallEstimate estimate(double now_s) const;

 private:
  struct Pending {
    double t, x, y;
  };
  BallSensorConfig config_;
  vision::BallTracker tracker_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  double next_frame_s_ = 0;
  std::vector<Pending> pending_;  // captured, not yet delivered
};

}  // namespace foos::starkick

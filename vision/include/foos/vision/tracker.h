// The ball's track in the table frame: a constant-velocity Kalman filter (x, y, vx, vy in metres
// and m/s) whose prediction rebounds off the walls, lets the ball into a goal through its mouth,
// keeps going with growing uncertainty while the ball is hidden, and can look ahead by a latency
// without changing the filter. Works in table coordinates only; BallPipeline feeds it pixels.
#pragma once

#include <Eigen/Core>

#include "foos/config/yaml_config.h"
#include "foos/sim2d/table_model.h"

namespace foos::vision {

// The field as the tracker sees it (docs/spec.md table frame).
struct TrackerGeometry {
  double half_length_m = 0.600;
  double half_width_m = 0.340;
  double goal_half_width_m = 0.1025;
  double goal_depth_m = 0.080;  // the pocket behind each goal line
  double ball_radius_m = 0.0175;
  double wall_restitution = 0.70;  // normal speed ratio of a wall rebound

  static TrackerGeometry of(const sim2d::TableModel& model);
};

struct TrackerConfig {
  // Spectral density of the white-noise acceleration driving the constant-velocity model,
  // m^2/s^3: over dt the velocity's variance grows by q dt. Small: between touches the ball
  // rolls straight and slows at only ~0.15 m/s^2; kicks are caught by the gate below. At
  // 200 fps and 1 mm noise it gives a speed uncertainty of ~0.06 m/s and adapts to a slower
  // change of speed within ~20 ms.
  double accel_psd_m2ps3 = 0.2;
  // Measurement noise for update() without a covariance; the pipeline instead maps
  // pixel_noise_px through the calibration's Jacobian at the detected pixel.
  double measurement_sigma_m = 0.001;
  double pixel_noise_px = 0.3;
  double initial_speed_sigma_mps = 3.0;  // velocity uncertainty of a new track
  double restitution_sigma = 0.1;        // uncertainty of the wall restitution
  // A detection farther than this Mahalanobis distance from the prediction is an outlier; this
  // many outliers in a row (a kick, or a track on a wrong blob) restart the track there.
  double gate_mahalanobis = 5.0;  // 4e-6 of good detections fall outside
  int reinit_after_outliers = 1;
  // No accepted detection for this long: the track is lost (the pipeline then searches the
  // whole image, and the next detection starts a new track).
  double lost_after_s = 0.1;
  // Detections farther than this outside the field and goal pockets are refused.
  double outside_margin_m = 0.05;
};

// Reads a tracker map (the keys under `tracker:`, see vision/README.md) over the defaults.
TrackerConfig load_tracker_config(const config::Node& tracker);

struct BallEstimateV {
  double capture_time_s = 0;
  Eigen::Vector4d state = Eigen::Vector4d::Zero();  // x_m, y_m, vx_mps, vy_mps
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Identity();
  bool detected = false;  // a detection at capture_time_s was used
  bool lost = true;       // no track, or no detection for longer than lost_after_s
};

enum class UpdateOutcome {
  Initialised,    // a new track started at the detection (first one, or after being lost)
  Updated,        // the detection corrected the track
  Rejected,       // outside the gate, not (yet) enough to restart: the track only predicted
  Reinitialised,  // outside the gate too often: the track restarted at the detection
  Refused,        // not a measurement (NaN, bad covariance, earlier than the track, far off
                  // the table): nothing changed
};

class BallTracker {
 public:
  BallTracker(const TrackerConfig& config, const TrackerGeometry& geometry);

  const TrackerConfig& config() const { return config_; }
  const TrackerGeometry& geometry() const { return geometry_; }

  // Advances the filter to time t (no-op when t is not after its time); no detection there.
  void predict(double t);
  // A detection of the ball's centre at time t with covariance r (m^2); the filter first
  // predicts to t.
  UpdateOutcome update(double t, const Eigen::Vector2d& xy, const Eigen::Matrix2d& r);
  UpdateOutcome update(double t, const Eigen::Vector2d& xy);  // r from measurement_sigma_m
  void reset();

  bool initialised() const { return initialised_; }
  double time_s() const { return time_s_; }
  double last_detection_s() const { return last_detection_s_; }
  bool lost_at(double t) const;
  // The filter now.
  BallEstimateV estimate() const;
  // Where the ball will be at t (its covariance grows with t - time_s()): for a latency, or
  // between frames. The filter is not changed. t before the filter's time gives estimate().
  BallEstimateV estimate_at(double t) const;

 private:
  // Moves (x, P) ahead by dt with wall rebounds.
  void propagate(Eigen::Vector4d& x, Eigen::Matrix4d& p, double dt) const;
  void start_track(double t, const Eigen::Vector2d& xy, const Eigen::Matrix2d& r);

  TrackerConfig config_;
  TrackerGeometry geometry_;

  // state
  bool initialised_ = false;
  double time_s_ = 0;
  double last_detection_s_ = 0;
  bool detected_ = false;  // the last step at time_s_ used a detection
  int outliers_ = 0;       // consecutive gated-out detections
  Eigen::Vector4d x_ = Eigen::Vector4d::Zero();
  Eigen::Matrix4d p_ = Eigen::Matrix4d::Identity();
};

}  // namespace foos::vision

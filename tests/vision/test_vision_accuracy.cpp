// The whole vision chain on rendered frames: the simulated camera films shots on the simulated
// table at its default noise, blur and lens; the pipeline (detector, calibration, tracker)
// must find the ball where the simulator put it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "foos/vision/pipeline.h"
#include "shots.h"

namespace foos::vision {
namespace {

using testing::Frame;

struct Errors {
  std::vector<double> mm;  // |estimate - truth| at capture time, detected frames
  int visible = 0, detected_when_visible = 0;
  double rms() const {
    double s = 0;
    for (double e : mm) s += e * e;
    return mm.empty() ? NAN : std::sqrt(s / mm.size());
  }
  double pct(double q) const {
    std::vector<double> v = mm;
    std::sort(v.begin(), v.end());
    return v.empty() ? NAN : v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
  }
};

// Films each shot and tracks it with a fresh pipeline; frames of the first 20 ms of a shot (the
// filter has no velocity yet) are left out of the errors.
Errors track_shots(const SimCameraConfig& cam_config, const std::vector<testing::Shot>& shots,
                   double seconds, bool lift = true) {
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  SimCamera camera(cam_config, model);
  const Calibration calibration = Calibration::of(camera.camera(), model.ball_radius_m);
  const DetectorConfig detector = testing::detector_for(cam_config);
  Errors errors;
  for (const testing::Shot& shot : shots) {
    BallPipeline pipeline(calibration, detector, TrackerConfig{}, TrackerGeometry::of(model));
    pipeline.learn_background(camera.background());
    testing::film_shot(
        model, camera, shot, seconds,
        [&](const Frame& f, const cv::Mat& image) {
          // A blurred ball's centroid is where it was in the middle of the exposure: that is
          // the measurement's time; the estimate compared is the one at the frame's time.
          const BallEstimateV m = pipeline.process(image, f.time_s - 0.5 * cam_config.exposure_s);
          BallEstimateV e = pipeline.tracker().estimate_at(f.time_s);
          e.detected = m.detected;
          if (f.time_s < 0.02) return;
          if (f.visible) {
            ++errors.visible;
            errors.detected_when_visible += e.detected;
          }
          if (e.detected)
            errors.mm.push_back(1000 * std::hypot(e.state[0] - f.x_m, e.state[1] - f.y_m));
        },
        lift);
  }
  return errors;
}

// Shots up to 10 m/s (a hard kick) over the field, rods lifted so the camera sees the ball
// whenever it is on the field.
TEST(VisionAccuracy, CameraBelowTracksShotsUpTo10MetresPerSecondWithin2MillimetresRms) {
  const Errors e =
      track_shots(SimCameraConfig::below(), testing::random_shots(12, 0.5, 10.0, 7), 0.3);
  ASSERT_GT(e.visible, 300);
  const double rate = double(e.detected_when_visible) / e.visible;
  RecordProperty("rms_mm", std::to_string(e.rms()));
  RecordProperty("p99_mm", std::to_string(e.pct(0.99)));
  RecordProperty("detection_rate", std::to_string(rate));
  // The goal: RMS at most 2 mm at default noise. p99: a few frames right after a wall
  // rebound, before the filter has turned, are allowed 3x that.
  EXPECT_LE(e.rms(), 2.0) << "p99 " << e.pct(0.99) << " mm, " << e.mm.size() << " frames";
  EXPECT_LE(e.pct(0.99), 6.0);
  EXPECT_GE(rate, 0.98) << e.detected_when_visible << " of " << e.visible;
}

// The colour camera above: the ball is found by its colour; figures hang (not lifted), so they
// hide it at times, and the detection rate counts only frames where it is visible.
TEST(VisionAccuracy, ColourCameraAboveTracksShotsAmongTheFigures) {
  const Errors e = track_shots(SimCameraConfig::above(), testing::random_shots(6, 0.5, 6.0, 11),
                               0.25, /*lift=*/false);
  ASSERT_GT(e.visible, 100);
  const double rate = double(e.detected_when_visible) / e.visible;
  // A 1280x720 view of the whole table is about 1 mm per pixel.
  EXPECT_LE(e.rms(), 3.0) << "p99 " << e.pct(0.99) << " mm";
  EXPECT_GE(rate, 0.95) << e.detected_when_visible << " of " << e.visible;
}

// A figure covers the ball for 30 ms: the tracker keeps predicting (not detected, covariance
// growing) close to the true path and picks the ball up again right after.
TEST(VisionAccuracy, TrackingGoesThroughA30MillisecondOcclusion) {
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  SimCamera camera(SimCameraConfig::below(), model);
  BallPipeline pipeline(Calibration::of(camera.camera(), model.ball_radius_m),
                        DetectorConfig::brightness_defaults(), TrackerConfig{},
                        TrackerGeometry::of(model));
  const cv::Mat empty = camera.background();
  pipeline.learn_background(empty);
  double worst_hidden_mm = 0, first_var = 0, last_var = 0;
  int hidden = 0, reacquired_after = -1, frames_after = 0;
  testing::film_shot(
      model, camera, {-0.3, 0.0, 2.0, 0.1}, 0.25, [&](const Frame& f, const cv::Mat& image) {
        // Frames 21..26 (0.105 .. 0.130 s).
        const long k = std::lround(f.time_s * 200);
        const bool occluded = k >= 21 && k <= 26;
        // The camera sees the empty table where the ball is hidden.
        const BallEstimateV e = pipeline.process(occluded ? empty : image, f.time_s);
        if (occluded) {
          EXPECT_FALSE(e.detected) << f.time_s;
          EXPECT_FALSE(e.lost) << f.time_s;
          worst_hidden_mm =
              std::max(worst_hidden_mm, 1000 * std::hypot(e.state[0] - f.x_m, e.state[1] - f.y_m));
          if (hidden++ == 0) first_var = e.covariance(0, 0);
          last_var = e.covariance(0, 0);
        } else if (k > 26) {
          ++frames_after;
          if (e.detected && reacquired_after < 0) reacquired_after = frames_after;
        }
      });
  EXPECT_EQ(hidden, 6);  // 30 ms at 200 fps
  // 2 m/s for 30 ms is 60 mm of travel: predicted to within 5 mm (rolling friction's slowing
  // over 30 ms is 0.15 m/s^2 * (0.03 s)^2 / 2 = 0.07 mm; the velocity estimate's error counts).
  EXPECT_LT(worst_hidden_mm, 5.0);
  EXPECT_GT(last_var, first_var);
  EXPECT_EQ(reacquired_after, 1);
}

}  // namespace
}  // namespace foos::vision

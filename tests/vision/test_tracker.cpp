// The ball tracker in table coordinates, fed noisy detections (fixed seeds) of a ball whose true
// path is known: it converges to a constant velocity, predicts a wall rebound and a ball going
// into a goal, keeps predicting through an occlusion and picks the ball up again, reports the
// ball lost after the configured time, looks ahead by a latency without changing itself,
// refuses measurements that are not, and restarts on a detection far from its prediction.
// Then the whole pipeline on frames of a ball drawn through a calibrated camera.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "foos/config/yaml_config.h"
#include "foos/sim2d/table_config.h"
#include "foos/sim2d/table_model.h"
#include "foos/vision/calibration.h"
#include "foos/vision/camera.h"
#include "foos/vision/pipeline.h"
#include "foos/vision/tracker.h"

namespace foos::vision {
namespace {

using Eigen::Vector2d;
using Eigen::Vector4d;

constexpr double kFrame = 0.005;  // 200 fps (docs/spec.md)

TrackerGeometry table() {
  return TrackerGeometry::of(sim2d::build_model(sim2d::TableConfig::defaults()));
}

// A ball rolling at constant velocity from p0, with noisy detections.
struct StraightBall {
  Vector2d p0, v;
  Vector2d at(double t) const { return p0 + v * t; }
};

struct Noise {
  std::mt19937 gen;
  std::normal_distribution<double> normal{0.0, 1.0};
  double sigma;
  Noise(uint32_t seed, double sigma_m) : gen(seed), sigma(sigma_m) {}
  Vector2d operator()() { return {sigma * normal(gen), sigma * normal(gen)}; }
};

// Tracks `ball` with detections every frame from t = 0 to `until` (inclusive).
void feed(BallTracker& tracker, const StraightBall& ball, double from, double until, Noise& noise) {
  for (int k = 0; from + k * kFrame <= until + 1e-9; ++k) {
    const double t = from + k * kFrame;
    tracker.update(t, ball.at(t) + noise());
  }
}

// The largest standard deviation of the estimated position, m.
double position_sigma(const BallEstimateV& e) {
  return std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(
                       e.covariance.topLeftCorner<2, 2>(), Eigen::EigenvaluesOnly)
                       .eigenvalues()
                       .maxCoeff());
}

TEST(Tracker, ConstantVelocityRunConvergesToTheTrueVelocity) {
  TrackerConfig config;  // measurement_sigma_m = 1 mm, the noise fed below
  // 30 runs of 0.4 s (81 detections), each with its own noise.
  double squared_error = 0, variance = 0;
  int samples = 0;
  for (uint32_t seed = 1; seed <= 30; ++seed) {
    BallTracker tracker(config, table());
    const StraightBall ball{{-0.4, -0.2}, {1.5, 0.6}};
    Noise noise(seed, 0.001);
    feed(tracker, ball, 0, 0.4, noise);
    const BallEstimateV e = tracker.estimate();
    ASSERT_TRUE(e.detected);
    ASSERT_FALSE(e.lost);
    for (int a = 0; a < 2; ++a) {
      const double err = e.state(2 + a) - ball.v(a), var = e.covariance(2 + a, 2 + a);
      EXPECT_LT(std::abs(err), 4 * std::sqrt(var)) << "seed " << seed << " axis " << a;
      squared_error += err * err;
      variance += var;
      ++samples;
    }
    EXPECT_LT((e.state.head<2>() - ball.at(0.4)).norm(), 0.003);
  }
  const double rms = std::sqrt(squared_error / samples), sigma = std::sqrt(variance / samples);
  // q = 0.2 m^2/s^3 with 1 mm at 200 fps settles at sigma ~0.056 m/s (a Riccati iteration
  // gives the same). This ball has no random acceleration, so the filter averages over more
  // than it assumes and is conservative: the RMS of 60 errors (measured 0.027 m/s, ~0.5 sigma)
  // must be below its sigma but not far below (a grossly pessimistic filter would be slow),
  // and below 0.04 m/s, under 3% of the speed.
  EXPECT_LT(rms, 0.04);
  EXPECT_LT(rms, sigma);
  EXPECT_GT(rms, 0.3 * sigma);
}

TEST(Tracker, PredictsAWallReboundWithTheRestitution) {
  const TrackerGeometry g = table();
  BallTracker tracker(TrackerConfig{}, g);
  const StraightBall ball{{0.0, 0.15}, {0.5, 1.0}};
  Noise noise(2, 0.0005);
  feed(tracker, ball, 0, 0.1, noise);
  // The side wall's line for the ball's centre is y = 0.34 - 0.0175 = 0.3225, reached at
  // t = 0.1725 s; after it the ball comes back at e * 1.0 m/s.
  const double wall_y = g.half_width_m - g.ball_radius_m, e = g.wall_restitution;
  const double t_hit = (wall_y - 0.15) / 1.0;
  const double t = 0.22;
  const BallEstimateV ahead = tracker.estimate_at(t);
  // Exactly the rebound of the filter's own straight line.
  const BallEstimateV now = tracker.estimate();
  const double dt = t - now.capture_time_s;
  const double free_y = now.state(1) + now.state(3) * dt;
  EXPECT_NEAR(ahead.state(0), now.state(0) + now.state(2) * dt, 1e-12);
  EXPECT_NEAR(ahead.state(1), wall_y - e * (free_y - wall_y), 1e-12);
  EXPECT_NEAR(ahead.state(2), now.state(2), 1e-12);
  EXPECT_NEAR(ahead.state(3), -e * now.state(3), 1e-12);
  // And the true ball, to within the prediction's uncertainty (three sigmas, ~2 mm here).
  const Vector2d truth(0.5 * t, wall_y - e * 1.0 * (t - t_hit));
  const double err = (ahead.state.head<2>() - truth).norm();
  EXPECT_LT(err, 3 * position_sigma(ahead));
  EXPECT_LT(err, 0.004);
  // Detections after the rebound fall inside the gate: the track goes on, not restarts.
  for (double tk = 0.105; tk <= 0.3; tk += kFrame) {
    const Vector2d p =
        tk < t_hit ? ball.at(tk) : Vector2d(0.5 * tk, wall_y - e * 1.0 * (tk - t_hit));
    EXPECT_EQ(tracker.update(tk, p + noise()), UpdateOutcome::Updated) << "t = " << tk;
  }
  EXPECT_NEAR(tracker.estimate().state(3), -e * 1.0, 0.15);
}

TEST(Tracker, LetsTheBallIntoTheGoalThroughTheMouthOnly) {
  const TrackerGeometry g = table();
  const double end_x = g.half_length_m - g.ball_radius_m;  // 0.5825
  for (const double y : {0.0, 0.2}) {
    BallTracker tracker(TrackerConfig{}, g);
    const StraightBall ball{{0.3, y}, {2.0, 0.0}};
    Noise noise(3, 0.0005);
    feed(tracker, ball, 0, 0.1, noise);
    const double t = 0.16;  // 0.62 m without a wall
    const BallEstimateV e = tracker.estimate_at(t);
    if (y == 0.0) {  // in the mouth (|y| < 0.1025): into the pocket, not yet at its back wall
      EXPECT_NEAR(e.state(0), 0.62, 0.003);
      EXPECT_NEAR(e.state(2), 2.0, 0.05);
    } else {  // the end wall
      EXPECT_NEAR(e.state(0), end_x - g.wall_restitution * (0.62 - end_x), 0.003);
      EXPECT_NEAR(e.state(2), -g.wall_restitution * 2.0, 0.05);
    }
  }
}

TEST(Tracker, OcclusionKeepsPredictingWithGrowingCovarianceAndReacquires) {
  BallTracker tracker(TrackerConfig{}, table());
  const StraightBall ball{{-0.2, 0.1}, {1.0, -0.5}};
  Noise noise(4, 0.001);
  feed(tracker, ball, 0, 0.2, noise);
  double last_trace = tracker.estimate().covariance.topLeftCorner<2, 2>().trace();
  // 30 ms hidden (six frames without a detection), e.g. under a figure.
  for (int k = 1; k <= 6; ++k) {
    const double t = 0.2 + k * kFrame;
    tracker.predict(t);
    const BallEstimateV e = tracker.estimate();
    EXPECT_FALSE(e.detected);
    EXPECT_FALSE(e.lost);
    const double trace = e.covariance.topLeftCorner<2, 2>().trace();
    EXPECT_GT(trace, last_trace) << "frame " << k;
    last_trace = trace;
    const double err = (e.state.head<2>() - ball.at(t)).norm();
    EXPECT_LT(err, 3 * position_sigma(e)) << "frame " << k;
    EXPECT_LT(err, 0.004) << "frame " << k;
  }
  const double t = 0.235;
  EXPECT_EQ(tracker.update(t, ball.at(t) + noise()), UpdateOutcome::Updated);
  const BallEstimateV e = tracker.estimate();
  EXPECT_TRUE(e.detected);
  EXPECT_LT((e.covariance.topLeftCorner<2, 2>().trace()), last_trace);
  EXPECT_NEAR(e.state(2), 1.0, 0.1);
}

TEST(Tracker, ReportsLostAfterTheConfiguredTimeAndStartsAgain) {
  TrackerConfig config;
  config.lost_after_s = 0.1;
  BallTracker tracker(config, table());
  EXPECT_TRUE(tracker.estimate().lost);  // no track yet
  const StraightBall ball{{0.0, 0.0}, {0.3, 0.2}};
  Noise noise(5, 0.001);
  feed(tracker, ball, 0, 0.1, noise);
  tracker.predict(0.195);
  EXPECT_FALSE(tracker.estimate().lost);
  EXPECT_TRUE(tracker.estimate_at(0.205).lost);
  tracker.predict(0.205);
  EXPECT_TRUE(tracker.estimate().lost);
  // The next detection starts a new track there, at rest until shown otherwise.
  const Vector2d seen(-0.3, 0.25);
  EXPECT_EQ(tracker.update(0.21, seen), UpdateOutcome::Initialised);
  const BallEstimateV e = tracker.estimate();
  EXPECT_FALSE(e.lost);
  EXPECT_TRUE(e.detected);
  EXPECT_EQ(e.state.head<2>(), seen);
  EXPECT_EQ(e.state.tail<2>(), Vector2d::Zero());
}

TEST(Tracker, EstimateAtLatencyMatchesTheTrueFuturePositionAndChangesNothing) {
  BallTracker tracker(TrackerConfig{}, table());
  const StraightBall ball{{-0.3, -0.1}, {2.0, 0.8}};
  Noise noise(6, 0.001);
  feed(tracker, ball, 0, 0.2, noise);
  const BallEstimateV before = tracker.estimate();
  for (const double latency : {0.01, 0.03, 0.05}) {
    const BallEstimateV ahead = tracker.estimate_at(0.2 + latency);
    EXPECT_EQ(ahead.capture_time_s, 0.2 + latency);
    EXPECT_FALSE(ahead.detected);
    // The position error grows with the velocity error times the latency (~0.05 m/s x 50 ms).
    const double err = (ahead.state.head<2>() - ball.at(0.2 + latency)).norm();
    EXPECT_LT(err, 3 * position_sigma(ahead)) << "latency " << latency;
    EXPECT_LT(err, 0.005) << "latency " << latency;
    EXPECT_GT(ahead.covariance(0, 0), before.covariance(0, 0));
  }
  const BallEstimateV after = tracker.estimate();
  EXPECT_EQ(after.state, before.state);
  EXPECT_EQ(after.covariance, before.covariance);
  EXPECT_EQ(after.capture_time_s, before.capture_time_s);
}

TEST(Tracker, RefusesMeasurementsThatAreNot) {
  BallTracker tracker(TrackerConfig{}, table());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(tracker.update(0.0, Vector2d(nan, 0.1)), UpdateOutcome::Refused);
  EXPECT_FALSE(tracker.initialised());
  const StraightBall ball{{0.1, 0.1}, {0.5, 0.0}};
  Noise noise(7, 0.001);
  feed(tracker, ball, 0, 0.1, noise);
  const BallEstimateV before = tracker.estimate();
  const Eigen::Matrix2d r = Eigen::Matrix2d::Identity() * 1e-6;
  EXPECT_EQ(tracker.update(0.105, Vector2d(nan, 0.1)), UpdateOutcome::Refused);
  EXPECT_EQ(tracker.update(nan, Vector2d(0.15, 0.1)), UpdateOutcome::Refused);
  EXPECT_EQ(tracker.update(0.105, Vector2d(0.15, 0.1), r * nan), UpdateOutcome::Refused);
  EXPECT_EQ(tracker.update(0.105, Vector2d(0.15, 0.1), -r), UpdateOutcome::Refused);
  EXPECT_EQ(tracker.update(0.05, Vector2d(0.125, 0.1)), UpdateOutcome::Refused);  // the past
  EXPECT_EQ(tracker.update(0.105, Vector2d(3.0, 0.1)), UpdateOutcome::Refused);   // off table
  const BallEstimateV after = tracker.estimate();
  EXPECT_EQ(after.state, before.state);
  EXPECT_EQ(after.covariance, before.covariance);
  EXPECT_EQ(after.capture_time_s, before.capture_time_s);
  EXPECT_TRUE(after.detected);
}

TEST(Tracker, FarDetectionRestartsTheTrackAfterTheConfiguredOutliers) {
  TrackerConfig config;
  config.reinit_after_outliers = 2;
  BallTracker tracker(config, table());
  const StraightBall ball{{0.0, 0.0}, {0.4, 0.0}};
  Noise noise(8, 0.001);
  feed(tracker, ball, 0, 0.1, noise);
  // 10 cm off the prediction, tens of sigmas: once is an outlier, the track only predicts.
  EXPECT_EQ(tracker.update(0.105, Vector2d(0.142, 0.1)), UpdateOutcome::Rejected);
  EXPECT_FALSE(tracker.estimate().detected);
  EXPECT_NEAR(tracker.estimate().state(0), ball.at(0.105).x(), 0.002);
  // A good detection in between clears the count.
  EXPECT_EQ(tracker.update(0.11, ball.at(0.11)), UpdateOutcome::Updated);
  EXPECT_EQ(tracker.update(0.115, Vector2d(0.146, 0.1)), UpdateOutcome::Rejected);
  // Twice in a row (a kick): a new track where the ball now is.
  EXPECT_EQ(tracker.update(0.12, Vector2d(0.15, 0.1)), UpdateOutcome::Reinitialised);
  EXPECT_EQ(tracker.estimate().state.head<2>(), Vector2d(0.15, 0.1));
  EXPECT_TRUE(tracker.estimate().detected);
}

TEST(Tracker, ConfigReadsEveryKeyAndRefusesUnknownOnes) {
  const config::Node root = config::Node::load_string(
      "tracker: {accel_psd_m2ps3: 5, lost_after_s: 0.2, gate_mahalanobis: 6, "
      "reinit_after_outliers: 3, pixel_noise_px: 0.5}",
      "track.yaml");
  const TrackerConfig c = load_tracker_config(root.child("tracker"));
  EXPECT_EQ(c.accel_psd_m2ps3, 5);
  EXPECT_EQ(c.lost_after_s, 0.2);
  EXPECT_EQ(c.gate_mahalanobis, 6);
  EXPECT_EQ(c.reinit_after_outliers, 3);
  EXPECT_EQ(c.pixel_noise_px, 0.5);
  auto error_of = [](const std::string& text) -> std::string {
    try {
      const config::Node r = config::Node::load_string(text, "track.yaml");
      load_tracker_config(r.child("tracker"));
    } catch (const config::ConfigError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of("tracker: {lost_after: 0.1}").find("track.yaml: tracker.lost_after"),
            std::string::npos);
  EXPECT_NE(error_of("tracker: {lost_after_s: 0}").find("must be > 0, got 0"), std::string::npos);
}

// The pipeline on rendered frames: a camera 0.8 m under the field looking up, the table's x
// along the image rows, and a ball drawn where the camera model projects it.
TEST(TrackerPipeline, FollowsABallDrawnThroughACalibratedCameraAcrossARebound) {
  const TrackerGeometry g = table();
  const Intrinsics in = Intrinsics::from_fov(640, 480, 1.4);
  const CameraModel camera = CameraModel::look_at(in, {0.01, -0.02, -0.8}, {0, 0, 0}, {0, 1, 0});
  const Calibration calibration = Calibration::of(camera, g.ball_radius_m);
  BallPipeline pipeline(calibration, DetectorConfig{}, TrackerConfig{}, g);
  const double radius_px = pipeline.detector().config().ball_radius_px;
  EXPECT_GT(radius_px, 6);
  EXPECT_LT(radius_px, 12);

  cv::Mat background(in.height, in.width, CV_8UC1);
  cv::RNG rng(9);
  rng.fill(background, cv::RNG::UNIFORM, 40, 90);
  cv::GaussianBlur(background, background, cv::Size(5, 5), 1.5);
  pipeline.learn_background(background);

  // Up the field toward the side wall at y = 0.3225, off it at 0.7 of the speed.
  const double wall_y = g.half_width_m - g.ball_radius_m, e = g.wall_restitution;
  const Vector2d p0(-0.3, 0.1), v(1.0, 1.5);
  const double t_hit = (wall_y - p0.y()) / v.y();
  auto truth = [&](double t) -> Vector4d {
    if (t < t_hit) return {p0.x() + v.x() * t, p0.y() + v.y() * t, v.x(), v.y()};
    return {p0.x() + v.x() * t, wall_y - e * v.y() * (t - t_hit), v.x(), -e * v.y()};
  };
  cv::RNG noise(10);
  cv::Mat noise_img(background.size(), CV_16S);
  int windowed = 0;
  for (int k = 0; k <= 60; ++k) {
    const double t = k * kFrame;
    const Vector4d s = truth(t);
    cv::Point2d px;
    ASSERT_TRUE(camera.project({s(0), s(1), g.ball_radius_m}, &px));
    cv::Mat frame = background.clone();
    cv::circle(frame, cv::Point(int(std::lround(px.x * 256)), int(std::lround(px.y * 256))),
               int(std::lround(radius_px * 256)), cv::Scalar(230), cv::FILLED, cv::LINE_AA, 8);
    noise.fill(noise_img, cv::RNG::NORMAL, 0, 2.0);
    cv::add(frame, noise_img, frame, cv::noArray(), CV_8U);

    const BallEstimateV est = pipeline.process(frame, t);
    ASSERT_TRUE(pipeline.last_detection().found) << "frame " << k;
    EXPECT_TRUE(est.detected) << "frame " << k;
    EXPECT_FALSE(est.lost);
    if (pipeline.last_search_window().area() < in.width * in.height / 4) ++windowed;
    if (k >= 10) {  // converged: the tracker sees the ball to a millimetre or two
      EXPECT_LT((est.state.head<2>() - s.head<2>()).norm(), 0.002) << "frame " << k;
    }
    if (k >= 20 && std::abs(t - t_hit) > 0.03) {
      EXPECT_LT((est.state.tail<2>() - s.tail<2>()).norm(), 0.15) << "frame " << k;
    }
  }
  EXPECT_EQ(windowed, 60);  // every frame but the first was searched in a window only
  EXPECT_NE(pipeline.last_outcome(), UpdateOutcome::Reinitialised);
}

}  // namespace
}  // namespace foos::vision

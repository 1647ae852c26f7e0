// Calibration: the exact calibration of a known camera maps pixels and table points both ways,
// fit_plane recovers a camera's plane homography from a few noisy points, a checkerboard seen in
// synthetic images gives back the camera's intrinsics, the YAML file round-trips exactly and
// refuses malformed files by key path, and ArUco markers are found where they were drawn.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>
#include <string>

#include "foos/config/yaml_config.h"
#include "foos/vision/calibration.h"

namespace foos::vision {
namespace {

constexpr double kBallZ = 0.0175;              // the ball's centre plane (docs/spec.md: radius)
constexpr double kHalfL = 0.6, kHalfW = 0.34;  // half the field, 1.200 x 0.680 m

const std::array<double, 5> kDistortion{-0.25, 0.08, 0.001, -0.0005, -0.01};

// 0.6 m below the field, a little off centre, looking up at it through a wide distorted lens.
CameraModel below_camera() {
  Intrinsics in = Intrinsics::from_fov(640, 480, 1.6);
  in.distortion = kDistortion;
  return CameraModel::look_at(in, {0.05, -0.02, -0.6}, {0, 0, 0}, {1, 0, 0});
}

cv::Point2d project(const CameraModel& cam, double x, double y, double z = kBallZ) {
  cv::Point2d px;
  EXPECT_TRUE(cam.project({x, y, z}, &px));
  return px;
}

// The field's corners, edge midpoints and centre: what a user clicks or marks.
std::vector<Eigen::Vector2d> field_points() {
  std::vector<Eigen::Vector2d> p;
  for (double x : {-kHalfL, 0.0, kHalfL})
    for (double y : {-kHalfW, 0.0, kHalfW}) p.emplace_back(x, y);
  return p;
}

TEST(Calibration, OfACameraMapsTableToPixelAndBackWithinAMicrometre) {
  const CameraModel cam = below_camera();
  const Calibration cal = Calibration::of(cam, kBallZ);
  for (double x = -kHalfL; x <= kHalfL + 1e-9; x += 0.1)
    for (double y = -kHalfW; y <= kHalfW + 1e-9; y += 0.068) {
      cv::Point2d px;
      ASSERT_TRUE(cal.table_to_pixel({x, y}, &px));
      // The homography maps undistorted pixels: the distorted pixel is where the camera sees it.
      const cv::Point2d seen = project(cam, x, y);
      EXPECT_NEAR(px.x, seen.x, 1e-6);
      EXPECT_NEAR(px.y, seen.y, 1e-6);
      Eigen::Vector2d back;
      ASSERT_TRUE(cal.pixel_to_table(px, &back));
      EXPECT_NEAR(back.x(), x, 1e-6);
      EXPECT_NEAR(back.y(), y, 1e-6);
    }
}

TEST(Calibration, TableToPixelRefusesAPointBehindTheCamera) {
  const CameraModel cam = below_camera();
  const Calibration cal = Calibration::of(cam, kBallZ);
  // The camera's axis leans toward -x; far along +x the plane is behind it.
  cv::Point2d px;
  ASSERT_FALSE(cam.project({100, 0, kBallZ}, &px));
  EXPECT_FALSE(cal.table_to_pixel({100, 0}, &px));
}

TEST(Calibration, OfAnObliqueCameraRefusesPixelsAboveTheHorizon) {
  // 0.3 m above the field, 1 m from its centre, looking at it: the image's top rows see above
  // the horizon, so the homography's sign cannot come from its normalisation (h22 = the w of
  // pixel (0, 0), which sees the sky); Calibration::of must set it from the camera's side.
  const CameraModel oblique = CameraModel::look_at(Intrinsics::from_fov(1280, 720, 1.2),
                                                   {0, -1.0, 0.3}, {0, 0, 0}, {0, 0, 1});
  const Calibration cal = Calibration::of(oblique, kBallZ);
  cv::Point2d px;
  ASSERT_TRUE(cal.table_to_pixel({0.5, 0.3}, &px));
  const cv::Point2d seen = project(oblique, 0.5, 0.3);
  EXPECT_NEAR(px.x, seen.x, 1e-6);
  EXPECT_NEAR(px.y, seen.y, 1e-6);
  Eigen::Vector2d back;
  ASSERT_TRUE(cal.pixel_to_table(px, &back));
  EXPECT_NEAR((back - Eigen::Vector2d(0.5, 0.3)).norm(), 0, 1e-6);
  EXPECT_FALSE(cal.pixel_to_table({0, 0}, &back));     // above the horizon
  EXPECT_TRUE(cal.pixel_to_table({640, 719}, &back));  // the field, near the camera
  EXPECT_FALSE(cal.table_to_pixel({0, -2.0}, &px));    // behind it
  // So must fit_plane, from the points' side.
  std::vector<cv::Point2d> pixels;
  const std::vector<Eigen::Vector2d> table = field_points();
  for (const auto& p : table) pixels.push_back(project(oblique, p.x(), p.y()));
  const Calibration fitted = fit_plane(oblique.intrinsics(), pixels, table, kBallZ);
  ASSERT_TRUE(fitted.pixel_to_table(seen, &back));
  EXPECT_NEAR((back - Eigen::Vector2d(0.5, 0.3)).norm(), 0, 1e-6);
  EXPECT_FALSE(fitted.pixel_to_table({0, 0}, &back));
}

TEST(Calibration, JacobianInvertsTheProjectionsDerivative) {
  const Calibration cal = Calibration::of(below_camera(), kBallZ);
  const double h = 1e-5;  // m
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.55, -0.3)}) {
    cv::Point2d px, px_x, px_y;
    ASSERT_TRUE(cal.table_to_pixel(p, &px));
    ASSERT_TRUE(cal.table_to_pixel(p + Eigen::Vector2d(h, 0), &px_x));
    ASSERT_TRUE(cal.table_to_pixel(p + Eigen::Vector2d(0, h), &px_y));
    Eigen::Matrix2d d_pixel;  // d(pixel) / d(table)
    d_pixel << (px_x.x - px.x) / h, (px_y.x - px.x) / h, (px_x.y - px.y) / h, (px_y.y - px.y) / h;
    // Forward differences of 10 µm leave about 1e-4 relative error.
    EXPECT_NEAR((cal.jacobian(px) * d_pixel - Eigen::Matrix2d::Identity()).norm(), 0, 1e-3);
  }
}

TEST(Calibration, FitPlaneWithoutNoiseIsExact) {
  const CameraModel cam = below_camera();
  std::vector<cv::Point2d> pixels;
  const std::vector<Eigen::Vector2d> table = field_points();
  for (const auto& p : table) pixels.push_back(project(cam, p.x(), p.y()));
  const Calibration cal = fit_plane(cam.intrinsics(), pixels, table, kBallZ);
  EXPECT_LT(cal.plane_rms_m, 1e-7);
  for (double x = -kHalfL; x <= kHalfL + 1e-9; x += 0.15)
    for (double y = -kHalfW; y <= kHalfW + 1e-9; y += 0.085) {
      Eigen::Vector2d xy;
      ASSERT_TRUE(cal.pixel_to_table(project(cam, x, y), &xy));
      EXPECT_NEAR(xy.x(), x, 1e-6);
      EXPECT_NEAR(xy.y(), y, 1e-6);
    }
}

TEST(Calibration, FitPlaneRecoversTheFieldFromNoisyPointsToWithinThePixelNoise) {
  const CameraModel cam = below_camera();
  const double noise_px = 0.1;
  std::mt19937 rng(20240611);
  std::normal_distribution<double> noise(0, noise_px);
  std::vector<cv::Point2d> pixels;
  const std::vector<Eigen::Vector2d> table = field_points();
  for (const auto& p : table) {
    const cv::Point2d px = project(cam, p.x(), p.y());
    pixels.push_back({px.x + noise(rng), px.y + noise(rng)});
  }
  const Calibration cal = fit_plane(cam.intrinsics(), pixels, table, kBallZ);
  // A pixel covers ≈ 2 mm at the field's centre and ≈ 2.9 mm at its corners (wide lens, oblique
  // view), so 0.1 px of noise is up to ≈ 0.3 mm per axis at a point. The fit cannot do better
  // than its points: over 500 seeds the RMS error over the field stayed under 0.37 mm and the
  // worst point (always near a corner) under 1.12 mm; bounds: 0.5 mm and 4 σ at the corners.
  const double corner_m_per_px =
      Calibration::of(cam, kBallZ).jacobian(project(cam, kHalfL, kHalfW)).norm() / std::sqrt(2);
  EXPECT_GT(cal.plane_rms_m, 0);
  EXPECT_LT(cal.plane_rms_m, 0.5e-3);
  double worst = 0, sum_sq = 0;
  int n = 0;
  for (double x = -kHalfL; x <= kHalfL + 1e-9; x += 0.05)
    for (double y = -kHalfW; y <= kHalfW + 1e-9; y += 0.034) {
      Eigen::Vector2d xy;
      ASSERT_TRUE(cal.pixel_to_table(project(cam, x, y), &xy));
      const double e = (xy - Eigen::Vector2d(x, y)).norm();
      worst = std::max(worst, e);
      sum_sq += e * e;
      ++n;
    }
  EXPECT_LT(std::sqrt(sum_sq / n), 0.5e-3);
  EXPECT_LT(worst, 4 * noise_px * corner_m_per_px);
}

TEST(Calibration, APlaneFittedOnTheFieldMovesToTheBallsCentreHeight) {
  const CameraModel cam = below_camera();
  std::vector<cv::Point2d> pixels;
  const std::vector<Eigen::Vector2d> table = field_points();
  for (const auto& p : table) pixels.push_back(project(cam, p.x(), p.y(), 0.0));
  const Calibration on_field = fit_plane(cam.intrinsics(), pixels, table, 0.0);
  const Calibration moved = on_field.with_plane_z(kBallZ);
  EXPECT_EQ(moved.plane_z_m, kBallZ);
  // Without noise the recovered pose is exact; the parallax it corrects is ≈ 2 cm at the
  // field's corners (0.0175 m of height seen from 0.6 m below, 0.7 m off the axis).
  double parallax = 0;
  for (double x = -kHalfL; x <= kHalfL + 1e-9; x += 0.15)
    for (double y = -kHalfW; y <= kHalfW + 1e-9; y += 0.085) {
      const cv::Point2d px = project(cam, x, y, kBallZ);
      Eigen::Vector2d xy, xy_field;
      ASSERT_TRUE(moved.pixel_to_table(px, &xy));
      ASSERT_TRUE(on_field.pixel_to_table(px, &xy_field));
      EXPECT_NEAR(xy.x(), x, 1e-6);
      EXPECT_NEAR(xy.y(), y, 1e-6);
      parallax = std::max(parallax, (xy_field - xy).norm());
    }
  EXPECT_GT(parallax, 0.015);
}

TEST(Calibration, FitPlaneRefusesTooFewMismatchedOrCollinearPoints) {
  const CameraModel cam = below_camera();
  const auto fit = [&](const std::vector<Eigen::Vector2d>& table) {
    std::vector<cv::Point2d> pixels;
    for (const auto& p : table) pixels.push_back(project(cam, p.x(), p.y()));
    return fit_plane(cam.intrinsics(), pixels, table, kBallZ);
  };
  EXPECT_THROW(fit({{-0.6, -0.34}, {0.6, -0.34}, {0.6, 0.34}}), std::invalid_argument);
  // Five points along one diagonal.
  std::vector<Eigen::Vector2d> diagonal;
  for (double t = -1; t <= 1; t += 0.5) diagonal.emplace_back(0.6 * t, 0.34 * t);
  EXPECT_THROW(fit(diagonal), std::invalid_argument);
  // Four points, three of them on the near long edge.
  EXPECT_THROW(fit({{-0.6, -0.34}, {0, -0.34}, {0.6, -0.34}, {0, 0.34}}), std::invalid_argument);
  const std::vector<Eigen::Vector2d> table = field_points();
  std::vector<cv::Point2d> pixels;
  for (const auto& p : table) pixels.push_back(project(cam, p.x(), p.y()));
  pixels.pop_back();
  EXPECT_THROW(fit_plane(cam.intrinsics(), pixels, table, kBallZ), std::invalid_argument);
}

// --- Checkerboard ---------------------------------------------------------------------------

// Undistorted normalised coordinates of every pixel's centre, row by row: the same for every
// pose of the board, so computed once.
std::vector<cv::Point2d> pixel_rays(const Intrinsics& in) {
  std::vector<cv::Point2d> pixels, rays;
  for (int v = 0; v < in.height; ++v)
    for (int u = 0; u < in.width; ++u) pixels.emplace_back(u, v);
  cv::undistortPoints(pixels, rays, in.camera_matrix(), in.dist_coeffs(), cv::noArray(),
                      cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
  return rays;
}

// A checkerboard in the plane z = 0 (inner corner (c, r) at (c, r) · square_m, squares from -1
// to the corner count) as `cam` sees it, on a white surround. Each pixel is box-filtered over
// its footprint on the board, so edges fall where they should to a fraction of a pixel.
cv::Mat render_board(const CameraModel& cam, const std::vector<cv::Point2d>& rays, cv::Size inner,
                     double square_m) {
  const int w = cam.intrinsics().width, h = cam.intrinsics().height;
  cv::Mat bx(h, w, CV_64F), by(h, w, CV_64F);  // board coordinates in squares
  const Eigen::Matrix3d rt = cam.rotation().transpose();
  const Eigen::Vector3d& pos = cam.position();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const cv::Point2d& r = rays[v * w + u];
      const Eigen::Vector3d ray = rt * Eigen::Vector3d(r.x, r.y, 1);
      const double s = -pos.z() / ray.z();
      const bool hits = std::abs(ray.z()) > 1e-12 && s > 0;
      bx.at<double>(v, u) = hits ? (pos.x() + s * ray.x()) / square_m : nan;
      by.at<double>(v, u) = hits ? (pos.y() + s * ray.y()) / square_m : nan;
    }
  // A box filter of width `f` across a step at integer t: the sign of the square, ramped.
  const auto soft_parity = [](double t, double f) {
    const double e = std::abs(t - std::round(t));
    return (static_cast<long>(std::floor(t)) % 2 == 0 ? 1.0 : -1.0) * std::min(1.0, 2 * e / f);
  };
  const auto coverage = [](double t, double lo, double hi, double f) {
    const double a = std::clamp((t - lo) / f + 0.5, 0.0, 1.0);
    const double b = std::clamp((hi - t) / f + 0.5, 0.0, 1.0);
    return std::max(0.0, a + b - 1);
  };
  const double black = 30, white = 220;
  cv::Mat image(h, w, CV_8U);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const double x = bx.at<double>(v, u), y = by.at<double>(v, u);
      if (!std::isfinite(x) || !std::isfinite(y)) {
        image.at<uint8_t>(v, u) = static_cast<uint8_t>(white);
        continue;
      }
      // The pixel's footprint on the board, along the board's axes, from its neighbours.
      const int u1 = std::min(u + 1, w - 1), u0 = std::max(u - 1, 0);
      const int v1 = std::min(v + 1, h - 1), v0 = std::max(v - 1, 0);
      const double fx = (std::abs(bx.at<double>(v, u1) - bx.at<double>(v, u0)) / (u1 - u0) +
                         std::abs(bx.at<double>(v1, u) - bx.at<double>(v0, u)) / (v1 - v0));
      const double fy = (std::abs(by.at<double>(v, u1) - by.at<double>(v, u0)) / (u1 - u0) +
                         std::abs(by.at<double>(v1, u) - by.at<double>(v0, u)) / (v1 - v0));
      if (!std::isfinite(fx) || !std::isfinite(fy)) {  // the board's horizon: never in view
        image.at<uint8_t>(v, u) = static_cast<uint8_t>(white);
        continue;
      }
      // Square (i, j) is black when i + j is even.
      const double board = 0.5 - 0.5 * soft_parity(x, fx) * soft_parity(y, fy);
      const double inside = coverage(x, -1, inner.width, fx) * coverage(y, -1, inner.height, fy);
      const double value = white + inside * board * (black - white);
      image.at<uint8_t>(v, u) = static_cast<uint8_t>(std::lround(value));
    }
  return image;
}

TEST(Calibration, CheckerboardRecoversTheIntrinsicsOfASyntheticCamera) {
  Intrinsics truth;
  truth.width = 640;
  truth.height = 480;
  truth.fx = 520;
  truth.fy = 515;
  truth.cx = 323.5;
  truth.cy = 236.0;
  truth.distortion = kDistortion;
  const cv::Size inner(9, 6);
  const double square = 0.025;  // m
  const Eigen::Vector3d centre(4 * square, 2.5 * square, 0);

  // Views from straight on and tilted up to 35° from four sides, the board pushed toward the
  // image's edges, where the distortion shows.
  struct Pose {
    double tilt_deg, azimuth_deg, distance_m, dx, dy, roll_deg;
  };
  const std::vector<Pose> poses = {
      {0, 0, 0.42, 0, 0, 90},
      {15, 0, 0.42, 0.12, 0.085, 90},
      {15, 90, 0.42, -0.12, 0.085, 90},
      {15, 180, 0.42, -0.12, -0.085, 90},
      {15, 270, 0.42, 0.11, -0.085, 90},
      {30, 45, 0.45, 0.12, 0, 80},
      {30, 135, 0.45, 0, 0.09, 100},
      {30, 225, 0.45, -0.12, 0, 85},
      {30, 315, 0.45, 0, -0.09, 95},
      {35, 0, 0.40, 0, 0, 0},
      {25, 90, 0.42, 0.04, 0.08, 10},
  };
  const std::vector<cv::Point2d> rays = pixel_rays(truth);
  std::vector<cv::Mat> images;
  for (const Pose& p : poses) {
    const double t = p.tilt_deg * M_PI / 180, a = p.azimuth_deg * M_PI / 180;
    const double g = p.roll_deg * M_PI / 180;
    const Eigen::Vector3d dir(std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), -std::cos(t));
    const CameraModel cam = CameraModel::look_at(truth, centre + p.distance_m * dir,
                                                 centre + Eigen::Vector3d(p.dx, p.dy, 0),
                                                 {std::cos(g), std::sin(g), 0});
    // The fixture's own check: the whole board (with its outer squares) is in the image.
    for (double x : {-1.0, inner.width + 0.0})
      for (double y : {-1.0, inner.height + 0.0}) {
        cv::Point2d px;
        ASSERT_TRUE(cam.project({x * square, y * square, 0}, &px));
        ASSERT_TRUE(px.x > 5 && px.x < truth.width - 6 && px.y > 5 && px.y < truth.height - 6)
            << "pose " << images.size() << ": board corner at " << px;
      }
    images.push_back(render_board(cam, rays, inner, square));
  }
  // A view without the board is reported, not used.
  images.insert(images.begin() + 3, cv::Mat(truth.height, truth.width, CV_8U, cv::Scalar(128)));

  const CheckerboardResult r = calibrate_checkerboard(images, inner, square);
  EXPECT_EQ(r.views_used, static_cast<int>(poses.size()));
  EXPECT_EQ(r.rejected, std::vector<int>{3});
  // Rendered edges are exact to ~0.05 px (box filter, 8-bit grey), so the fit is far better
  // than a real one; 1 % and 0.02 leave room for the correlation of the focal length with the
  // board's distance and of k1 with k2, k3 over a board that does not reach the image corners.
  EXPECT_LT(r.rms_px, 0.2);
  const Intrinsics& in = r.intrinsics;
  EXPECT_EQ(in.width, truth.width);
  EXPECT_EQ(in.height, truth.height);
  EXPECT_NEAR(in.fx, truth.fx, 0.01 * truth.fx);
  EXPECT_NEAR(in.fy, truth.fy, 0.01 * truth.fy);
  EXPECT_NEAR(in.cx, truth.cx, 0.01 * truth.cx);
  EXPECT_NEAR(in.cy, truth.cy, 0.01 * truth.cy);
  EXPECT_NEAR(in.distortion[0], truth.distortion[0], 0.02);
  // What matters downstream: the ray each pixel sees, up to a homography (a slightly different
  // focal length or principal point with a slightly turned pose), which the plane's fit takes
  // up. Where the boards were the fitted lens agrees with the true one to a tenth of a pixel;
  // in the image's far corners, which no board reached, k3 extrapolates: 0.3 px there.
  std::vector<cv::Point2d> grid, ray_true, ray_fit;
  for (int v = 20; v < truth.height; v += 40)
    for (int u = 20; u < truth.width; u += 40) grid.emplace_back(u, v);
  const cv::TermCriteria exact(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14);
  cv::undistortPoints(grid, ray_true, truth.camera_matrix(), truth.dist_coeffs(), cv::noArray(),
                      truth.camera_matrix(), exact);
  cv::undistortPoints(grid, ray_fit, in.camera_matrix(), in.dist_coeffs(), cv::noArray(),
                      truth.camera_matrix(), exact);
  const cv::Matx33d h(cv::findHomography(ray_fit, ray_true, 0));
  double worst_covered_px = 0, worst_px = 0;
  for (size_t i = 0; i < grid.size(); ++i) {
    const cv::Vec3d q = h * cv::Vec3d(ray_fit[i].x, ray_fit[i].y, 1);
    const double e = cv::norm(cv::Point2d(q[0] / q[2], q[1] / q[2]) - ray_true[i]);
    const bool far_corner = (grid[i].x < 40 || grid[i].x > truth.width - 40) &&
                            (grid[i].y < 40 || grid[i].y > truth.height - 40);
    if (!far_corner) worst_covered_px = std::max(worst_covered_px, e);
    worst_px = std::max(worst_px, e);
  }
  EXPECT_LT(worst_covered_px, 0.1);
  EXPECT_LT(worst_px, 0.3);
}

TEST(Calibration, CheckerboardWithFewerThanThreeViewsIsRefused) {
  const std::vector<cv::Mat> blank(4, cv::Mat(120, 160, CV_8U, cv::Scalar(128)));
  try {
    calibrate_checkerboard(blank, {9, 6}, 0.025);
    FAIL() << "no board in any image was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("found in 0 of 4"), std::string::npos) << e.what();
  }
}

// --- The YAML file --------------------------------------------------------------------------

class CalibrationFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("foos_test_calibration_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  // The message of the ConfigError a file's text is refused with.
  std::string refusal(const std::string& text) const {
    const std::string file = write("bad.yaml", text);
    try {
      load_calibration(file);
    } catch (const config::ConfigError& e) {
      return e.what();
    }
    return "(accepted)";
  }
  std::filesystem::path dir_;
};

const char* const kValidFile = R"(calibration:
  width: 640
  height: 480
  fx: 310.5
  fy: 311.25
  cx: 319.5
  cy: 239.5
  distortion: [-0.25, 0.08, 0.001, -0.0005, -0.01]
  homography: [0.002, 0, -0.6, 0, 0.002, -0.5, 0, 0, 1]
  plane_z_m: 0.0175
  reprojection_rms_px: 0.2
  plane_rms_m: 0.0003
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST_F(CalibrationFile, SaveThenLoadIsExact) {
  Calibration c = Calibration::of(below_camera(), kBallZ);
  c.intrinsics.fx = 1.0 / 3.0 * 931;  // digits a short format would lose
  c.reprojection_rms_px = 0.1 + 0.2;
  c.plane_rms_m = 2.0 / 7000;
  const std::string file = path("cam.yaml");
  save_calibration(c, file);
  save_calibration(c, file);  // over an existing file
  const Calibration l = load_calibration(file);
  EXPECT_EQ(l.intrinsics.width, c.intrinsics.width);
  EXPECT_EQ(l.intrinsics.height, c.intrinsics.height);
  EXPECT_EQ(l.intrinsics.fx, c.intrinsics.fx);
  EXPECT_EQ(l.intrinsics.fy, c.intrinsics.fy);
  EXPECT_EQ(l.intrinsics.cx, c.intrinsics.cx);
  EXPECT_EQ(l.intrinsics.cy, c.intrinsics.cy);
  EXPECT_EQ(l.intrinsics.distortion, c.intrinsics.distortion);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(l.homography.val[i], c.homography.val[i]) << i;
  EXPECT_EQ(l.plane_z_m, c.plane_z_m);
  EXPECT_EQ(l.reprojection_rms_px, c.reprojection_rms_px);
  EXPECT_EQ(l.plane_rms_m, c.plane_rms_m);
  // Nothing but the file is left in the folder (no temporary).
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_), {}), 1);
}

TEST_F(CalibrationFile, SaveRefusesWhatLoadWouldRefuse) {
  Calibration c;
  c.homography = cv::Matx33d::zeros();
  EXPECT_THROW(save_calibration(c, path("cam.yaml")), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(path("cam.yaml")));
  EXPECT_THROW(save_calibration(Calibration{}, path("no/such/folder/cam.yaml")),
               std::runtime_error);
}

TEST_F(CalibrationFile, LoadReadsEveryKey) {
  const Calibration c = load_calibration(write("cam.yaml", kValidFile));
  EXPECT_EQ(c.intrinsics.fy, 311.25);
  EXPECT_EQ(c.intrinsics.distortion[3], -0.0005);
  EXPECT_EQ(c.homography(1, 2), -0.5);
  EXPECT_EQ(c.plane_rms_m, 0.0003);
}

TEST_F(CalibrationFile, MalformedFilesAreRefusedNamingTheKey) {
  const auto expect_refused = [&](const std::string& text, const std::vector<std::string>& parts) {
    const std::string msg = refusal(text);
    for (const std::string& part : parts)
      EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg;
  };
  expect_refused(replaced(kValidFile, "  fx:", "  fxx:"),
                 {"bad.yaml: ", "calibration.fxx: unknown key", "did you mean 'fx'"});
  expect_refused(replaced(kValidFile, "calibration:", "calibraton:"),
                 {"calibraton: unknown key", "did you mean 'calibration'"});
  expect_refused(replaced(kValidFile, "  fy: 311.25\n", ""), {"calibration.fy: is required"});
  expect_refused(replaced(kValidFile, "fx: 310.5", "fx: .nan"), {"calibration.fx:", "finite"});
  expect_refused(replaced(kValidFile, "fx: 310.5", "fx: -310.5"),
                 {"calibration.fx: must be > 0, got -310.5"});
  expect_refused(replaced(kValidFile, "width: 640", "width: 0"),
                 {"calibration.width: must be > 0"});
  expect_refused(replaced(kValidFile, ", -0.01]", "]"),
                 {"calibration.distortion: must be a list of 5 numbers", "got 4"});
  expect_refused(replaced(kValidFile, "[0.002, 0, -0.6, 0, 0.002, -0.5,", "[1, 2, 3, 2, 4, 6,"),
                 {"calibration.homography: must be invertible, got [1, 2, 3, 2, 4, 6"});
  expect_refused(replaced(kValidFile, "0, 0, 1]", "0, 0]"),
                 {"calibration.homography: must be a list of 9 numbers", "got 8"});
  expect_refused(replaced(kValidFile, "0, 0, 1]", "0, .inf, 1]"),
                 {"calibration.homography[7]:", "finite"});
  expect_refused("# no calibration here\n", {"bad.yaml: calibration: is required"});
}

// --- ArUco ----------------------------------------------------------------------------------

TEST(Calibration, ArucoMarkersAreFoundAtTheirCentresWithinHalfAPixel) {
  const cv::Ptr<cv::aruco::Dictionary> dict =
      cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  cv::Mat image(480, 640, CV_8U, cv::Scalar(255));
  struct Placed {
    int id;
    cv::Point2d centre;
  };
  std::vector<Placed> placed;
  // Upright markers: a marker of side s at column x0 spans pixel centres x0 .. x0 + s - 1, its
  // edges half a pixel outside them.
  const int side = 80;
  for (const auto& [id, x0, y0] : {std::tuple{3, 40, 40}, {17, 500, 60}, {42, 300, 350}}) {
    cv::Mat marker;
    cv::aruco::drawMarker(dict, id, side, marker);
    marker.copyTo(image(cv::Rect(x0, y0, side, side)));
    placed.push_back({id, {x0 + side / 2.0 - 0.5, y0 + side / 2.0 - 0.5}});
  }
  // One seen in perspective: a marker with a white margin warped into the image; its expected
  // centre is the mean of its warped corners.
  const int margin = 20, big = 100;
  cv::Mat marker, padded(big + 2 * margin, big + 2 * margin, CV_8U, cv::Scalar(255));
  cv::aruco::drawMarker(dict, 8, big, marker);
  marker.copyTo(padded(cv::Rect(margin, margin, big, big)));
  const double lo = margin - 0.5, hi = margin + big - 0.5;
  const std::vector<cv::Point2f> src = {{0, 0}, {139, 0}, {139, 139}, {0, 139}};
  const std::vector<cv::Point2f> dst = {{120, 200}, {235, 215}, {230, 330}, {110, 310}};
  const cv::Mat warp = cv::getPerspectiveTransform(src, dst);
  cv::warpPerspective(padded, image, warp, image.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
  cv::Point2d centre(0, 0);
  for (const auto& [x, y] : {std::pair{lo, lo}, {hi, lo}, {hi, hi}, {lo, hi}}) {
    const cv::Matx33d m(warp);
    const cv::Vec3d q = m * cv::Vec3d(x, y, 1);
    centre += cv::Point2d(q[0] / q[2], q[1] / q[2]) / 4;
  }
  placed.push_back({8, centre});
  std::sort(placed.begin(), placed.end(), [](auto& a, auto& b) { return a.id < b.id; });

  const std::vector<MarkerSighting> found = find_aruco_markers(image);
  ASSERT_EQ(found.size(), placed.size());
  for (size_t i = 0; i < found.size(); ++i) {
    EXPECT_EQ(found[i].id, placed[i].id);
    EXPECT_LT(cv::norm(found[i].centre - placed[i].centre), 0.5)
        << "marker " << found[i].id << " at " << found[i].centre << ", drawn at "
        << placed[i].centre;
  }
}

}  // namespace
}  // namespace foos::vision

// The simulated camera against optics: the ball's blob sits at the camera model's projection,
// motion blur draws a streak of speed x exposure, noise and vignetting have the configured
// size, figures hide the ball, the glass fades raised feet, and frames are reproducible.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "foos/sim2d/table_model.h"
#include "foos/sim2d/table_state.h"
#include "foos/vision/sim_camera.h"

namespace foos::vision {
namespace {

using Spots = std::vector<std::pair<double, double>>;

// The repository's camera files, found from this source file (tests/vision/ -> vision/cameras/).
const std::filesystem::path kCameraDir =
    std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "vision" /
    "cameras";

class SimCameraTest : public ::testing::Test {
 protected:
  sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  sim2d::TableState state = sim2d::initial_state(model);

  // No noise: what is measured is the optics alone.
  static SimCameraConfig quiet(SimCameraConfig c) {
    c.noise_sigma = 0;
    c.noise_bank_frames = 1;
    return c;
  }
  static double diff(const cv::Mat& a, const cv::Mat& b, int x, int y) {
    double s = 0;
    for (int c = 0; c < a.channels(); ++c)
      s += std::abs(double(a.ptr<uint8_t>(y)[x * a.channels() + c]) -
                    double(b.ptr<uint8_t>(y)[x * b.channels() + c]));
    return s;
  }
};

// Weighted moments of |image - reference| over a window, where the reference is the same
// state rendered without the ball: the ball's blob.
struct Blob {
  double weight = 0;
  cv::Point2d centroid;
  double var_along(const cv::Point2d& dir) const {
    return dir.x * dir.x * cxx + 2 * dir.x * dir.y * cxy + dir.y * dir.y * cyy;
  }
  double cxx = 0, cxy = 0, cyy = 0;
};

Blob measure_blob(const cv::Mat& img, const cv::Mat& bg, cv::Point2d around, int half) {
  Blob b;
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (int y = int(around.y) - half; y <= int(around.y) + half; ++y)
    for (int x = int(around.x) - half; x <= int(around.x) + half; ++x) {
      if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) continue;
      double w = 0;
      for (int c = 0; c < img.channels(); ++c)
        w += std::abs(double(img.ptr<uint8_t>(y)[x * img.channels() + c]) -
                      double(bg.ptr<uint8_t>(y)[x * bg.channels() + c]));
      b.weight += w, sx += w * x, sy += w * y, sxx += w * x * x, sxy += w * x * y, syy += w * y * y;
    }
  b.centroid = {sx / b.weight, sy / b.weight};
  b.cxx = sxx / b.weight - b.centroid.x * b.centroid.x;
  b.cxy = sxy / b.weight - b.centroid.x * b.centroid.y;
  b.cyy = syy / b.weight - b.centroid.y * b.centroid.y;
  return b;
}

cv::Point2d px_of(const CameraModel& cam, double x, double y, double z) {
  cv::Point2d p;
  EXPECT_TRUE(cam.project({x, y, z}, &p));
  return p;
}

TEST_F(SimCameraTest, DefaultFilesAreTheCodeDefaultsAndSeeTheWholeField) {
  for (const auto& [file, code] : {std::pair{"sim_below.yaml", SimCameraConfig::below()},
                                   std::pair{"sim_above.yaml", SimCameraConfig::above()}}) {
    SCOPED_TRACE(file);
    const SimCameraConfig c = load_sim_camera_config((kCameraDir / file).string());
    EXPECT_EQ(c.mount, code.mount);
    EXPECT_EQ(c.colour, code.colour);
    EXPECT_EQ(c.width, code.width);
    EXPECT_EQ(c.height, code.height);
    EXPECT_EQ(c.position_m, code.position_m);
    EXPECT_EQ(c.distortion, code.distortion);
    EXPECT_EQ(c.ball, code.ball);
    EXPECT_EQ(c.team, code.team);
    EXPECT_DOUBLE_EQ(c.horizontal_fov_rad, code.horizontal_fov_rad);
    EXPECT_DOUBLE_EQ(c.glass_fade_m, code.glass_fade_m);
    const CameraModel cam = c.camera_model();
    // Every corner of the field is in the image, 10 px inside; the goal pockets' too, inside.
    const double hl = model.half_length_m, hw = model.half_width_m;
    const double pocket = hl + model.goal_depth_m, gw = model.goal_half_width_m;
    for (const auto& [x, y, margin] : std::vector<std::array<double, 3>>{
             {hl, hw, 10}, {hl, -hw, 10}, {pocket, gw, 0}, {pocket, -gw, 0}})
      for (const double sx : {-1.0, 1.0}) {
        const cv::Point2d p = px_of(cam, sx * x, y, 0);
        EXPECT_GT(p.x, margin);
        EXPECT_LT(p.x, c.width - 1 - margin);
        EXPECT_GT(p.y, margin);
        EXPECT_LT(p.y, c.height - 1 - margin);
      }
    // A true perspective view: the optical axis is tilted off the vertical by 2 degrees or more.
    const double tilt = std::acos(std::abs(cam.rotation().row(2).z()));
    EXPECT_GT(tilt, 2 * M_PI / 180);
  }
  EXPECT_EQ(SimCameraConfig::below().width, 640);
  EXPECT_EQ(SimCameraConfig::below().height, 480);
  EXPECT_DOUBLE_EQ(SimCameraConfig::below().fps, 200);
  EXPECT_EQ(SimCameraConfig::above().width, 1280);
  EXPECT_EQ(SimCameraConfig::above().height, 720);
}

TEST_F(SimCameraTest, ConfigRefusesMalformedFilesNamingTheKeyPath) {
  const auto error = [](const std::string& body) -> std::string {
    try {
      parse_sim_camera_config(
          config::Node::load_string("sim_camera:\n" + body, "bad.yaml").child("sim_camera"));
    } catch (const config::ConfigError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  EXPECT_EQ(error("  width: -5\n"), "bad.yaml: sim_camera.width: must be in [16, 8192], got -5");
  EXPECT_EQ(error("  widht: 640\n"),
            "bad.yaml: sim_camera.widht: unknown key (did you mean 'width'?)");
  EXPECT_EQ(error("  distortion: [0.1, 0]\n"),
            "bad.yaml: sim_camera.distortion: must have 5 numbers, got 2");
  EXPECT_EQ(error("  mount: sideways\n").rfind("bad.yaml: sim_camera.mount: ", 0), 0u);
  EXPECT_EQ(error("  exposure_s: 0.01\n"),
            "bad.yaml: sim_camera.exposure_s: must be <= 0.005, got 0.01");
  EXPECT_EQ(error("  colours:\n    ball: [255, 255, 255]\n"),
            "bad.yaml: sim_camera.colours.ball: must be one grey level (a number) for a grey "
            "camera, got a list");
  EXPECT_EQ(error("  mount: above\n  colours:\n    home: [300, 0, 0]\n"),
            "bad.yaml: sim_camera.colours.home[0]: must be in [0, 255], got 300");
  EXPECT_EQ(error("  position_m: [0, 0, 0.7]\n"),
            "bad.yaml: sim_camera.position_m: a camera mounted below must be below the field "
            "(z < 0), got z = 0.7");
  EXPECT_EQ(error("  image_up: [0, 0, 0]\n"),
            "bad.yaml: sim_camera.image_up: must not be zero or parallel to the optical axis "
            "(target_m - position_m)");
  EXPECT_EQ(error("  lighting:\n    spot_radius: 0.3\n"),
            "bad.yaml: sim_camera.lighting.spot_radius: unknown key (did you mean "
            "'spot_radius_m'?)");
  EXPECT_EQ(error("  horizontal_fov_rad: 1.2\n  fx_px: 400\n"),
            "bad.yaml: sim_camera.fx_px: give horizontal_fov_rad or fx_px (and fy_px), not both");
  // A well-formed file is read over the defaults of its mount.
  const SimCameraConfig c = parse_sim_camera_config(
      config::Node::load_string("sim_camera:\n  mount: above\n  fx_px: 900\n  seed: 5\n", "ok.yaml")
          .child("sim_camera"));
  EXPECT_EQ(c.colour, SimCameraConfig::ColourMode::Bgr);
  EXPECT_EQ(c.width, 1280);
  EXPECT_DOUBLE_EQ(c.intrinsics().fx, 900);
  EXPECT_DOUBLE_EQ(c.intrinsics().fy, 900);
  EXPECT_EQ(c.seed, 5u);
}

TEST_F(SimCameraTest, BallBlobCentroidIsAtTheProjectedCentre) {
  // Between the rods and off the markings, so the background under the ball is flat.
  const Spots spots{{0.15, 0.05}, {-0.30, 0.20}, {0.45, -0.24}, {-0.45, -0.05}, {0.30, 0.26}};
  for (const SimCameraConfig& base : {SimCameraConfig::below(), SimCameraConfig::above()}) {
    SimCamera cam(quiet(base), model);
    cv::Mat img, bg;
    state.ball.in_play = false;
    cam.render(state, bg);
    for (const auto& [x, y] : spots) {
      SCOPED_TRACE(std::to_string(x) + ", " + std::to_string(y));
      sim2d::place_ball(state, x, y);
      const SimCamera::Truth t = cam.truth(state);
      ASSERT_TRUE(t.visible);
      ASSERT_GT(t.visible_fraction, 0.999);  // nothing in front of it
      const cv::Point2d expected = px_of(cam.camera(), x, y, model.ball_radius_m);
      EXPECT_NEAR(t.ball_px.x, expected.x, 1e-9);
      EXPECT_NEAR(t.ball_px.y, expected.y, 1e-9);
      cam.render(state, img);
      const Blob b = measure_blob(img, bg, expected, 30);
      EXPECT_NEAR(b.centroid.x, expected.x, 0.3);
      EXPECT_NEAR(b.centroid.y, expected.y, 0.3);
    }
  }
}

TEST_F(SimCameraTest, MotionBlurStreakIsSpeedTimesExposure) {
  for (SimCameraConfig c : {SimCameraConfig::below(), SimCameraConfig::above()}) {
    c.exposure_s = 0.004;
    SimCamera cam(quiet(c), model);
    cv::Mat bg;
    state.ball.in_play = false;
    cam.render(state, bg);
    const double r = model.ball_radius_m;
    for (const auto& [vx, vy] : Spots{{3.0, 0.0}, {2.0, 2.0}, {-1.0, 2.5}}) {
      SCOPED_TRACE(std::to_string(vx) + ", " + std::to_string(vy));
      const double x1 = 0.15 + 0.5 * vx * c.exposure_s, y1 = 0.0 + 0.5 * vy * c.exposure_s;
      const cv::Point2d start =
          px_of(cam.camera(), x1 - vx * c.exposure_s, y1 - vy * c.exposure_s, r);
      const cv::Point2d end = px_of(cam.camera(), x1, y1, r);
      const double streak = cv::norm(end - start);
      const cv::Point2d dir = (end - start) / streak;
      cv::Mat img;
      sim2d::place_ball(state, 0.15, 0.0);  // at rest, at mid-exposure
      cam.render(state, img);
      const Blob still = measure_blob(img, bg, 0.5 * (start + end), 40);
      sim2d::place_ball(state, x1, y1, vx, vy);
      cam.render(state, img);
      const Blob moving = measure_blob(img, bg, 0.5 * (start + end), 40);
      // A uniform sweep of length L adds L^2 / 12 to the variance along it, nothing across.
      const double measured = std::sqrt(12 * (moving.var_along(dir) - still.var_along(dir)));
      EXPECT_NEAR(measured, streak, 0.15 * streak);
      const cv::Point2d across(-dir.y, dir.x);
      EXPECT_NEAR(moving.var_along(across), still.var_along(across),
                  0.05 * still.var_along(across));
      // The streak's centre is the mid-exposure position.
      EXPECT_NEAR(cv::norm(moving.centroid - still.centroid), 0, 0.3);
      EXPECT_GT(streak, 5);  // the test measures a real streak
    }
  }
}

TEST_F(SimCameraTest, NoiseSigmaInAFlatPatchMatchesTheConfig) {
  for (SimCameraConfig c : {SimCameraConfig::below(), SimCameraConfig::above()}) {
    c.noise_sigma = 3.0;
    c.noise_bank_frames = 2;
    SimCamera cam(c, model);
    const cv::Mat bg = cam.background();
    // A patch of bare field between two rods, away from every marking and figure.
    const cv::Point2d a = px_of(cam.camera(), 0.115, -0.10, 0),
                      b = px_of(cam.camera(), 0.185, 0.10, 0);
    const cv::Rect patch(cv::Point(int(std::min(a.x, b.x)) + 3, int(std::min(a.y, b.y)) + 3),
                         cv::Point(int(std::max(a.x, b.x)) - 3, int(std::max(a.y, b.y)) - 3));
    ASSERT_GT(patch.area(), 400);
    cv::Mat first, second;
    state.time_s = 1.0;
    cam.render(state, first);
    state.time_s += 1 / c.fps;
    cam.render(state, second);
    double s = 0, ss = 0, cross = 0;
    int n = 0;
    for (int y = patch.y; y < patch.br().y; ++y)
      for (int x = patch.x * bg.channels(); x < patch.br().x * bg.channels(); ++x) {
        const double d1 = double(first.ptr<uint8_t>(y)[x]) - bg.ptr<uint8_t>(y)[x];
        const double d2 = double(second.ptr<uint8_t>(y)[x]) - bg.ptr<uint8_t>(y)[x];
        s += d1, ss += d1 * d1, cross += d1 * d2, ++n;
      }
    const double mean = s / n, sigma = std::sqrt(ss / n - mean * mean);
    EXPECT_NEAR(sigma, c.noise_sigma, 0.10 * c.noise_sigma);
    EXPECT_NEAR(mean, 0, 0.1);
    // Consecutive frames draw independent noise.
    EXPECT_LT(std::abs(cross / n) / (sigma * sigma), 0.1);
  }
}

TEST_F(SimCameraTest, FigureAboveTheBallHidesItFromAbove) {
  // The home midfield rod raised horizontal (foot toward +x) over a ball that rolled under it:
  // from above, its rod and its middle figure's foot lie across the ball.
  const int rod = sim2d::rod_index("home.midfield");
  const double x = model.rods[rod].x_m + 0.010, y = 0;
  SimCameraConfig c = quiet(SimCameraConfig::above());
  // The reference sees the same ball unhidden: a hair-thin rod, figures moved aside.
  SimCameraConfig thin_rod = c;
  thin_rod.rod_diameter_m = 1e-4;
  SimCamera cam(c, model), reference(thin_rod, model);

  const auto ball_pixels = [&](SimCamera& camera, double lateral) {
    sim2d::place_rod(model, state, rod, lateral, M_PI / 2);
    cv::Mat with, without;
    sim2d::place_ball(state, x, y);
    camera.render(state, with);
    state.ball.in_play = false;
    camera.render(state, without);
    sim2d::place_ball(state, x, y);
    int n = 0;
    for (int v = 0; v < with.rows; ++v)
      for (int u = 0; u < with.cols; ++u) n += diff(with, without, u, v) > 100;
    return n;
  };
  const int seen_whole = ball_pixels(reference, 0.06);
  const SimCamera::Truth free = reference.truth(state);
  EXPECT_TRUE(free.visible);
  EXPECT_GT(free.visible_fraction, 0.99);
  const int seen_hidden = ball_pixels(cam, 0.0);
  const SimCamera::Truth hidden = cam.truth(state);
  EXPECT_FALSE(hidden.visible);
  EXPECT_LT(hidden.visible_fraction, 0.35);
  ASSERT_GT(seen_whole, 500);
  // The truth agrees with what the image shows.
  EXPECT_NEAR(double(seen_hidden) / seen_whole, hidden.visible_fraction, 0.08);

  // From below the same raised figure is far above the glass: the ball shows whole.
  SimCamera under(quiet(SimCameraConfig::below()), model);
  sim2d::place_rod(model, state, rod, 0.0, M_PI / 2);
  EXPECT_TRUE(under.truth(state).visible);
  EXPECT_GT(under.truth(state).visible_fraction, 0.99);
}

TEST_F(SimCameraTest, GlassShowsFeetByTheirHeightFromBelow) {
  SimCameraConfig c = quiet(SimCameraConfig::below());
  SimCamera cam(c, model);
  const cv::Mat bg = cam.background();
  const int rod = sim2d::rod_index("home.attack");
  const int figure = model.rods[rod].first_figure + 1;  // the middle one, at y = 0
  const double field = c.field[0], foot = c.team[0][0];
  // Around the toe: contrast (0 = the field, 1 = the foot's own grey) and edge sharpness (the
  // steepest step between neighbouring pixels over the depth of the dip).
  struct Look {
    double contrast = 0, sharpness = 0;
  };
  const auto look = [&](double angle) {
    sim2d::place_rod(model, state, rod, 0.0, angle);
    cv::Mat img;
    cam.render(state, img);
    const double toe_x = model.rods[rod].x_m + model.foot_length_m * std::sin(angle);
    const cv::Point2d p = px_of(cam.camera(), toe_x, sim2d::figure_y(model, state, figure), 0);
    Look l;
    double depth = 0, step = 0;
    for (int v = int(p.y) - 15; v <= int(p.y) + 15; ++v)
      for (int u = int(p.x) - 15; u <= int(p.x) + 15; ++u) {
        const double b = bg.at<uint8_t>(v, u), dip = b - img.at<uint8_t>(v, u);
        // The background here is the field lit by gain b / field; the foot gets the same light.
        l.contrast = std::max(l.contrast, dip / (b * (1 - foot / field)));
        depth = std::max(depth, dip);
        step = std::max(step, std::abs(double(img.at<uint8_t>(v, u + 1)) - img.at<uint8_t>(v, u)));
        step = std::max(step, std::abs(double(img.at<uint8_t>(v + 1, u)) - img.at<uint8_t>(v, u)));
      }
    l.sharpness = depth > 0 ? step / depth : 0;
    return l;
  };
  const double toe_height = model.axis_height_m - model.foot_length_m;  // 4 mm
  const Look hanging = look(0.0);
  // The toe 4 mm above the glass keeps at least exp(-h / fade) of its contrast, and is sharp.
  EXPECT_GT(hanging.contrast, std::exp(-toe_height / c.glass_fade_m) - 0.03);
  EXPECT_LE(hanging.contrast, 1.02);
  EXPECT_GT(hanging.sharpness, 0.5);
  // Tilted, the toe is 26 mm up: fainter and softer.
  const double tilt = 0.8;
  const double tilted_height = model.axis_height_m - model.foot_length_m * std::cos(tilt);
  const Look tilted = look(tilt);
  EXPECT_GT(tilted.contrast, std::exp(-tilted_height / c.glass_fade_m) - 0.03);
  EXPECT_LT(tilted.contrast, 0.6 * hanging.contrast);
  EXPECT_LT(tilted.sharpness, 0.6 * hanging.sharpness);
  // Swung up horizontal, the foot is at the rod's height: nothing of it shows.
  const Look raised = look(M_PI / 2);
  EXPECT_LT(raised.contrast, 0.03);
}

TEST_F(SimCameraTest, VignettingAndLightingHaveTheConfiguredGain) {
  SimCameraConfig c = quiet(SimCameraConfig::below());
  for (Colour* col : {&c.field, &c.marking, &c.goal_area, &c.outside, &c.pocket, &c.rod})
    *col = {200, 200, 200};
  c.light_gradient_per_m = {0, 0};
  c.light_spot_gain = 0;
  c.vignetting = 0.3;
  const cv::Mat bg = SimCamera(c, model).background();
  const double centre = bg.at<uint8_t>(239, 319) + bg.at<uint8_t>(240, 320);  // around (cx, cy)
  for (const cv::Point corner :
       {cv::Point(0, 0), cv::Point(639, 0), cv::Point(0, 479), cv::Point(639, 479)})
    EXPECT_NEAR(2 * bg.at<uint8_t>(corner) / centre, 1 - c.vignetting, 0.01);
  // Half way to the corner: 1 - v / 4.
  EXPECT_NEAR(2 * bg.at<uint8_t>(120, 160) / centre, 1 - c.vignetting / 4, 0.01);

  // A lighting gradient of 0.2 per metre along x: +-0.3 m gives 1.06 against 0.94.
  c.vignetting = 0;
  c.light_gradient_per_m = {0.2, 0};
  SimCamera lit(c, model);
  const cv::Mat lbg = lit.background();
  const cv::Point2d east = px_of(lit.camera(), 0.3, 0.1, 0),
                    west = px_of(lit.camera(), -0.3, 0.1, 0);
  const double ratio = double(lbg.at<uint8_t>(cv::Point(east))) / lbg.at<uint8_t>(cv::Point(west));
  EXPECT_NEAR(ratio, 1.06 / 0.94, 0.015);
}

TEST_F(SimCameraTest, FramesAreDeterministicForASeed) {
  SimCameraConfig c = SimCameraConfig::below();
  c.noise_bank_frames = 3;
  c.seed = 7;
  SimCamera a(c, model), b(c, model);
  c.seed = 8;
  SimCamera other(c, model);
  cv::Mat fa, fb, fo, again;
  sim2d::place_ball(state, 0.1, 0.1, 2.0, -1.0);
  for (int k = 1; k <= 3; ++k) {
    state.time_s = k * 0.005;
    state.ball.x_m += 0.01;
    a.render(state, fa);
    b.render(state, fb);
    other.render(state, fo);
    EXPECT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0) << "frame " << k;
    EXPECT_GT(cv::norm(fa, fo, cv::NORM_L1), 0) << "frame " << k;
    a.render(state, again);  // the same state is the same frame
    EXPECT_EQ(cv::norm(fa, again, cv::NORM_INF), 0) << "frame " << k;
  }
}

TEST_F(SimCameraTest, TruthAndFrameInfo) {
  SimCamera cam(quiet(SimCameraConfig::below()), model);
  // Out of play (in a goal pocket): not visible, though it still has a pixel.
  sim2d::place_ball(state, 0.65, 0.0);
  state.ball.in_play = false;
  EXPECT_FALSE(cam.truth(state).visible);
  EXPECT_EQ(cam.truth(state).visible_fraction, 0);
  // Beyond the image: not visible.
  sim2d::place_ball(state, 3.0, 0.0);
  EXPECT_FALSE(cam.truth(state).visible);
  state.time_s = 2.5;
  const SimCamera::FrameInfo info = cam.frame_info(state);
  EXPECT_EQ(info.index, 500);
  EXPECT_DOUBLE_EQ(info.capture_time_s, 2.5);
  EXPECT_DOUBLE_EQ(info.exposure_s, cam.config().exposure_s);
  EXPECT_DOUBLE_EQ(info.delivery_time_s, 2.5 + cam.config().latency_s);
  cv::Mat img;
  cam.render(state, img);
  EXPECT_EQ(img.type(), CV_8UC1);
  EXPECT_EQ(img.size(), cv::Size(640, 480));
}

}  // namespace
}  // namespace foos::vision

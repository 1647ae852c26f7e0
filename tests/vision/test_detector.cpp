// The ball detector on synthetic frames: a textured, shaded background of the empty table with
// Gaussian noise (fixed seeds) and an anti-aliased ball drawn at a known sub-pixel centre. It
// finds that centre to a tenth of a pixel, refuses blobs of the wrong size or shape, finds the
// same centre in a window as in the whole frame, ignores dark figures' feet, finds an orange
// ball in a colour frame with a same-coloured figure masked by its team colour, and reads its
// config strictly.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "foos/config/yaml_config.h"
#include "foos/vision/detector.h"

namespace foos::vision {
namespace {

constexpr int kWidth = 640, kHeight = 480;
constexpr int kShift = 8;              // cv::circle's fractional bits: centres to 1/256 px
constexpr double kBallRadiusPx = 8.5;  // a 35 mm ball seen by a 640 px camera across the field

// The empty table: a shaded field with a fixed texture (seed 1); no noise. A fresh copy each
// call.
cv::Mat table_background() {
  static const cv::Mat bg = [] {
    cv::Mat out(kHeight, kWidth, CV_8UC1);
    cv::Mat texture(kHeight, kWidth, CV_8UC1);
    cv::RNG rng(1);
    rng.fill(texture, cv::RNG::UNIFORM, 0, 24);
    for (int r = 0; r < kHeight; ++r)
      for (int c = 0; c < kWidth; ++c)
        out.at<uchar>(r, c) = cv::saturate_cast<uchar>(
            50 + 0.06 * c + 0.04 * r + 12 * std::sin(c / 23.0) + texture.at<uchar>(r, c));
    return out;
  }();
  return bg.clone();
}

// Adds zero-mean Gaussian noise of `sigma` grey levels, seeded.
cv::Mat with_noise(const cv::Mat& image, double sigma, uint64_t seed) {
  cv::Mat noise(image.size(), CV_MAKETYPE(CV_16S, image.channels()));
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0, sigma);
  cv::Mat out;
  cv::add(image, noise, out, cv::noArray(), image.depth());
  return out;
}

cv::Point fixed_point(const cv::Point2d& p) {
  return {static_cast<int>(std::lround(p.x * (1 << kShift))),
          static_cast<int>(std::lround(p.y * (1 << kShift)))};
}

void draw_disc(cv::Mat& image, const cv::Point2d& centre, double radius_px,
               const cv::Scalar& colour) {
  cv::circle(image, fixed_point(centre), static_cast<int>(std::lround(radius_px * (1 << kShift))),
             colour, cv::FILLED, cv::LINE_AA, kShift);
}

// The centre as cv::circle drew it (rounded to its fixed point grid).
cv::Point2d drawn(const cv::Point2d& centre) {
  const cv::Point f = fixed_point(centre);
  return {f.x / double(1 << kShift), f.y / double(1 << kShift)};
}

BallDetector brightness_detector(int background_frames) {
  DetectorConfig c;
  c.ball_radius_px = kBallRadiusPx;
  BallDetector d(c);
  const cv::Mat bg = table_background();
  for (int i = 0; i < background_frames; ++i) d.learn_background(with_noise(bg, 2.0, 100 + i));
  return d;
}

TEST(Detector, FindsABrightDiscCentreToATenthOfAPixel) {
  BallDetector detector = brightness_detector(8);
  const cv::Mat bg = table_background();
  cv::RNG rng(7);
  double worst = 0;
  for (int i = 0; i < 40; ++i) {
    const cv::Point2d centre(rng.uniform(40.0, kWidth - 40.0), rng.uniform(40.0, kHeight - 40.0));
    cv::Mat frame = bg.clone();
    draw_disc(frame, centre, kBallRadiusPx, cv::Scalar(230));
    // A dark foot right next to the ball: darker than the field, so never part of it.
    cv::rectangle(frame,
                  cv::Rect(static_cast<int>(centre.x) + 12, static_cast<int>(centre.y) - 6, 7, 12),
                  cv::Scalar(10), cv::FILLED);
    frame = with_noise(frame, 2.0, 1000 + i);
    const Detection d = detector.detect(frame);
    ASSERT_TRUE(d.found) << "at " << centre;
    EXPECT_EQ(d.blobs, 1);
    worst = std::max(worst, cv::norm(d.pixel - drawn(centre)));
    // cv::circle's anti-aliased disc comes out about half a pixel wider than asked (the exact
    // disc of the next test is sized to 0.1 px).
    EXPECT_NEAR(d.radius_px, kBallRadiusPx + 0.5, 0.3);
  }
  // The centroid of each pixel's coverage is exact for an exactly rendered disc (next test).
  // What is left here: cv::circle's anti-aliased edge is a ramp, not the covered fraction
  // (0.04 px worst without noise), and noise of 2 grey levels in frame and background adds
  // ~0.01 px. Measured worst: 0.03 px over 40 centres.
  EXPECT_LT(worst, 0.1);
}

// An exactly rendered disc: each pixel's grey is the background blended by the fraction the
// disc covers (16 x 16 samples per pixel).
void draw_exact_disc(cv::Mat& image, const cv::Point2d& centre, double radius_px, double grey) {
  constexpr int kSamples = 16;
  const int x0 = static_cast<int>(centre.x - radius_px) - 1;
  const int y0 = static_cast<int>(centre.y - radius_px) - 1;
  const int size = static_cast<int>(2 * radius_px) + 4;
  for (int r = y0; r < y0 + size; ++r)
    for (int c = x0; c < x0 + size; ++c) {
      int inside = 0;
      for (int i = 0; i < kSamples; ++i)
        for (int j = 0; j < kSamples; ++j) {
          // Pixel (c, r) covers [c - 0.5, c + 0.5] x [r - 0.5, r + 0.5].
          const double x = c - 0.5 + (j + 0.5) / kSamples, y = r - 0.5 + (i + 0.5) / kSamples;
          inside += std::hypot(x - centre.x, y - centre.y) < radius_px;
        }
      const double a = inside / double(kSamples * kSamples);
      uchar& p = image.at<uchar>(r, c);
      p = cv::saturate_cast<uchar>((1 - a) * p + a * grey);
    }
}

TEST(Detector, FindsAnExactlyRenderedDiscCentreToThreeHundredthsOfAPixel) {
  BallDetector detector = brightness_detector(8);
  const cv::Mat bg = table_background();
  cv::RNG rng(8);
  double worst = 0;
  for (int i = 0; i < 20; ++i) {
    const cv::Point2d centre(rng.uniform(40.0, kWidth - 40.0), rng.uniform(40.0, kHeight - 40.0));
    cv::Mat frame = bg.clone();
    draw_exact_disc(frame, centre, kBallRadiusPx, 230);
    const Detection d = detector.detect(with_noise(frame, 2.0, 2000 + i));
    ASSERT_TRUE(d.found);
    worst = std::max(worst, cv::norm(d.pixel - centre));
    EXPECT_NEAR(d.radius_px, kBallRadiusPx, 0.1);
  }
  // Left: grey-level rounding, and noise (2 grey levels on a contrast of 90-180 over ~230
  // pixels: ~0.01 px). Measured worst: 0.014 px over 20 centres.
  EXPECT_LT(worst, 0.03);
}

TEST(Detector, RejectsBlobsTooLargeOrTooSmallForTheBall) {
  BallDetector detector = brightness_detector(4);
  // radius 8.5 px: areas from a quarter of the disc (57 px) to 1.6 radii (581 px).
  EXPECT_NEAR(detector.min_area_px(), 0.25 * M_PI * kBallRadiusPx * kBallRadiusPx, 1e-9);
  EXPECT_NEAR(detector.max_area_px(), 2.56 * M_PI * kBallRadiusPx * kBallRadiusPx, 1e-9);
  const cv::Mat bg = table_background();

  cv::Mat big = bg.clone();
  draw_disc(big, {200.3, 200.6}, 20.0, cv::Scalar(230));  // 1257 px: a hand, a reflection
  Detection d = detector.detect(with_noise(big, 2.0, 11));
  EXPECT_FALSE(d.found);
  EXPECT_EQ(d.blobs, 1);

  cv::Mat small = bg.clone();
  draw_disc(small, {300.4, 120.2}, 3.0, cv::Scalar(230));  // 28 px: a speck of dust
  d = detector.detect(with_noise(small, 2.0, 12));
  EXPECT_FALSE(d.found);
  EXPECT_EQ(d.blobs, 1);

  // A ball-sized area in a long bar (a figure's lit edge): the aspect bound refuses it.
  cv::Mat bar = bg.clone();
  cv::rectangle(bar, cv::Rect(400, 300, 45, 5), cv::Scalar(230), cv::FILLED);
  d = detector.detect(with_noise(bar, 2.0, 13));
  EXPECT_FALSE(d.found);
  EXPECT_EQ(d.blobs, 1);

  // All three and a real ball: the ball is the one found.
  cv::Mat all = big.clone();
  draw_disc(all, {300.4, 120.2}, 3.0, cv::Scalar(230));
  cv::rectangle(all, cv::Rect(400, 300, 45, 5), cv::Scalar(230), cv::FILLED);
  draw_disc(all, {500.25, 380.75}, kBallRadiusPx, cv::Scalar(230));
  d = detector.detect(with_noise(all, 2.0, 14));
  ASSERT_TRUE(d.found);
  EXPECT_EQ(d.blobs, 4);
  EXPECT_LT(cv::norm(d.pixel - cv::Point2d(500.25, 380.75)), 0.1);
}

TEST(Detector, WindowDetectionEqualsWholeFrameDetection) {
  BallDetector detector = brightness_detector(4);
  cv::Mat frame = table_background();
  const cv::Point2d centre(321.37, 243.81);
  draw_disc(frame, centre, kBallRadiusPx, cv::Scalar(220));
  // A second ball-like blob far away: the window must not see it.
  draw_disc(frame, {60.5, 60.5}, kBallRadiusPx, cv::Scalar(250));
  frame = with_noise(frame, 2.0, 21);

  const Detection full = detector.detect(frame);
  ASSERT_TRUE(full.found);
  EXPECT_EQ(full.blobs, 2);
  const Detection window = detector.detect_around(frame, {318.0, 247.0});
  ASSERT_TRUE(window.found);
  EXPECT_EQ(window.blobs, 1);
  EXPECT_LT(cv::norm(window.pixel - drawn(centre)), 0.1);
  // Same pixels, same sums: equal to rounding (the sums are over window coordinates).
  const Detection full_near = detector.detect(frame, cv::Rect(0, 150, kWidth, 200));
  ASSERT_TRUE(full_near.found);
  EXPECT_NEAR(window.pixel.x, full_near.pixel.x, 1e-9);
  EXPECT_NEAR(window.pixel.y, full_near.pixel.y, 1e-9);
  EXPECT_EQ(window.area_px, full_near.area_px);
  EXPECT_NEAR(window.score, full_near.score, 1e-12);

  // A window clipped by the image border still works; one off the image finds nothing.
  cv::Mat corner = table_background();
  draw_disc(corner, {12.3, 470.6}, kBallRadiusPx, cv::Scalar(220));
  const Detection clipped = detector.detect_around(corner, {5.0, 478.0});
  EXPECT_TRUE(clipped.found);
  EXPECT_FALSE(detector.detect_around(corner, {-100.0, -100.0}).found);
}

TEST(Detector, WithoutBackgroundUsesAbsoluteBrightness) {
  DetectorConfig c;
  c.ball_radius_px = kBallRadiusPx;
  c.brightness_threshold = 170;  // the field is at most ~140 here
  BallDetector detector(c);
  ASSERT_FALSE(detector.has_background());
  cv::Mat frame = table_background();
  const cv::Point2d centre(150.6, 400.2);
  draw_disc(frame, centre, kBallRadiusPx, cv::Scalar(250));
  const Detection d = detector.detect(with_noise(frame, 2.0, 31));
  ASSERT_TRUE(d.found);
  // Weighted by absolute grey levels over a bright threshold: only the disc's core and the
  // brighter half of its edge count, a little less exact than with a background.
  EXPECT_LT(cv::norm(d.pixel - drawn(centre)), 0.2);
}

// A green field from above, an orange ball and a red-orange figure head of the home team.
struct ColourScene {
  cv::Mat frame;
  cv::Point2d ball{402.35, 211.7}, figure{250.6, 300.15};
};

cv::Scalar bgr_of_hsv(double h, double s, double v) {
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(h, s, v)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b p = bgr.at<cv::Vec3b>(0, 0);
  return {double(p[0]), double(p[1]), double(p[2])};
}

ColourScene colour_scene() {
  ColourScene s;
  cv::Mat field(kHeight, kWidth, CV_8UC3, bgr_of_hsv(60, 160, 120));
  cv::Mat shade(kHeight, kWidth, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(shade, cv::RNG::UNIFORM, 0, 12);
  field += shade;
  s.frame = field;
  draw_disc(s.frame, s.ball, 7.5, bgr_of_hsv(16, 220, 245));  // orange
  // Ball-coloured (hue 7 is in the ball's range) and of exactly the expected size: without the
  // team mask it scores above the ball.
  draw_disc(s.frame, s.figure, kBallRadiusPx, bgr_of_hsv(7, 230, 230));
  s.frame = with_noise(s.frame, 2.0, 41);
  return s;
}

TEST(Detector, ColourModeFindsTheBallWithTheTeamMaskHidingASameColouredFigure) {
  const ColourScene scene = colour_scene();
  DetectorConfig c = DetectorConfig::colour_defaults();
  c.ball_radius_px = kBallRadiusPx;
  c.ball_hsv = {{4, 120, 120}, {25, 255, 255}};

  BallDetector unmasked(c);
  const Detection wrong = unmasked.detect(scene.frame);
  ASSERT_TRUE(wrong.found);
  EXPECT_GE(wrong.blobs, 2);
  EXPECT_LT(cv::norm(wrong.pixel - scene.figure), 0.5);  // the figure: the test is not vacuous

  c.team_hsv = {{{0, 150, 100}, {10, 255, 255}}};  // home: red-orange
  BallDetector masked(c);
  const Detection d = masked.detect(scene.frame);
  ASSERT_TRUE(d.found);
  // A binary mask's centroid: edge pixels count whole or not at all, ~0.1 px for this disc.
  EXPECT_LT(cv::norm(d.pixel - drawn(scene.ball)), 0.25);
  EXPECT_NEAR(d.radius_px, 7.5, 0.7);

  // A window around the ball finds the same centre.
  const Detection near = masked.detect_around(scene.frame, {405, 215});
  ASSERT_TRUE(near.found);
  EXPECT_NEAR(near.pixel.x, d.pixel.x, 1e-9);
  EXPECT_NEAR(near.pixel.y, d.pixel.y, 1e-9);
}

TEST(Detector, ColourModeWithBackgroundIgnoresStaticBallColouredMarks) {
  DetectorConfig c = DetectorConfig::colour_defaults();
  c.ball_radius_px = kBallRadiusPx;
  BallDetector detector(c);
  cv::Mat empty(kHeight, kWidth, CV_8UC3, bgr_of_hsv(60, 160, 120));
  // An orange sticker on the table, ball-sized: part of the background.
  draw_disc(empty, {100.5, 100.5}, kBallRadiusPx, bgr_of_hsv(15, 220, 240));
  for (int i = 0; i < 3; ++i) detector.learn_background(with_noise(empty, 2.0, 50 + i));
  EXPECT_FALSE(detector.detect(with_noise(empty, 2.0, 60)).found);
  cv::Mat frame = empty.clone();
  draw_disc(frame, {500.2, 400.9}, kBallRadiusPx, bgr_of_hsv(15, 220, 240));
  const Detection d = detector.detect(with_noise(frame, 2.0, 61));
  ASSERT_TRUE(d.found);
  EXPECT_LT(cv::norm(d.pixel - drawn({500.2, 400.9})), 0.25);
}

TEST(Detector, RefusesFramesItCannotRead) {
  BallDetector grey = brightness_detector(1);
  EXPECT_THROW(grey.detect(cv::Mat(kHeight, kWidth, CV_32FC1, cv::Scalar(0))),
               std::invalid_argument);
  EXPECT_THROW(grey.detect(cv::Mat(100, 100, CV_8UC1, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(grey.detect(cv::Mat()), std::invalid_argument);
  BallDetector colour(DetectorConfig::colour_defaults());
  EXPECT_THROW(colour.detect(cv::Mat(kHeight, kWidth, CV_8UC1, cv::Scalar(0))),
               std::invalid_argument);
  // A BGR frame in brightness mode is converted to grey.
  cv::Mat frame = table_background();
  draw_disc(frame, {222.2, 111.1}, kBallRadiusPx, cv::Scalar(230));
  cv::Mat bgr;
  cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
  const Detection d = grey.detect(bgr);
  ASSERT_TRUE(d.found);
  EXPECT_LT(cv::norm(d.pixel - drawn({222.2, 111.1})), 0.1);
}

TEST(Detector, ConfigReadsEveryKeyAndRefusesUnknownOnes) {
  const config::Node root = config::Node::load_string(R"(
detector:
  mode: colour
  difference_threshold: 25
  ball_hsv: {low: [170, 100, 150], high: [10, 255, 255]}
  team_hsv:
    - {name: home, low: [100, 80, 80], high: [130, 255, 255]}
  ball_radius_px: 9
  min_circularity: 0.7
  roi_half_size_px: 24
)",
                                                      "det.yaml");
  const DetectorConfig c = load_detector_config(root.child("detector"));
  EXPECT_EQ(c.mode, DetectMode::Colour);
  EXPECT_EQ(c.difference_threshold, 25);
  EXPECT_EQ(c.ball_hsv.low[0], 170);  // wraps through red
  EXPECT_EQ(c.ball_hsv.high[2], 255);
  ASSERT_EQ(c.team_hsv.size(), 1u);
  EXPECT_EQ(c.team_hsv[0].low[0], 100);
  EXPECT_EQ(c.ball_radius_px, 9);
  EXPECT_EQ(c.min_circularity, 0.7);
  EXPECT_EQ(c.roi_half_size_px, 24);

  // Without a mode the base's stays, with its values; naming another mode starts from that
  // mode's defaults.
  DetectorConfig base = DetectorConfig::colour_defaults();
  base.min_circularity = 0.8;
  const config::Node partial = config::Node::load_string("detector: {max_aspect: 3}", "det.yaml");
  const DetectorConfig kept = load_detector_config(partial.child("detector"), base);
  EXPECT_EQ(kept.mode, DetectMode::Colour);
  EXPECT_EQ(kept.min_circularity, 0.8);
  EXPECT_EQ(kept.max_aspect, 3);
  const config::Node other = config::Node::load_string("detector: {mode: brightness}", "d.yaml");
  const DetectorConfig switched = load_detector_config(other.child("detector"), base);
  EXPECT_EQ(switched.mode, DetectMode::Brightness);
  EXPECT_EQ(switched.min_circularity, DetectorConfig{}.min_circularity);

  auto error_of = [](const std::string& text) -> std::string {
    try {
      const config::Node r = config::Node::load_string(text, "det.yaml");
      load_detector_config(r.child("detector"));
    } catch (const config::ConfigError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of("detector: {treshold: 3}").find("det.yaml: detector.treshold"),
            std::string::npos);
  EXPECT_NE(error_of("detector: {mode: sonar}").find("detector.mode"), std::string::npos);
  EXPECT_NE(error_of("detector: {ball_hsv: {low: [1, 2]}}").find("detector.ball_hsv.low"),
            std::string::npos);
  EXPECT_NE(error_of("detector: {ball_hsv: {low: [200, 2, 3]}}").find("hue"), std::string::npos);
  EXPECT_NE(error_of("detector: {min_area_px: 50, max_area_px: 10}").find("detector.max_area_px"),
            std::string::npos);
  EXPECT_NE(error_of("detector: {difference_threshold: -1}").find("got -1"), std::string::npos);
}

}  // namespace
}  // namespace foos::vision

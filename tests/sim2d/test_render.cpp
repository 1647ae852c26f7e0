#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>
#include <string>

#include "foos/sim2d/frames.h"
#include "foos/sim2d/render.h"

namespace foos::sim2d {
namespace {

class RenderTest : public ::testing::Test {
 protected:
  TableModel model = build_model(TableConfig::defaults());
  TableState state = initial_state(model);
  // Without the text band the field sits in the middle of the image, so a table point's pixel
  // follows from the image size alone.
  RenderOptions no_text{.show_text = false};

  cv::Vec3b pixel(const cv::Mat& image, double x_m, double y_m) const {
    const double ppm = no_text.pixels_per_metre;
    const int col = static_cast<int>(std::lround(image.cols / 2.0 + x_m * ppm));
    const int row = static_cast<int>(std::lround(image.rows / 2.0 - y_m * ppm));
    return image.at<cv::Vec3b>(row, col);
  }
  std::string temp_path(const std::string& name) const {
    return (std::filesystem::path(::testing::TempDir()) / name).string();
  }
};

// BGR classification, loose enough not to pin the exact palette.
bool is_green(cv::Vec3b c) {
  return c[1] > c[0] + 40 && c[1] > c[2] + 40;
}
bool is_ball(cv::Vec3b c) {
  return c[1] > 180 && c[2] > 180;
}  // white or yellow
bool is_red(cv::Vec3b c) {
  return c[2] > c[0] + 60 && c[2] > c[1] + 60;
}

TEST_F(RenderTest, ImageHasRenderSize) {
  place_ball(state, 0.3, -0.1);
  for (const RenderOptions& options :
       {RenderOptions{}, no_text, RenderOptions{.pixels_per_metre = 333}}) {
    cv::Mat image;
    render(model, state, image, options);
    EXPECT_EQ(image.size(), render_size(model, options));
    EXPECT_EQ(image.type(), CV_8UC3);
  }
  // Room for both pockets beside the field.
  EXPECT_GE(render_size(model).width, (2 * model.half_length_m + 2 * model.goal_depth_m) * 800);
}

TEST_F(RenderTest, BallAndFieldColours) {
  place_ball(state, 0.3, -0.1);
  cv::Mat image;
  render(model, state, image, no_text);
  EXPECT_TRUE(is_ball(pixel(image, 0.3, -0.1))) << pixel(image, 0.3, -0.1);
  // Between the centre line and the midfield rod, clear of the centre circle and the figures.
  EXPECT_TRUE(is_green(pixel(image, 0.035, 0.18))) << pixel(image, 0.035, 0.18);

  state.ball.in_play = false;  // dropped into a goal: not drawn
  render(model, state, image, no_text);
  EXPECT_TRUE(is_green(pixel(image, 0.3, -0.1)));
}

TEST_F(RenderTest, FootProjectionFollowsTheAngle) {
  const int rod = rod_of(0, Role::Attack);
  const int figure = model.rods[rod].first_figure + 1;
  const double x = model.rods[rod].x_m, y = figure_y(model, state, figure);
  cv::Mat image;
  for (const double theta : {0.5, -0.5}) {  // tilted, still blocking: a solid home-red foot
    place_rod(model, state, rod, 0.0, theta);
    render(model, state, image, no_text);
    EXPECT_TRUE(is_red(pixel(image, x + std::copysign(0.02, theta), y))) << theta;
    EXPECT_TRUE(is_green(pixel(image, x - std::copysign(0.02, theta), y))) << theta;
  }
}

TEST_F(RenderTest, VideoReadsBack) {
  const std::string path = temp_path("foos_render_test.mp4");
  constexpr int kFrames = 20;
  {
    VideoRecorder video(path, model, 50.0);
    for (int i = 0; i < kFrames; ++i) {
      place_ball(state, -0.4 + 0.04 * i, 0.05);
      state.time_s = i * 0.02;
      video.add(state);
    }
    EXPECT_EQ(video.frames(), kFrames);
    video.close();
    video.close();  // idempotent; the destructor closes once more
  }
  ASSERT_TRUE(std::filesystem::exists(path));
  cv::VideoCapture capture(path);
  ASSERT_TRUE(capture.isOpened());
  int frames = 0;
  for (cv::Mat frame; capture.read(frame); ++frames) EXPECT_EQ(frame.size(), render_size(model));
  EXPECT_EQ(frames, kFrames);
  capture.release();
  std::filesystem::remove(path);
}

TEST_F(RenderTest, UnwritablePathsThrow) {
  const std::string png = "/nonexistent-foos-dir/state.png";
  try {
    write_png(model, state, png);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(png), std::string::npos) << e.what();
  }
  EXPECT_THROW(VideoRecorder("/nonexistent-foos-dir/run.mp4", model), std::runtime_error);

  const std::string ok = temp_path("foos_render_test.png");
  write_png(model, state, ok);
  EXPECT_EQ(cv::imread(ok).size(), render_size(model));
  std::filesystem::remove(ok);
}

}  // namespace
}  // namespace foos::sim2d

// `foos vision calibrate` and `foos vision track` as a user runs them, on the shipped example
// files and on frames of the simulated camera written to disk.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "foos/vision/calibration.h"
#include "shots.h"

namespace foos::vision {
namespace {

const std::string kSource = FOOS_SOURCE_DIR;
const std::string kFoos = std::string(FOOS_BIN_DIR) + "/foos";

struct CliRun {
  int code;
  std::string output;
};
CliRun run(const std::string& args) {
  const std::string cmd = kFoos + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[512];
  while (p && fgets(buf, sizeof buf, p)) out += buf;
  const int status = p ? pclose(p) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string temp_dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "vision-cli-" + std::to_string(getpid()) + name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// The shipped example calibration is the simulated camera's exact one: the same table point
// for every pixel to within 0.1 mm.
TEST(VisionCli, ExampleCalibrationIsTheSimulatedCameraBelow) {
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  const SimCamera camera(load_sim_camera_config(kSource + "/vision/cameras/sim_below.yaml"), model);
  const Calibration exact = Calibration::of(camera.camera(), model.ball_radius_m);
  const Calibration file =
      load_calibration(kSource + "/vision/cameras/example_below.calibration.yaml");
  for (double u = 80; u < 600; u += 60)
    for (double v = 100; v < 400; v += 50) {
      Eigen::Vector2d a, b;
      ASSERT_TRUE(exact.pixel_to_table({u, v}, &a));
      ASSERT_TRUE(file.pixel_to_table({u, v}, &b));
      EXPECT_LT((a - b).norm(), 1e-4) << u << ", " << v;
    }
}

// The plane from the shipped points file (pixels rounded to 0.01 px) and the example's
// intrinsics agrees with the exact calibration to within 0.1 mm over the field.
TEST(VisionCli, CalibrateFitsThePlaneFromAPointsFile) {
  const std::string dir = temp_dir("calibrate");
  const CliRun r = run("vision calibrate --intrinsics " + kSource +
                       "/vision/cameras/example_below.calibration.yaml --points " + kSource +
                       "/vision/cameras/example_below.points.yaml --out " + dir + "/cam.yaml");
  ASSERT_EQ(r.code, 0) << r.output;
  const Calibration fitted = load_calibration(dir + "/cam.yaml");
  const Calibration exact =
      load_calibration(kSource + "/vision/cameras/example_below.calibration.yaml");
  for (double x = -0.55; x <= 0.55; x += 0.11)
    for (double y = -0.3; y <= 0.3; y += 0.1) {
      cv::Point2d px;
      ASSERT_TRUE(exact.table_to_pixel({x, y}, &px));
      Eigen::Vector2d back;
      ASSERT_TRUE(fitted.pixel_to_table(px, &back));
      EXPECT_LT((back - Eigen::Vector2d(x, y)).norm(), 1e-4) << x << ", " << y;
    }
  // A missing points file is refused, naming it, with the bad-input code.
  const CliRun bad = run("vision calibrate --intrinsics " + kSource +
                         "/vision/cameras/example_below.calibration.yaml --points " + dir +
                         "/nope.yaml --out " + dir + "/x.yaml");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("nope.yaml"), std::string::npos) << bad.output;
}

// Frames of the simulated camera saved as PNG files, tracked from the folder: one row per
// frame, the ball found in every one, where the simulator had it.
TEST(VisionCli, TrackWritesARowPerFrameOfAFolder) {
  const std::string dir = temp_dir("track");
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  SimCamera camera(load_sim_camera_config(kSource + "/vision/cameras/sim_below.yaml"), model);
  ASSERT_TRUE(cv::imwrite(dir + "/empty.png", camera.background()));
  std::filesystem::create_directories(dir + "/frames");
  std::vector<testing::Frame> truth;
  testing::film_shot(model, camera, {0.2, -0.1, 1.5, 2.5}, 0.15,
                     [&](const testing::Frame& f, const cv::Mat& image) {
                       char name[64];
                       std::snprintf(name, sizeof name, "/frames/%03zu.png", truth.size());
                       cv::imwrite(dir + name, image);
                       truth.push_back(f);
                     });
  ASSERT_EQ(truth.size(), 30u);
  const CliRun r = run("vision track " + dir + "/frames --camera " + kSource +
                       "/vision/cameras/example_below.calibration.yaml --background " + dir +
                       "/empty.png --fps 200 --csv " + dir + "/track.csv -q");
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(dir + "/track.csv");
  std::string line;
  std::getline(in, line);  // header
  EXPECT_NE(line.find("x_m"), std::string::npos) << line;
  size_t rows = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> v;
    for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::atof(cell.c_str()));
    ASSERT_GE(v.size(), 10u) << line;
    EXPECT_EQ(v[2], 1) << "not detected: " << line;
    // Columns: frame, time, detected, lost, u, v, x, y, vx, vy. Frame k is timed k / 200 s, 5 ms
    // before the film's own time for it; the position is what the frame shows.
    if (rows >= 3) {
      EXPECT_NEAR(v[6], truth[rows].x_m, 0.003) << line;
      EXPECT_NEAR(v[7], truth[rows].y_m, 0.003) << line;
    }
    ++rows;
  }
  EXPECT_EQ(rows, truth.size());
  const CliRun bad = run("vision track " + dir + "/missing --camera " + kSource +
                         "/vision/cameras/example_below.calibration.yaml --csv " + dir + "/x.csv");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("missing"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace foos::vision

// foos-vision as a process: frames in on foos/camera_frame (or from a file), ball estimates
// out on foos/ball; corrupt frames dropped and counted, never a crash; a file source gives the
// same estimates as the DDS source for the same frames, and so does `foos vision track` on a
// folder of them.
#include <foosPubSubTypes.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "../vision/shots.h"
#include "child_process.h"
#include "foos/bus/bus.h"
#include "foos/lockstep/roster.h"

namespace foos {
namespace {

using namespace std::chrono_literals;
using testing::bin;
using testing::ChildProcess;
using testing::eventually;

const std::string kCamera = std::string(FOOS_SOURCE_DIR) + "/vision/cameras/sim_below.yaml";

struct Filmed {
  std::vector<cv::Mat> images;
  std::vector<vision::testing::Frame> truth;
};

// A ball rolling at 1 m/s across the field, 40 frames (0.2 s) of the default camera below.
Filmed film() {
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  vision::SimCamera camera(vision::load_sim_camera_config(kCamera), model);
  Filmed f;
  vision::testing::film_shot(model, camera, {-0.3, 0.05, 1.0, 0.3}, 0.2,
                             [&](const vision::testing::Frame& t, const cv::Mat& image) {
                               f.images.push_back(image.clone());
                               f.truth.push_back(t);
                             });
  return f;
}

msg::CameraFrame frame_msg(const cv::Mat& image, uint64_t index, double capture_s) {
  msg::CameraFrame m;
  m.table_id("t1");
  m.camera_id("test");
  m.frame_index(index);
  m.tick(index + 1);
  m.last_in_tick(true);
  m.capture_time_s(capture_s);
  m.exposure_s(0.002);
  m.width(static_cast<uint16_t>(image.cols));
  m.height(static_cast<uint16_t>(image.rows));
  m.channels(static_cast<uint8_t>(image.channels()));
  m.data().assign(image.data, image.data + image.total() * image.elemSize());
  return m;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class VisionService : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::fresh_test_folder("vision"); }
  std::string dir_;
};

// Frame i is stamped i / 200 s (as the file source stamps frame i at --fps 200), 5 ms before
// the film's own time for it: every time shifts by the same 5 ms, so estimate i is compared
// with the truth of frame i.
TEST_F(VisionService, CorruptFramesAreDroppedAndCountedAndGoodOnesTracked) {
  const Filmed filmed = film();
  ASSERT_EQ(filmed.images.size(), 40u);
  ChildProcess vision(
      {bin("foos-vision"), "--table-id", "t1", "--sim-camera", kCamera, "--csv", dir_ + "/dds.csv"},
      dir_ + "/vision.log");
  bus::Participant p("test");
  bus::Writer<msg::CameraFrame, msg::CameraFramePubSubType> frames(p, bus::kCameraFrameTopic);
  std::mutex mutex;
  std::vector<msg::BallEstimate> balls;
  uint64_t dropped = 0, foreign = 0;
  bus::Reader<msg::BallEstimate, msg::BallEstimatePubSubType> ball_reader(
      p, bus::kBallTopic, [&](msg::BallEstimate&& b) {
        std::lock_guard lock(mutex);
        balls.push_back(b);
      });
  bus::Reader<msg::Diagnostics, msg::DiagnosticsPubSubType> diag_reader(
      p, bus::kDiagnosticsTopic, [&](msg::Diagnostics&& d) {
        std::lock_guard lock(mutex);
        if (d.process() != "foos-vision") return;
        dropped = d.dropped();
        for (const msg::TopicGuard& g : d.guards())
          if (g.topic() == bus::kCameraFrameTopic) foreign = g.foreign();
      });
  ASSERT_TRUE(frames.wait_for_readers(1, 10s)) << vision.output();
  ASSERT_TRUE(ball_reader.wait_for_writers(1, 10s)) << vision.output();

  // Four bad ones and another table's: another size than the calibration's (refused by the
  // service), data cut short, two channels, a capture time that is not a number (refused by
  // its guard on arrival), and a frame of table t9 (foreign: not a fault).
  const cv::Mat& good = filmed.images[0];
  cv::Mat small;
  cv::resize(good, small, {320, 240});
  msg::CameraFrame bad = frame_msg(small, 100, 0.0);
  frames.write(bad);
  bad = frame_msg(good, 101, 0.0);
  bad.data().resize(bad.data().size() / 2);
  frames.write(bad);
  bad = frame_msg(good, 102, 0.0);
  bad.channels(2);
  frames.write(bad);
  bad = frame_msg(good, 103, 0.0);
  bad.table_id("t9");
  frames.write(bad);
  bad = frame_msg(good, 104, std::nan(""));
  frames.write(bad);
  // As in lockstep, each frame once the last one's estimate is out (the topic keeps the last
  // 4 frames: a slow reader loses old ones, as it should with a real camera).
  ASSERT_TRUE(eventually([&] {
    std::lock_guard lock(mutex);
    return dropped == 4 && foreign == 1;
  })) << dropped
      << " dropped, " << foreign << " foreign"
      << "\n"
      << vision.output();
  for (size_t i = 0; i < filmed.images.size(); ++i) {
    frames.write(frame_msg(filmed.images[i], i, i / 200.0));
    ASSERT_TRUE(eventually(
        [&] {
          std::lock_guard lock(mutex);
          return balls.size() == i + 1;
        },
        5s));
  }
  EXPECT_TRUE(eventually(
      [&] {
        std::lock_guard lock(mutex);
        return balls.size() >= filmed.images.size() && dropped == 4;
      },
      10s))
      << balls.size() << " estimates, " << dropped << " dropped\n"
      << vision.output();
  ASSERT_TRUE(vision.running()) << vision.output();
  vision.kill(SIGTERM);
  EXPECT_EQ(vision.wait(), 0) << vision.output();
  EXPECT_NE(vision.output().find("dropped 4 frames"), std::string::npos) << vision.output();

  std::lock_guard lock(mutex);
  ASSERT_EQ(balls.size(), filmed.images.size());
  for (size_t i = 5; i < balls.size(); ++i) {
    const msg::BallEstimate& b = balls[i];
    EXPECT_EQ(b.tick(), i + 1);
    EXPECT_TRUE(b.detected()) << i;
    EXPECT_FALSE(b.lost()) << i;
    // The estimate is for capture + the camera's latency (3 ms): the truth moved on by v dt.
    const vision::testing::Frame& t = filmed.truth[i];
    const double dt = b.estimate_time_s() - b.capture_time_s();
    EXPECT_NEAR(dt, 0.003, 1e-9);
    EXPECT_NEAR(b.x_m(), t.x_m + t.vx_mps * dt, 0.003) << i;
    EXPECT_NEAR(b.y_m(), t.y_m + t.vy_mps * dt, 0.003) << i;
    EXPECT_GT(b.covariance()[0], 0);
  }
}

TEST_F(VisionService, VideoFileSourceGivesTheSameEstimatesAsTheDdsSource) {
  const Filmed filmed = film();
  // The same frames, losslessly, as an image sequence (cv::VideoCapture reads a %04d pattern
  // as a video).
  for (size_t i = 0; i < filmed.images.size(); ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "/frame_%04zu.png", i);
    ASSERT_TRUE(cv::imwrite(dir_ + name, filmed.images[i]));
  }
  {
    ChildProcess from_file(
        {bin("foos-vision"), "--table-id", "t1", "--sim-camera", kCamera, "--source",
         dir_ + "/frame_%04d.png", "--fps", "200", "--exposure-s", "0.002", "--csv",
         dir_ + "/file.csv", "--debug-video", dir_ + "/debug.mp4"},
        dir_ + "/file.log");
    ASSERT_EQ(from_file.wait(30s), 0) << from_file.output();
  }
  // The annotated video has every frame.
  cv::VideoCapture debug(dir_ + "/debug.mp4");
  ASSERT_TRUE(debug.isOpened());
  EXPECT_EQ(debug.get(cv::CAP_PROP_FRAME_COUNT), 40);
  ChildProcess vision(
      {bin("foos-vision"), "--table-id", "t1", "--sim-camera", kCamera, "--csv", dir_ + "/dds.csv"},
      dir_ + "/vision.log");
  bus::Participant p("test");
  bus::Writer<msg::CameraFrame, msg::CameraFramePubSubType> frames(p, bus::kCameraFrameTopic);
  std::atomic<size_t> n{0};
  bus::Reader<msg::BallEstimate, msg::BallEstimatePubSubType> ball_reader(
      p, bus::kBallTopic, [&](msg::BallEstimate&&) { ++n; });
  ASSERT_TRUE(frames.wait_for_readers(1, 10s)) << vision.output();
  ASSERT_TRUE(ball_reader.wait_for_writers(1, 10s)) << vision.output();
  // Our reader has matched the service's writer, which may match our reader a moment later: an
  // estimate written before that reaches nobody, and every frame here must be answered. (The
  // other test waits for the drop count first, which takes longer than this.)
  std::this_thread::sleep_for(500ms);
  for (size_t i = 0; i < filmed.images.size(); ++i) {
    frames.write(frame_msg(filmed.images[i], i, i / 200.0));
    ASSERT_TRUE(eventually([&] { return n.load() == i + 1; }, 5s)) << n.load();
  }
  vision.kill(SIGTERM);
  ASSERT_EQ(vision.wait(), 0) << vision.output();
  const std::string a = read_all(dir_ + "/file.csv"), b = read_all(dir_ + "/dds.csv");
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), 41);  // header + 40 frames
  EXPECT_EQ(a, b);
}

// The check across the two tools: `foos vision track` on a folder of the frames and
// foos-vision fed the same frames on foos/camera_frame write the same CSV rows (one header, one
// loop), but for the last column, the frame's name (the file's, or "frame N").
TEST_F(VisionService, TrackOnAFolderGivesTheSameEstimatesAsTheDdsSource) {
  const Filmed filmed = film();
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  const vision::SimCamera camera(vision::load_sim_camera_config(kCamera), model);
  std::filesystem::create_directories(dir_ + "/frames");
  ASSERT_TRUE(cv::imwrite(dir_ + "/empty.png", camera.background()));
  for (size_t i = 0; i < filmed.images.size(); ++i)  // unpadded: natural order
    ASSERT_TRUE(cv::imwrite(dir_ + "/frames/f" + std::to_string(i) + ".png", filmed.images[i]));
  const std::string calibration =
      std::string(FOOS_SOURCE_DIR) + "/vision/cameras/example_below.calibration.yaml";
  {
    ChildProcess track({bin("foos"), "vision", "track", dir_ + "/frames", "--camera", calibration,
                        "--background", dir_ + "/empty.png", "--fps", "200", "--exposure-s",
                        "0.002", "--csv", dir_ + "/track.csv", "-q"},
                       dir_ + "/track.log");
    ASSERT_EQ(track.wait(30s), 0) << track.output();
  }
  ChildProcess vision({bin("foos-vision"), "--table-id", "t1", "--calibration", calibration,
                       "--background", dir_ + "/empty.png", "--csv", dir_ + "/dds.csv"},
                      dir_ + "/vision.log");
  bus::Participant p("test");
  bus::Writer<msg::CameraFrame, msg::CameraFramePubSubType> frames(p, bus::kCameraFrameTopic);
  // As in lockstep: each frame is its tick's last, and the next goes once its ack is back (on
  // foos/lockstep_ack/sensor, once the service's ack writer has matched this reader).
  std::atomic<uint64_t> acked{0};
  bus::Reader<msg::SimControl, msg::SimControlPubSubType> ack_reader(
      p, bus::kSensorAckTopic, [&](msg::SimControl&& c) {
        if (c.agent_id() != "foos-vision") return;
        if (c.kind() == static_cast<uint8_t>(lockstep::Kind::Ack)) acked = c.tick();
      });
  ASSERT_TRUE(frames.wait_for_readers(1, 10s)) << vision.output();
  ASSERT_TRUE(ack_reader.wait_for_writers(1, 10s)) << vision.output();
  for (size_t i = 0; i < filmed.images.size(); ++i) {
    frames.write(frame_msg(filmed.images[i], i, i / 200.0));
    ASSERT_TRUE(eventually([&] { return acked.load() == i + 1; }, 5s)) << i << vision.output();
  }
  vision.kill(SIGTERM);
  ASSERT_EQ(vision.wait(), 0) << vision.output();
  // Both: header + 40 rows, equal but for the names.
  const auto rows = [](const std::string& file) {
    std::ifstream in(file);
    std::vector<std::string> out;
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
  };
  const std::vector<std::string> a = rows(dir_ + "/track.csv"), b = rows(dir_ + "/dds.csv");
  ASSERT_EQ(a.size(), 41u);
  ASSERT_EQ(b.size(), a.size());
  EXPECT_EQ(a[0], b[0]);
  for (size_t i = 1; i < a.size(); ++i) {
    EXPECT_EQ(a[i].substr(0, a[i].rfind(',')), b[i].substr(0, b[i].rfind(','))) << i;
    EXPECT_EQ(a[i].substr(a[i].rfind(',') + 1), "f" + std::to_string(i - 1) + ".png");
    EXPECT_EQ(b[i].substr(b[i].rfind(',') + 1), "frame " + std::to_string(i - 1));
  }
}

}  // namespace
}  // namespace foos

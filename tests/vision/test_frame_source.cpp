// The frame sources and the tracking loop both tools share: folders in natural order, the
// factory's choice and its refusals, the pushed-frames queue, and the same frames giving the
// same estimates and CSV rows from a folder and from pushed frames.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "foos/vision/frame_source.h"
#include "foos/vision/pipeline.h"
#include "shots.h"

namespace foos::vision {
namespace {

namespace fs = std::filesystem;

std::string temp_dir(const std::string& name) {
  const std::string d =
      ::testing::TempDir() + "frame-source-" + std::to_string(getpid()) + "-" + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

cv::Mat grey(int value) {
  return cv::Mat(8, 8, CV_8UC1, cv::Scalar(value));
}

TEST(NaturalOrder, NumbersCompareByValue) {
  EXPECT_TRUE(natural_less("2.png", "10.png"));
  EXPECT_FALSE(natural_less("10.png", "2.png"));
  EXPECT_TRUE(natural_less("img_2.png", "img_10.png"));
  EXPECT_TRUE(natural_less("img_9_b.png", "img_10_a.png"));
  EXPECT_TRUE(natural_less("a.png", "b.png"));
  EXPECT_TRUE(natural_less("f1", "f1a"));  // a prefix first
  // The same number padded differently: a strict order all the same.
  EXPECT_NE(natural_less("f01", "f1"), natural_less("f1", "f01"));
  EXPECT_FALSE(natural_less("f1", "f1"));
}

// Image files named 0, 1, 2, 10, 11 (and img_2, img_10) come in that order, not 0, 1, 10, 11, 2;
// other files are not frames; each frame is named by its file and timed index / fps.
TEST(ImageFilesSource, FolderInNumericOrder) {
  const std::string dir = temp_dir("order");
  for (int i : {11, 0, 10, 2, 1})
    ASSERT_TRUE(cv::imwrite(dir + "/" + std::to_string(i) + ".png", grey(i)));
  ASSERT_TRUE(cv::imwrite(dir + "/img_10.png", grey(110)));
  ASSERT_TRUE(cv::imwrite(dir + "/img_2.png", grey(102)));
  std::ofstream(dir + "/notes.txt") << "not a frame";
  const std::unique_ptr<FrameSource> source = open_frame_source(dir, 100);
  std::vector<std::string> names;
  std::vector<int> values;
  while (std::optional<Frame> f = source->next()) {
    EXPECT_EQ(f->index, names.size());
    EXPECT_DOUBLE_EQ(f->capture_time_s, names.size() / 100.0);
    EXPECT_EQ(f->image.type(), CV_8UC1);
    names.push_back(f->name);
    values.push_back(f->image.at<uint8_t>(0, 0));
  }
  EXPECT_EQ(names, (std::vector<std::string>{"0.png", "1.png", "2.png", "10.png", "11.png",
                                             "img_2.png", "img_10.png"}));
  EXPECT_EQ(values, (std::vector<int>{0, 1, 2, 10, 11, 102, 110}));
  EXPECT_DOUBLE_EQ(source->fps(), 100);

  // A glob: the same order; without a rate, 200 fps.
  const std::unique_ptr<FrameSource> glob = open_frame_source(dir + "/img_*.png");
  EXPECT_EQ(glob->next()->name, "img_2.png");
  const std::optional<Frame> second = glob->next();
  EXPECT_EQ(second->name, "img_10.png");
  EXPECT_DOUBLE_EQ(second->capture_time_s, 1 / 200.0);
  EXPECT_FALSE(glob->next());
}

// An image sequence with a printf field is a video to cv::VideoCapture (what foos-vision's
// process test reads), timed at the given rate.
TEST(VideoFileSource, ImageSequencePattern) {
  const std::string dir = temp_dir("sequence");
  for (int i = 0; i < 3; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "/f_%04d.png", i);
    ASSERT_TRUE(cv::imwrite(dir + name, grey(50 * i)));
  }
  const std::unique_ptr<FrameSource> source = open_frame_source(dir + "/f_%04d.png", 50);
  int n = 0;
  while (std::optional<Frame> f = source->next()) {
    EXPECT_EQ(f->name, "frame " + std::to_string(n));
    EXPECT_DOUBLE_EQ(f->capture_time_s, n / 50.0);
    ++n;
  }
  EXPECT_EQ(n, 3);
}

// Whatever is wrong, the message names the argument.
TEST(OpenFrameSource, RefusesWhatItCannotReadNamingIt) {
  const std::string dir = temp_dir("refused");
  std::ofstream(dir + "/notes.txt") << "text";
  fs::create_directories(dir + "/empty");
  std::ofstream(dir + "/broken.mp4") << "not a video";
  for (const std::string& spec :
       {dir + "/missing", dir + "/notes.txt", dir + "/empty", dir + "/nothing_*.png",
        dir + "/broken.mp4", std::string("/dev/no-such-camera")}) {
    try {
      open_frame_source(spec);
      ADD_FAILURE() << spec << " was opened";
    } catch (const FrameSourceError& e) {
      EXPECT_NE(std::string(e.what()).find(spec), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(open_frame_source(""), FrameSourceError);
  // A frame that cannot be read names its file.
  std::ofstream(dir + "/empty/0.png") << "not a png";
  const std::unique_ptr<FrameSource> source = open_frame_source(dir + "/empty");
  try {
    source->next();
    ADD_FAILURE() << "a broken PNG was read";
  } catch (const FrameSourceError& e) {
    EXPECT_NE(std::string(e.what()).find("0.png"), std::string::npos) << e.what();
  }
}

TEST(PushedFrameSource, QueuesDropsTheOldestAndCloses) {
  PushedFrameSource source(2);
  for (uint64_t i = 0; i < 3; ++i) {
    Frame f;
    f.index = i;
    EXPECT_EQ(source.push(std::move(f)), i < 2) << i;  // the third pushes out frame 0
  }
  EXPECT_EQ(source.dropped(), 1u);
  EXPECT_EQ(source.next()->index, 1u);
  EXPECT_EQ(source.next()->index, 2u);
  // next() waits for a frame from another thread.
  std::thread pusher([&] {
    Frame f;
    f.index = 7;
    source.push(std::move(f));
    source.close();
  });
  EXPECT_EQ(source.next()->index, 7u);
  EXPECT_FALSE(source.next());  // closed and empty
  pusher.join();
  EXPECT_FALSE(source.push(Frame{}));
}

// The test: the same frames, from a folder and pushed one by one as foos-vision pushes
// the DDS ones, give the same estimates, bit for bit, and the same CSV rows but for the name.
// The first 5 frames are the empty table with noise, learnt as background in both.
TEST(TrackingLoop, FolderAndPushedFramesGiveTheSameEstimates) {
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  const std::string camera_file = std::string(FOOS_SOURCE_DIR) + "/vision/cameras/sim_below.yaml";
  SimCamera camera(load_sim_camera_config(camera_file), model);
  std::vector<cv::Mat> images;
  cv::RNG rng(3);
  for (int i = 0; i < 5; ++i) {
    cv::Mat noise(camera.background().size(), CV_16SC1), f;
    rng.fill(noise, cv::RNG::NORMAL, 0, 2);
    camera.background().convertTo(f, CV_16SC1);
    cv::Mat(f + noise).convertTo(f, CV_8UC1);
    images.push_back(f);
  }
  testing::film_shot(
      model, camera, {-0.3, 0.05, 1.0, 0.3}, 0.1,
      [&](const testing::Frame&, const cv::Mat& image) { images.push_back(image.clone()); });
  ASSERT_EQ(images.size(), 25u);
  // Unpadded names: only natural order gives the frames back in order.
  const std::string dir = temp_dir("same");
  for (size_t i = 0; i < images.size(); ++i)
    ASSERT_TRUE(cv::imwrite(dir + "/shot_" + std::to_string(i) + ".png", images[i]));

  const auto loop = [&] {
    return TrackingLoop(load_pipeline({"", camera_file, "", {}}, model), 5);
  };
  TrackingLoop from_folder = loop(), from_pushed = loop();
  const std::unique_ptr<FrameSource> folder = open_frame_source(dir, 200);
  PushedFrameSource pushed;
  std::string csv_folder = track_csv_header(), csv_pushed = track_csv_header();
  int tracked = 0, detected = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    Frame p;
    p.image = images[i];
    p.capture_time_s = i / 200.0;
    p.exposure_s = 0.002;
    p.index = i;
    p.name = "frame " + std::to_string(i);
    p.tick = i + 1;
    p.last_in_tick = true;
    ASSERT_TRUE(pushed.push(std::move(p)));
    std::optional<Frame> a = folder->next(), b = pushed.next();
    ASSERT_TRUE(a && b);
    ASSERT_EQ(a->name, "shot_" + std::to_string(i) + ".png");
    a->exposure_s = 0.002;  // what foos-vision --exposure-s / foos vision track --exposure-s set
    const TrackedFrame ta = from_folder.process(*a), tb = from_pushed.process(*b);
    ASSERT_EQ(ta.background, i < 5) << i;
    ASSERT_EQ(tb.background, ta.background) << i;
    EXPECT_EQ(ta.estimate.state, tb.estimate.state) << i;
    EXPECT_EQ(ta.estimate.covariance, tb.estimate.covariance) << i;
    EXPECT_EQ(ta.estimate.detected, tb.estimate.detected) << i;
    EXPECT_EQ(ta.estimate.lost, tb.estimate.lost) << i;
    if (ta.background) continue;
    ++tracked;
    detected += ta.estimate.detected;
    const std::string ra = track_csv_row(*a, ta), rb = track_csv_row(*b, tb);
    EXPECT_EQ(ra.substr(0, ra.rfind(',')), rb.substr(0, rb.rfind(','))) << ra << rb;
    EXPECT_EQ(ra.substr(ra.rfind(',') + 1), a->name + "\n");
  }
  EXPECT_EQ(tracked, 20);
  EXPECT_EQ(detected, 20);
  // Each background frame went into the model (running mean and variance), not an average.
  EXPECT_EQ(from_folder.pipeline().detector().background_frames(), 1 + 5);  // + the sim's own
}

// One layout: every row has the header's columns, the name last (quoted when it needs to be);
// no detection and no track leave their cells empty.
TEST(TrackCsv, OneHeaderAndRowsThatNameTheirFrame) {
  const std::string header = track_csv_header();
  EXPECT_EQ(header,
            "frame,time_s,detected,lost,u_px,v_px,x_m,y_m,vx_mps,vy_mps,var_x_m2,var_y_m2,"
            "var_vx_m2ps2,var_vy_m2ps2,name\n");
  Frame f;
  f.index = 12;
  f.capture_time_s = 0.06;
  f.name = "run 3, take 2.png";
  TrackedFrame t;
  const std::string row = track_csv_row(f, t);
  EXPECT_EQ(row, "12,0.060000,0,1,,,,,,,,,,,\"run 3, take 2.png\"\n");
  t.track = true;
  t.detection.found = true;
  t.detection.pixel = {10.5, 20.25};
  t.estimate.detected = true;
  t.estimate.lost = false;
  t.estimate.state << 0.1, -0.2, 1.5, 0;
  f.name = "frame 12";
  EXPECT_EQ(track_csv_row(f, t),
            "12,0.060000,1,0,10.500,20.250,0.100000,-0.200000,1.50000,0.00000,1,1,1,1,frame 12\n");
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 14);
}

}  // namespace
}  // namespace foos::vision

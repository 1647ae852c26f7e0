// Vision benchmark, printed as a table (one core: OpenCV's own threads are off):
//  1. the simulated camera's render time per frame (below: grey 640x480; above: BGR 1280x720),
//  2. the pipeline's (detect + map + track) time per frame and frames per second, while
//     tracking (a window around the prediction) and on the full frame (lost),
//  3. position error against ground truth at default noise over shots up to 10 m/s,
//  4. end to end over DDS: a frame written on foos/camera_frame to its foos/ball estimate
//     received, through a foos-vision process (median, p99).
// usage: bench_vision [seconds per case (default 2)]
#include <fcntl.h>
#include <foosPubSubTypes.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <string>
#include <thread>
#include <vector>

#include "../services/child_process.h"
#include "../vision/shots.h"
#include "foos/bus/bus.h"
#include "foos/vision/pipeline.h"

using namespace foos;
using namespace foos::vision;
using Clock = std::chrono::steady_clock;

namespace {

double pct(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
}

// Frames of a few shots, kept in memory, with their truth.
struct Clip {
  std::vector<cv::Mat> images;
  std::vector<vision::testing::Frame> truth;
};

Clip film(const SimCameraConfig& config, const sim2d::TableModel& model, int shots, double max_v,
          double seconds, bool lift, double* render_us) {
  SimCamera camera(config, model);
  Clip clip;
  for (const vision::testing::Shot& s : vision::testing::random_shots(shots, 0.5, max_v, 3)) {
    vision::testing::film_shot(
        model, camera, s, seconds,
        [&](const vision::testing::Frame& f, const cv::Mat& image) {
          clip.images.push_back(image.clone());
          clip.truth.push_back(f);
        },
        lift);
  }
  // Render time: the same states again, timed alone.
  sim2d::TableState state = sim2d::initial_state(model);
  sim2d::place_ball(state, 0.1, 0.05, 3.0, 1.0);
  cv::Mat out;
  const int n = 400;
  const auto t0 = Clock::now();
  for (int i = 0; i < n; ++i) {
    state.time_s += 0.005;
    state.ball.x_m = -0.4 + 0.002 * i;
    camera.render(state, out);
  }
  *render_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / n;
  return clip;
}

struct Timing {
  double median_us, p99_us;
};

// Runs the clip through a pipeline `repeat` times; full: reset the track before every frame so
// each frame is searched whole.
Timing time_pipeline(const Clip& clip, const SimCameraConfig& config,
                     const sim2d::TableModel& model, double seconds, bool full) {
  SimCamera camera(config, model);
  const DetectorConfig det = vision::testing::detector_for(config);
  BallPipeline p(Calibration::of(camera.camera(), model.ball_radius_m), det, TrackerConfig{},
                 TrackerGeometry::of(model));
  p.learn_background(camera.background());
  std::vector<double> us;
  const auto start = Clock::now();
  double t = 0;  // one clock over the clip's shots, which each start at 0
  while (Clock::now() - start < std::chrono::duration<double>(seconds)) {
    for (size_t i = 0; i < clip.images.size(); ++i) {
      // A new shot starts a new track (searched whole once), as a new kickoff would.
      if (full || i == 0 || clip.truth[i].time_s < clip.truth[i - 1].time_s) p.reset();
      t += 1.0 / config.fps;
      const auto t0 = Clock::now();
      p.process(clip.images[i], t);
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    }
  }
  return {pct(us, 0.5), pct(us, 0.99)};
}

struct Accuracy {
  double rms_mm, p99_mm, detection_rate;
  size_t n;
};

Accuracy accuracy(const Clip& clip, const SimCameraConfig& config, const sim2d::TableModel& model) {
  SimCamera camera(config, model);
  const DetectorConfig det = vision::testing::detector_for(config);
  BallPipeline p(Calibration::of(camera.camera(), model.ball_radius_m), det, TrackerConfig{},
                 TrackerGeometry::of(model));
  p.learn_background(camera.background());
  std::vector<double> mm;
  int visible = 0, found = 0;
  double last_t = 1e9;
  for (size_t i = 0; i < clip.images.size(); ++i) {
    const vision::testing::Frame& f = clip.truth[i];
    if (f.time_s < last_t) p.reset();  // a new shot
    last_t = f.time_s;
    const BallEstimateV m = p.process(clip.images[i], f.time_s - 0.5 * config.exposure_s);
    const BallEstimateV e = p.tracker().estimate_at(f.time_s);
    if (f.time_s < 0.02) continue;
    visible += f.visible;
    found += f.visible && m.detected;
    if (m.detected) mm.push_back(1000 * std::hypot(e.state[0] - f.x_m, e.state[1] - f.y_m));
  }
  double s = 0;
  for (double e : mm) s += e * e;
  return {std::sqrt(s / std::max<size_t>(1, mm.size())), pct(mm, 0.99),
          visible ? double(found) / visible : NAN, mm.size()};
}

// Frames of the clip published one at a time; the time to each frame's estimate.
Timing end_to_end(const Clip& clip, const std::string& camera_file) {
  foos::testing::ChildProcess vision({foos::testing::bin("foos-vision"), "--table-id", "bench",
                                      "--source", "dds", "--sim-camera", camera_file},
                                     "/tmp/bench_vision_service.log");
  bus::Participant p("bench-vision");
  bus::Writer<msg::CameraFrame, msg::CameraFramePubSubType> frames(p, bus::kCameraFrameTopic);
  std::mutex mutex;
  std::condition_variable cv;
  uint64_t last_tick = 0;
  bus::Reader<msg::BallEstimate, msg::BallEstimatePubSubType> balls(p, bus::kBallTopic,
                                                                    [&](msg::BallEstimate&& b) {
                                                                      std::lock_guard lock(mutex);
                                                                      last_tick = b.tick();
                                                                      cv.notify_all();
                                                                    });
  frames.wait_for_readers(1, std::chrono::seconds(10));
  balls.wait_for_writers(1, std::chrono::seconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::vector<double> us;
  for (size_t i = 0; i < clip.images.size(); ++i) {
    msg::CameraFrame f;
    f.table_id("bench");
    f.frame_index(i);
    f.tick(i + 1);
    f.capture_time_s(clip.truth[i].time_s + 1000.0 * (i / 60));
    f.exposure_s(0.002);
    f.width(static_cast<uint16_t>(clip.images[i].cols));
    f.height(static_cast<uint16_t>(clip.images[i].rows));
    f.channels(static_cast<uint8_t>(clip.images[i].channels()));
    f.data().assign(clip.images[i].data,
                    clip.images[i].data + clip.images[i].total() * clip.images[i].elemSize());
    const auto t0 = Clock::now();
    frames.write(f);
    std::unique_lock lock(mutex);
    if (cv.wait_for(lock, std::chrono::seconds(1), [&] { return last_tick == i + 1; }))
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  vision.kill(SIGTERM);
  vision.wait();
  return {pct(us, 0.5), pct(us, 0.99)};
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 2.0;
  if (!(seconds > 0)) return std::fprintf(stderr, "usage: bench_vision [seconds > 0]\n"), 2;
  cv::setNumThreads(1);
  if (!std::getenv("FASTDDS_DEFAULT_PROFILES_FILE"))
    setenv("FASTDDS_DEFAULT_PROFILES_FILE", FOOS_DDS_PROFILE, 1);
  if (!std::getenv("FOOS_DOMAIN")) foos::testing::use_claimed_domain();
  bus::Shutdown::install();
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  const int shots = seconds < 0.5 ? 2 : 10;

  std::printf("%-60s %12s %12s %10s\n", "case", "median", "p99", "fps");
  struct Cam {
    const char* name;
    SimCameraConfig config;
    bool lift;
    std::string file;
  };
  const std::vector<Cam> cams = {{"below, grey 640x480", SimCameraConfig::below(), true,
                                  std::string(FOOS_SOURCE_DIR) + "/vision/cameras/sim_below.yaml"},
                                 {"above, BGR 1280x720", SimCameraConfig::above(), false,
                                  std::string(FOOS_SOURCE_DIR) + "/vision/cameras/sim_above.yaml"}};
  std::map<std::string, Clip> clips;
  for (const Cam& c : cams) {
    double render_us = 0;
    clips[c.name] = film(c.config, model, shots, 10.0, 0.3, c.lift, &render_us);
    std::printf("%-60s %10.1f us %12s %10.0f\n", (std::string("render, ") + c.name).c_str(),
                render_us, "", 1e6 / render_us);
  }
  for (const Cam& c : cams) {
    for (bool full : {false, true}) {
      const Timing t = time_pipeline(clips[c.name], c.config, model, seconds, full);
      std::printf(
          "%-60s %10.1f us %10.1f us %10.0f\n",
          (std::string("pipeline, ") + c.name + (full ? ", full frame" : ", tracking")).c_str(),
          t.median_us, t.p99_us, 1e6 / t.median_us);
    }
  }
  for (const Cam& c : cams) {
    const Accuracy a = accuracy(clips[c.name], c.config, model);
    std::printf("%-60s %10.2f mm %10.2f mm %10s\n",
                (std::string("position error (rms, p99), ") + c.name).c_str(), a.rms_mm, a.p99_mm,
                "");
    std::printf("%-60s %12.4f %12s %10s\n",
                (std::string("detection rate when visible, ") + c.name).c_str(), a.detection_rate,
                "", "");
  }
  const Timing e2e = end_to_end(clips[cams[0].name], cams[0].file);
  std::printf("%-60s %10.1f us %10.1f us %10s\n",
              "DDS frame written -> ball received via foos-vision, below", e2e.median_us,
              e2e.p99_us, "");
  std::printf("(%d shots of 0.3 s up to 10 m/s per camera; %zu + %zu frames; one core)\n", shots,
              clips[cams[0].name].images.size(), clips[cams[1].name].images.size());
  return 0;
}

// foos-vision's topic conversions: a `foos/camera_frame` sample -> a vision::Frame (checked),
// a tracked frame -> `foos/ball`, the frame counts -> `foos/diagnostics`. The vision library knows
// no DDS types; this file does.
#pragma once

#include <foos.h>

#include <chrono>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "foos/service/service.h"
#include "foos/vision/frame_source.h"
#include "foos/vision/tracker.h"

namespace foos::vision_service {

// A valid sample (service::validate, in the bus guard: channels, data length, times) as a
// frame, its pixels copied (the sample's bytes do not outlive the reader's callback), or
// nothing with the reason in *why: another size than `size` (the calibration's).
std::optional<vision::Frame> frame_of(const msg::CameraFrame& m, cv::Size size, std::string* why);

// The estimate `ahead` (the track predicted predict_ahead_s past the frame's capture) for the
// frame `f`; detected and lost are the frame's own (`at_capture`).
msg::BallEstimate ball_msg(const std::string& table_id, const vision::Frame& f,
                           const vision::BallEstimateV& at_capture,
                           const vision::BallEstimateV& ahead, double predict_ahead_s,
                           double publish_time_s);

// The tracked frames' counts, in total and since the last diagnostics sample. Not thread-safe.
class FrameStats {
 public:
  void add(double processing_s, bool detected);
  uint64_t frames() const { return frames_; }
  uint64_t found() const { return found_; }
  // `foos/diagnostics` for the frames since the last call: their rate, median processing time
  // and detection rate, with the drop counts; starts the next window.
  msg::Diagnostics take(const std::string& table_id, const std::string& process,
                        const service::DropCounter& drops);

 private:
  std::vector<double> processing_s_;
  uint64_t frames_ = 0, found_ = 0, window_found_ = 0;
  std::chrono::steady_clock::time_point window_start_ = std::chrono::steady_clock::now();
};

}  // namespace foos::vision_service

// foos-vision's topic conversions: a `foos/camera_frame` sample -> a vision::Frame (checked),
// and a tracked frame -> `foos/ball`. The vision library knows no DDS types; this file does.
#pragma once

#include <foos.h>

#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "foos/vision/frame_source.h"
#include "foos/vision/tracker.h"

namespace foos::vision_service {

// The sample as a frame (its pixels copied: the sample's bytes do not outlive the reader's
// callback), or nothing with the reason in *why: another table's, a channel count other than
// 1 or 3, another size than `size` (the calibration's), data of the wrong length, a capture
// time that is not finite.
std::optional<vision::Frame> frame_of(const msg::CameraFrame& m, const std::string& table_id,
                                      cv::Size size, std::string* why);

// The estimate `ahead` (the track predicted predict_ahead_s past the frame's capture) for the
// frame `f`; detected and lost are the frame's own (`at_capture`).
msg::BallEstimate ball_msg(const std::string& table_id, const vision::Frame& f,
                           const vision::BallEstimateV& at_capture,
                           const vision::BallEstimateV& ahead, double predict_ahead_s,
                           double publish_time_s);

}  // namespace foos::vision_service

#include "convert.h"

#include <algorithm>
#include <cmath>

#include "foos/service/convert.h"

namespace foos::vision_service {

std::optional<vision::Frame> frame_of(const msg::CameraFrame& m, cv::Size size, std::string* why) {
  if (m.width() != size.width || m.height() != size.height) {
    *why = "camera_frame of " + std::to_string(m.width()) + "x" + std::to_string(m.height()) +
           ", the calibration is for " + std::to_string(size.width) + "x" +
           std::to_string(size.height);
    return std::nullopt;
  }
  vision::Frame f;
  f.image = cv::Mat(m.height(), m.width(), m.channels() == 1 ? CV_8UC1 : CV_8UC3,
                    const_cast<uint8_t*>(m.data().data()))
                .clone();
  f.capture_time_s = m.capture_time_s();
  f.exposure_s = m.exposure_s();
  f.index = m.frame_index();
  f.name = "frame " + std::to_string(m.frame_index());
  f.tick = m.tick();
  f.epoch = m.epoch();
  f.last_in_tick = m.last_in_tick();
  return f;
}

msg::BallEstimate ball_msg(const std::string& table_id, const vision::Frame& f,
                           const vision::BallEstimateV& at_capture,
                           const vision::BallEstimateV& ahead, double predict_ahead_s,
                           double publish_time_s) {
  msg::BallEstimate b;
  b.table_id(table_id);
  b.tick(f.tick);
  b.epoch(f.epoch);
  b.capture_time_s(f.capture_time_s);
  b.estimate_time_s(f.capture_time_s + predict_ahead_s);
  b.x_m(ahead.state[0]);
  b.y_m(ahead.state[1]);
  b.vx_mps(ahead.state[2]);
  b.vy_mps(ahead.state[3]);
  for (int i = 0; i < 16; ++i) b.covariance()[i] = ahead.covariance(i / 4, i % 4);
  b.detected(at_capture.detected);
  b.lost(at_capture.lost);
  b.publish_time_s(publish_time_s);
  return b;
}

void FrameStats::add(double processing_s, bool detected) {
  processing_s_.push_back(processing_s);
  ++frames_;
  found_ += detected;
  window_found_ += detected;
}

msg::Diagnostics FrameStats::take(const std::string& table_id, const std::string& process,
                                  const service::DropCounter& drops) {
  double median = 0;
  const size_t n = processing_s_.size();
  if (n > 0) {
    std::nth_element(processing_s_.begin(), processing_s_.begin() + n / 2, processing_s_.end());
    median = processing_s_[n / 2];
  }
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - window_start_).count();
  msg::Diagnostics d = service::diagnostics(table_id, process, 0, drops, since > 0 ? n / since : 0);
  d.processing_time_s(median);
  d.detection_rate(n ? double(window_found_) / n : 0);
  processing_s_.clear();
  window_found_ = 0;
  window_start_ = now;
  return d;
}

}  // namespace foos::vision_service

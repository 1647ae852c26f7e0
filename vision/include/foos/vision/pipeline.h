// One camera frame in, one ball estimate out: predict the track to the frame's capture time,
// search a window around the predicted pixel (the whole image when the track is lost), map the
// detection to the table through the calibration and correct the track with it.
#pragma once

#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <string>
#include <vector>

#include "foos/vision/calibration.h"
#include "foos/vision/detector.h"
#include "foos/vision/frame_source.h"
#include "foos/vision/tracker.h"

namespace foos::vision {

class BallPipeline {
 public:
  // A detector config without ball_radius_px gets it from the calibration: the ball's radius
  // seen at the image centre.
  BallPipeline(const Calibration& calibration, const DetectorConfig& detector,
               const TrackerConfig& tracker, const TrackerGeometry& geometry);

  // Adds a frame of the empty table to the detector's background.
  void learn_background(const cv::Mat& frame) { detector_.learn_background(frame); }

  // Throws std::invalid_argument for a frame of the wrong type, or of another size than the
  // calibration's image.
  BallEstimateV process(const cv::Mat& frame, double capture_time_s);

  const Detection& last_detection() const { return last_detection_; }
  // Where the last frame was searched (the whole image when lost).
  const cv::Rect& last_search_window() const { return last_window_; }
  // The last detection's table point, when it had one that mapped onto the plane.
  bool last_detection_on_table(Eigen::Vector2d* xy) const;
  UpdateOutcome last_outcome() const { return last_outcome_; }

  const Calibration& calibration() const { return calibration_; }
  const BallDetector& detector() const { return detector_; }
  const BallTracker& tracker() const { return tracker_; }
  void reset() { tracker_.reset(); }

 private:
  Calibration calibration_;
  BallDetector detector_;
  BallTracker tracker_;
  double metres_per_px_;  // near the image centre, to size the search window

  Detection last_detection_;
  cv::Rect last_window_;
  bool last_on_table_ = false;
  Eigen::Vector2d last_xy_ = Eigen::Vector2d::Zero();
  UpdateOutcome last_outcome_ = UpdateOutcome::Refused;
};

// The files both tools build their pipeline from.
struct PipelineFiles {
  std::string calibration;               // a calibration file (foos vision calibrate), or instead
  std::string sim_camera;                // a simulated camera: its exact geometry and empty table
  std::string detector;                  // optional: YAML with sections detector: and tracker:
  std::vector<std::string> backgrounds;  // images of the empty table (each one learnt)
};

// The pipeline for these files and the table: the detector in brightness mode unless the
// simulated camera is a colour one (a detector file's settings over that), the simulated
// camera's noise-free empty table and then every background image learnt. *sim_latency_s (when
// given) gets the simulated camera's latency, 0 without one. Throws config::ConfigError naming
// the file: none of calibration and sim_camera, unreadable, or an image of the wrong size.
BallPipeline load_pipeline(const PipelineFiles& files, const sim2d::TableModel& model,
                           double* sim_latency_s = nullptr);

// What a TrackingLoop made of one frame.
struct TrackedFrame {
  bool background = false;  // learnt as the empty table, not tracked (the rest is empty)
  // At the frame's capture time; `detected`: this frame's detection corrected the track.
  BallEstimateV estimate;
  Detection detection;  // this frame's
  bool track = false;   // the tracker has a track: the estimate's numbers mean something
};

// The per-frame loop foos-vision and `foos vision track` share, whatever the frames' source:
// the first `background_frames` frames (the empty table) each go to the detector's background
// model (a running mean and per-pixel variance, so the detector learns each pixel's noise);
// every later frame is tracked: measured at the middle of its exposure (a moving ball's blob is
// centred where the ball was then), and estimated at its capture time.
class TrackingLoop {
 public:
  TrackingLoop(BallPipeline pipeline, int background_frames);

  // Learns or tracks one frame. Throws std::invalid_argument naming the frame when its size is
  // not the calibration's, or its type not 8-bit grey or BGR.
  TrackedFrame process(const Frame& frame);

  // Frames still to learn as background.
  int background_frames_left() const { return background_left_; }
  BallPipeline& pipeline() { return pipeline_; }
  const BallPipeline& pipeline() const { return pipeline_; }
  // The track predicted to t (a latency past capture); the filter is not changed.
  BallEstimateV estimate_at(double t) const { return pipeline_.tracker().estimate_at(t); }

 private:
  BallPipeline pipeline_;
  int background_left_;
};

// The CSV both tools write, one row per tracked frame: its header line, and a frame's row
// (frame index, time, detected, lost, the detection's pixel, the estimate and its covariance's
// diagonal, the frame's name; empty cells where there is no detection or no track). Both end
// with a newline.
std::string track_csv_header();
std::string track_csv_row(const Frame& frame, const TrackedFrame& tracked);

// The frame in BGR with the detection circled (green) and the estimate marked (blue cross when
// detected, red when predicted): foos-vision's --debug-video.
cv::Mat draw_tracked(const cv::Mat& image, const TrackedFrame& tracked,
                     const Calibration& calibration);

// A run's record, frame by frame: the CSV (track_csv_header, a track_csv_row per tracked frame)
// and, when asked, an MP4 of the frames drawn by draw_tracked. Either path may be empty.
class TrackRecorder {
 public:
  // Throws std::runtime_error "PATH: cannot write the file" (the CSV; the video on its first
  // frame, when its size is known).
  TrackRecorder(const std::string& csv_path, const std::string& video_path = "",
                double video_fps = 50);
  // Background frames are not recorded.
  void record(const Frame& frame, const TrackedFrame& tracked, const Calibration& calibration);
  // Flushes and closes both; throws std::runtime_error "PATH: writing failed".
  void close();

 private:
  std::string csv_path_, video_path_;
  double video_fps_;
  std::ofstream csv_;
  std::optional<cv::VideoWriter> video_;
};

}  // namespace foos::vision

// One camera frame in, one ball estimate out: predict the track to the frame's capture time,
// search a window around the predicted pixel (the whole image when the track is lost), map the
// detection to the table through the calibration and correct the track with it.
#pragma once

#include <opencv2/core.hpp>

#include "foos/vision/calibration.h"
#include "foos/vision/detector.h"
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

}  // namespace foos::vision

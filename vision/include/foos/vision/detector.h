// Finds the ball in one camera frame: the difference to a learnt background of the empty table,
// by brightness (grey camera under a transparent field: a bright ball on a darker field) or by
// an HSV colour range (colour camera above the table), team figures masked by their colours,
// blobs checked for a ball's size and shape, and a sub-pixel centre. Fast enough to run inside
// a region of interest at several thousand frames per second: every buffer is reused.
#pragma once

#include <limits>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "foos/config/yaml_config.h"

namespace foos::vision {

// A box in OpenCV's 8-bit HSV: hue 0-180, saturation and value 0-255. A hue range whose low end
// is above its high end wraps through 0 (red: 170 .. 10).
struct HsvRange {
  cv::Scalar low{0, 0, 0};
  cv::Scalar high{180, 255, 255};
};

enum class DetectMode { Brightness, Colour };

struct DetectorConfig {
  DetectMode mode = DetectMode::Brightness;

  // Brightness mode with a background: a ball pixel is at least this many grey levels brighter
  // than the background (and than noise_sigmas times its learnt stddev). Colour mode with a
  // background: the largest channel difference must exceed it too (static orange things drop).
  double difference_threshold = 40;  // grey levels
  double noise_sigmas = 4;           // 0: ignore the learnt stddev
  // Brightness mode without a background: a ball pixel is brighter than this.
  double brightness_threshold = 160;  // grey level

  // Colour mode: the ball's colour (default orange). White balls: saturation 0-60, value 200+.
  HsvRange ball_hsv{{5, 120, 120}, {25, 255, 255}};
  // Pixels in any of these ranges belong to figures and never to the ball (colour frames only).
  std::vector<HsvRange> team_hsv;
  int team_mask_grow_px = 1;  // the figures' mask grows by this, to eat blended edge pixels

  // Expected ball radius; 0: unknown (BallPipeline then derives it from the calibration).
  double ball_radius_px = 0;
  // Blob area bounds; 0: derived from ball_radius_px (a quarter of the disc, for a ball half
  // hidden by a foot, up to a disc of 1.6 radii, for motion blur), else 4 .. 5000 px.
  double min_area_px = 0, max_area_px = 0;
  // area / (4 pi sqrt(l1 l2)) with l1, l2 the blob's second moments: 1 for a filled disc or
  // ellipse, less for rings, crescents, L shapes and scattered noise.
  double min_circularity = 0.6;
  double max_aspect = 2.2;  // sqrt(l1 / l2): the blob's long over short axis

  // While tracking, the search window is this far around the predicted pixel (the pipeline
  // adds three standard deviations of the prediction); lost, the whole image is searched.
  int roi_half_size_px = 32;

  static DetectorConfig brightness_defaults() { return {}; }
  static DetectorConfig colour_defaults();
};

// Reads a detector map (the keys under `detector:`, see vision/README.md) over `base`, or over
// the defaults of the mode the map names when that is not base's. Throws config::ConfigError
// naming the file and key.
DetectorConfig load_detector_config(const config::Node& detector,
                                    const DetectorConfig& base = DetectorConfig{});

struct Detection {
  bool found = false;
  // Sub-pixel centre, OpenCV's convention (integer coordinates are pixel centres); NaN when not
  // found.
  cv::Point2d pixel{std::numeric_limits<double>::quiet_NaN(),
                    std::numeric_limits<double>::quiet_NaN()};
  double area_px = 0;  // pixels in the blob
  // From the (weighted) second moments, sqrt(2 (var_u + var_v)): a disc's radius, its
  // anti-aliased edge counted by coverage.
  double radius_px = 0;
  double score = 0;  // 0..1: circularity x roundness x size match
  int blobs = 0;     // blobs above threshold in the searched area, before shape checks
};

class BallDetector {
 public:
  explicit BallDetector(const DetectorConfig& config = {});

  const DetectorConfig& config() const { return config_; }
  // Effective area bounds (configured, or derived from ball_radius_px).
  double min_area_px() const { return min_area_; }
  double max_area_px() const { return max_area_; }
  void set_ball_radius_px(double radius_px);

  // Background of the empty table: each frame adds to a running mean and per-pixel variance.
  // Frames must all have one size; CV_8UC1 or CV_8UC3 (converted to the mode's format).
  void learn_background(const cv::Mat& frame);
  void clear_background();
  bool has_background() const { return background_frames_ > 0; }
  int background_frames() const { return background_frames_; }
  const cv::Mat& background() const { return background_; }  // CV_8UC1 or CV_8UC3 mean

  // The whole frame, or only inside `roi` (clipped to the image). CV_8UC1 or CV_8UC3 (BGR);
  // colour mode needs CV_8UC3. Throws std::invalid_argument on a wrong type or a frame whose
  // size differs from the background's.
  Detection detect(const cv::Mat& frame);
  Detection detect(const cv::Mat& frame, const cv::Rect& roi);
  // The square of half-size `half_size_px` (roi_half_size_px when < 0) around `centre`.
  Detection detect_around(const cv::Mat& frame, const cv::Point2d& centre, int half_size_px = -1);
  // The search window detect_around would use.
  cv::Rect window_around(const cv::Mat& frame, const cv::Point2d& centre,
                         int half_size_px = -1) const;

 private:
  struct Blob {
    double n, sx, sy, sxx, sxy, syy;  // pixel count and moments (ROI coordinates)
    int x0, y0, x1, y1;               // bounding box, inclusive
  };
  struct Centre {
    cv::Point2d pixel;  // ROI coordinates
    double radius_px;
  };
  void check_frame(const cv::Mat& frame) const;
  void prepare_buffers(cv::Size size);
  void update_area_bounds();
  // Fills mask_ (255 = may be ball) and weight_ (brightness: difference) inside `roi`.
  void make_mask(const cv::Mat& frame, const cv::Rect& roi);
  void mask_teams(const cv::Mat& frame, const cv::Rect& roi);
  // The sub-pixel centre of blob `label` (see detector.cpp).
  Centre centre_of(int label, const cv::Rect& roi) const;

  DetectorConfig config_;
  double min_area_ = 0, max_area_ = 0;

  // Background: sums of the frames (CV_64FC1/3), the mean (8U) and the per-pixel threshold (8U).
  cv::Mat sum_, sum_sq_, background_, pixel_threshold_;
  int background_frames_ = 0;

  // Per-frame work buffers, full frame size, used through ROI views: no allocation per frame.
  cv::Size buffer_size_;
  cv::Mat grey_, weight_, mask_, team_, hsv_, diff3_, range_a_, range_b_, labels_;
  cv::Mat grow_kernel_;
  cv::Mat grey_view_;  // this frame's grey pixels inside the ROI (brightness mode)
  std::vector<Blob> blobs_;
};

}  // namespace foos::vision

#include "foos/vision/detector.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace foos::vision {

namespace {

using config::Node;

constexpr double kDefaultMinAreaPx = 4, kDefaultMaxAreaPx = 5000;

HsvRange read_hsv_range(const Node& n, const HsvRange& fallback) {
  HsvRange r = fallback;
  auto read = [&](const std::string& key, cv::Scalar& out) {
    const std::vector<double> v = n.numbers(key, config::in_range(0, 255));
    if (v.empty() && !n.has(key)) return;
    if (v.size() != 3)
      n.fail(key, "must be 3 numbers [hue, saturation, value], got " + std::to_string(v.size()));
    if (v[0] > 180)
      n.fail(key + "[0]", "hue must be in [0, 180], got " + config::format_number(v[0]));
    out = cv::Scalar(v[0], v[1], v[2]);
  };
  read("low", r.low);
  read("high", r.high);
  for (int i = 1; i < 3; ++i)
    if (r.low[i] > r.high[i])
      n.fail("low", "saturation and value must not exceed high's, got low " +
                        config::format_number(r.low[i]) + " > high " +
                        config::format_number(r.high[i]));
  n.finish();
  return r;
}

// The pixels of `hsv` inside `range` (hue wrapping through 0 when low > high).
void in_hsv_range(const cv::Mat& hsv, const HsvRange& range, cv::Mat& out, cv::Mat& scratch) {
  if (range.low[0] <= range.high[0]) {
    cv::inRange(hsv, range.low, range.high, out);
    return;
  }
  cv::inRange(hsv, cv::Scalar(range.low[0], range.low[1], range.low[2]),
              cv::Scalar(180, range.high[1], range.high[2]), out);
  cv::inRange(hsv, cv::Scalar(0, range.low[1], range.low[2]),
              cv::Scalar(range.high[0], range.high[1], range.high[2]), scratch);
  cv::bitwise_or(out, scratch, out);
}

}  // namespace

DetectorConfig DetectorConfig::colour_defaults() {
  DetectorConfig c;
  c.mode = DetectMode::Colour;
  c.difference_threshold = 30;
  return c;
}

DetectorConfig load_detector_config(const Node& n, const DetectorConfig& base) {
  const bool base_colour = base.mode == DetectMode::Colour;
  const std::string mode =
      n.choice("mode", base_colour ? "colour" : "brightness", {"brightness", "colour", "color"});
  const bool colour = mode != "brightness";
  DetectorConfig c = colour == base_colour ? base
                     : colour              ? DetectorConfig::colour_defaults()
                                           : DetectorConfig::brightness_defaults();
  c.difference_threshold =
      n.number("difference_threshold", c.difference_threshold, config::in_range(0, 255));
  c.noise_sigmas = n.number("noise_sigmas", c.noise_sigmas, config::in_range(0, 100));
  c.brightness_threshold =
      n.number("brightness_threshold", c.brightness_threshold, config::in_range(0, 255));
  c.ball_hsv = read_hsv_range(n.child("ball_hsv"), c.ball_hsv);
  for (const Node& t : n.items("team_hsv")) {
    t.string("name", "");  // a label for people; unused
    c.team_hsv.push_back(read_hsv_range(t, HsvRange{}));
  }
  c.team_mask_grow_px =
      n.integer("team_mask_grow_px", c.team_mask_grow_px, config::in_range(0, 10));
  c.ball_radius_px = n.number("ball_radius_px", c.ball_radius_px, config::in_range(0, 500));
  c.min_area_px = n.number("min_area_px", c.min_area_px, config::non_negative());
  c.max_area_px = n.number("max_area_px", c.max_area_px, config::non_negative());
  if (c.max_area_px > 0 && c.min_area_px > c.max_area_px)
    n.fail("max_area_px", "must be >= min_area_px (" + config::format_number(c.min_area_px) +
                              "), got " + config::format_number(c.max_area_px));
  c.min_circularity = n.number("min_circularity", c.min_circularity, config::in_range(0, 1));
  c.max_aspect = n.number("max_aspect", c.max_aspect, config::at_least(1));
  c.roi_half_size_px = n.integer("roi_half_size_px", c.roi_half_size_px, config::in_range(4, 4096));
  n.finish();
  return c;
}

BallDetector::BallDetector(const DetectorConfig& config) : config_(config) {
  update_area_bounds();
  const int g = config_.team_mask_grow_px;
  if (g > 0)
    grow_kernel_ = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * g + 1, 2 * g + 1));
}

void BallDetector::set_ball_radius_px(double radius_px) {
  if (!(radius_px >= 0) || !std::isfinite(radius_px))
    throw std::invalid_argument("ball radius must be >= 0 px, got " + std::to_string(radius_px));
  config_.ball_radius_px = radius_px;
  update_area_bounds();
}

void BallDetector::update_area_bounds() {
  const double disc = std::numbers::pi * config_.ball_radius_px * config_.ball_radius_px;
  const bool derive = config_.ball_radius_px > 0;
  min_area_ = config_.min_area_px > 0 ? config_.min_area_px
              : derive                ? std::max(2.0, 0.25 * disc)
                                      : kDefaultMinAreaPx;
  max_area_ = config_.max_area_px > 0 ? config_.max_area_px
              : derive                ? 1.6 * 1.6 * disc
                                      : kDefaultMaxAreaPx;
}

void BallDetector::check_frame(const cv::Mat& frame) const {
  if (frame.empty()) throw std::invalid_argument("the frame is empty");
  if (frame.type() != CV_8UC1 && frame.type() != CV_8UC3)
    throw std::invalid_argument(
        "the frame must be 8-bit grey or BGR (CV_8UC1 or CV_8UC3), got type " +
        std::to_string(frame.type()));
  if (config_.mode == DetectMode::Colour && frame.channels() != 3)
    throw std::invalid_argument("colour detection needs a BGR frame, got a grey one");
  if (has_background() && frame.size() != background_.size())
    throw std::invalid_argument("the frame is " + std::to_string(frame.cols) + "x" +
                                std::to_string(frame.rows) + ", the background " +
                                std::to_string(background_.cols) + "x" +
                                std::to_string(background_.rows));
}

void BallDetector::prepare_buffers(cv::Size size) {
  if (size == buffer_size_) return;
  buffer_size_ = size;
  grey_.create(size, CV_8UC1);
  weight_.create(size, CV_8UC1);
  mask_.create(size, CV_8UC1);
  team_.create(size, CV_8UC1);
  range_a_.create(size, CV_8UC1);
  range_b_.create(size, CV_8UC1);
  hsv_.create(size, CV_8UC3);
  diff3_.create(size, CV_8UC3);
  labels_.create(size, CV_32SC1);
}

void BallDetector::learn_background(const cv::Mat& frame) {
  if (frame.empty()) throw std::invalid_argument("the background frame is empty");
  if (frame.type() != CV_8UC1 && frame.type() != CV_8UC3)
    throw std::invalid_argument("the background must be 8-bit grey or BGR, got type " +
                                std::to_string(frame.type()));
  cv::Mat f = frame;
  if (config_.mode == DetectMode::Brightness && frame.channels() == 3)
    cv::cvtColor(frame, f, cv::COLOR_BGR2GRAY);
  if (config_.mode == DetectMode::Colour && frame.channels() != 3)
    throw std::invalid_argument("colour detection needs a BGR background, got a grey one");
  if (background_frames_ > 0 && f.size() != sum_.size())
    throw std::invalid_argument("background frames differ in size: " + std::to_string(f.cols) +
                                "x" + std::to_string(f.rows) + " after " +
                                std::to_string(sum_.cols) + "x" + std::to_string(sum_.rows));
  if (background_frames_ == 0) {
    sum_ = cv::Mat::zeros(f.size(), CV_64FC(f.channels()));
    sum_sq_ = cv::Mat::zeros(f.size(), CV_64FC(f.channels()));
  }
  cv::accumulate(f, sum_);
  cv::accumulateSquare(f, sum_sq_);
  ++background_frames_;

  const double n = background_frames_;
  cv::Mat mean = sum_ / n;
  mean.convertTo(background_, CV_8U);
  cv::Mat var = sum_sq_ / n - mean.mul(mean);
  cv::max(var, 0.0, var);
  cv::Mat sigma;
  cv::sqrt(var, sigma);
  if (sigma.channels() > 1) {
    std::vector<cv::Mat> ch;
    cv::split(sigma, ch);
    sigma = ch[0];
    for (size_t i = 1; i < ch.size(); ++i) cv::max(sigma, ch[i], sigma);
  }
  cv::Mat threshold = cv::max(sigma * config_.noise_sigmas, config_.difference_threshold);
  threshold.convertTo(pixel_threshold_, CV_8U);  // rounds and saturates at 255
}

void BallDetector::clear_background() {
  background_frames_ = 0;
  sum_.release();
  sum_sq_.release();
  background_.release();
  pixel_threshold_.release();
}

void BallDetector::mask_teams(const cv::Mat& frame, const cv::Rect& roi) {
  if (config_.team_hsv.empty() || frame.channels() != 3) return;
  cv::Mat hsv = hsv_(roi), team = team_(roi), a = range_a_(roi), b = range_b_(roi);
  if (config_.mode != DetectMode::Colour) cv::cvtColor(frame(roi), hsv, cv::COLOR_BGR2HSV);
  for (size_t i = 0; i < config_.team_hsv.size(); ++i) {
    in_hsv_range(hsv, config_.team_hsv[i], i == 0 ? team : a, b);
    if (i > 0) cv::bitwise_or(team, a, team);
  }
  if (!grow_kernel_.empty())
    cv::dilate(team, team, grow_kernel_, cv::Point(-1, -1), 1,
               cv::BORDER_CONSTANT | cv::BORDER_ISOLATED, cv::Scalar(0));
  cv::Mat mask = mask_(roi);
  cv::bitwise_not(team, team);
  cv::bitwise_and(mask, team, mask);
}

void BallDetector::make_mask(const cv::Mat& frame, const cv::Rect& roi) {
  const cv::Mat src = frame(roi);
  cv::Mat mask = mask_(roi), weight = weight_(roi);
  if (config_.mode == DetectMode::Brightness) {
    cv::Mat grey = src;
    if (src.channels() == 3) {
      grey = grey_(roi);
      cv::cvtColor(src, grey, cv::COLOR_BGR2GRAY);
    }
    grey_view_ = grey;
    if (has_background()) {
      cv::subtract(grey, background_(roi), weight);  // saturates: darker than background = 0
      cv::compare(weight, pixel_threshold_(roi), mask, cv::CMP_GT);
    } else {
      grey.copyTo(weight);
      cv::threshold(grey, mask, config_.brightness_threshold, 255, cv::THRESH_BINARY);
    }
  } else {
    cv::Mat hsv = hsv_(roi);
    cv::cvtColor(src, hsv, cv::COLOR_BGR2HSV);
    cv::Mat scratch = range_b_(roi);
    in_hsv_range(hsv, config_.ball_hsv, mask, scratch);
    if (has_background()) {
      cv::Mat diff = diff3_(roi);
      cv::absdiff(src, background_(roi), diff);
      const cv::Mat thr = pixel_threshold_(roi);
      for (int r = 0; r < roi.height; ++r) {
        const uchar* d = diff.ptr<uchar>(r);
        const uchar* t = thr.ptr<uchar>(r);
        uchar* m = mask.ptr<uchar>(r);
        for (int c = 0; c < roi.width; ++c, d += 3)
          if (std::max({d[0], d[1], d[2]}) <= t[c]) m[c] = 0;
      }
    }
  }
  mask_teams(frame, roi);
  if (config_.mode == DetectMode::Colour) mask.copyTo(weight);  // every ball pixel counts alike
}

Detection BallDetector::detect(const cv::Mat& frame) {
  return detect(frame, cv::Rect(0, 0, frame.cols, frame.rows));
}

cv::Rect BallDetector::window_around(const cv::Mat& frame, const cv::Point2d& centre,
                                     int half_size_px) const {
  const int h = half_size_px < 0 ? config_.roi_half_size_px : half_size_px;
  if (!std::isfinite(centre.x) || !std::isfinite(centre.y) || std::abs(centre.x) > 1e6 ||
      std::abs(centre.y) > 1e6)
    return {};
  const int cx = static_cast<int>(std::lround(centre.x));
  const int cy = static_cast<int>(std::lround(centre.y));
  return cv::Rect(cx - h, cy - h, 2 * h + 1, 2 * h + 1) & cv::Rect(0, 0, frame.cols, frame.rows);
}

Detection BallDetector::detect_around(const cv::Mat& frame, const cv::Point2d& centre,
                                      int half_size_px) {
  return detect(frame, window_around(frame, centre, half_size_px));
}

Detection BallDetector::detect(const cv::Mat& frame, const cv::Rect& requested) {
  check_frame(frame);
  Detection best;
  const cv::Rect roi = requested & cv::Rect(0, 0, frame.cols, frame.rows);
  if (roi.empty()) return best;
  prepare_buffers(frame.size());
  make_mask(frame, roi);

  const cv::Mat mask = mask_(roi);
  if (cv::countNonZero(mask) == 0) return best;
  cv::Mat labels = labels_(roi);
  const int n = cv::connectedComponents(mask, labels, 8, CV_32S);
  best.blobs = n - 1;
  blobs_.assign(static_cast<size_t>(n), Blob{0, 0, 0, 0, 0, 0, roi.width, roi.height, -1, -1});
  for (int r = 0; r < roi.height; ++r) {
    const int* l = labels.ptr<int>(r);
    const double y = r;
    for (int c = 0; c < roi.width; ++c) {
      if (l[c] == 0) continue;
      Blob& b = blobs_[static_cast<size_t>(l[c])];
      const double x = c;
      b.n += 1;
      b.sx += x;
      b.sy += y;
      b.sxx += x * x;
      b.sxy += x * y;
      b.syy += y * y;
      b.x0 = std::min(b.x0, c);
      b.x1 = std::max(b.x1, c);
      b.y0 = std::min(b.y0, r);
      b.y1 = std::max(b.y1, r);
    }
  }

  const double expected_area = std::numbers::pi * config_.ball_radius_px * config_.ball_radius_px;
  int chosen = 0;
  for (int i = 1; i < n; ++i) {
    const Blob& b = blobs_[static_cast<size_t>(i)];
    if (b.n < min_area_ || b.n > max_area_) continue;
    const double mx = b.sx / b.n, my = b.sy / b.n;
    // A pixel is a unit square, not a point: its own variance is 1/12 along each axis.
    const double cxx = b.sxx / b.n - mx * mx + 1.0 / 12;
    const double cyy = b.syy / b.n - my * my + 1.0 / 12;
    const double cxy = b.sxy / b.n - mx * my;
    const double mid = 0.5 * (cxx + cyy);
    const double half_gap = std::sqrt(0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy);
    const double l1 = mid + half_gap, l2 = std::max(mid - half_gap, 1e-12);
    const double circularity = b.n / (4 * std::numbers::pi * std::sqrt(l1 * l2));
    const double aspect = std::sqrt(l1 / l2);
    if (circularity < config_.min_circularity || aspect > config_.max_aspect) continue;
    const double size_match =
        expected_area > 0 ? std::min(b.n, expected_area) / std::max(b.n, expected_area) : 1.0;
    const double score = std::min(1.0, circularity) / aspect * size_match;
    if (chosen > 0 && score <= best.score) continue;
    chosen = i;
    best.score = score;
    best.area_px = b.n;
  }
  if (chosen == 0) return best;
  const Centre centre = centre_of(chosen, roi);
  best.found = true;
  best.pixel = cv::Point2d(roi.x + centre.pixel.x, roi.y + centre.pixel.y);
  best.radius_px = centre.radius_px;
  return best;
}

// Brightness against a background: the centroid of each pixel's coverage by the ball,
// (I - B) / (L - B) clipped to [0, 1], with L the ball's own level (the mean of the blob's
// interior pixels), over the blob and the ring of pixels around it. Weighting by I - B alone
// would pull the centre toward darker background under the ball, and the ring holds the part
// of the anti-aliased edge that fell below the threshold. Otherwise (colour, or no
// background): the centroid of the blob's pixels weighted by grey level or alike.
BallDetector::Centre BallDetector::centre_of(int label, const cv::Rect& roi) const {
  const Blob& b = blobs_[static_cast<size_t>(label)];
  const cv::Mat labels = labels_(roi), weight = weight_(roi);
  double w = 0, wx = 0, wy = 0, wxx = 0, wyy = 0;
  auto add = [&](double wc, int c, int r) {
    const double x = c, y = r;
    w += wc;
    wx += wc * x;
    wy += wc * y;
    wxx += wc * x * x;
    wyy += wc * y * y;
  };
  const bool coverage = config_.mode == DetectMode::Brightness && has_background();
  if (!coverage) {
    for (int r = b.y0; r <= b.y1; ++r) {
      const int* l = labels.ptr<int>(r);
      const uchar* wt = weight.ptr<uchar>(r);
      for (int c = b.x0; c <= b.x1; ++c)
        if (l[c] == label) add(wt[c], c, r);
    }
  } else {
    const cv::Mat grey = grey_view_, bg = background_(roi);
    double level_sum = 0, level_n = 0, brightest = 0;
    for (int r = b.y0; r <= b.y1; ++r) {
      const int* l = labels.ptr<int>(r);
      const uchar* g = grey.ptr<uchar>(r);
      for (int c = b.x0; c <= b.x1; ++c) {
        if (l[c] != label) continue;
        brightest = std::max(brightest, double(g[c]));
        const bool interior = r > 0 && r + 1 < roi.height && c > 0 && c + 1 < roi.width &&
                              l[c - 1] == label && l[c + 1] == label &&
                              labels.ptr<int>(r - 1)[c] == label &&
                              labels.ptr<int>(r + 1)[c] == label;
        if (interior) level_sum += g[c], level_n += 1;
      }
    }
    const double level = level_n > 0 ? level_sum / level_n : brightest;
    const double min_contrast = std::max(1.0, config_.difference_threshold);
    const int x0 = std::max(b.x0 - 1, 0), x1 = std::min(b.x1 + 1, roi.width - 1);
    const int y0 = std::max(b.y0 - 1, 0), y1 = std::min(b.y1 + 1, roi.height - 1);
    for (int r = y0; r <= y1; ++r) {
      const int* l = labels.ptr<int>(r);
      const uchar* d = weight.ptr<uchar>(r);
      const uchar* bk = bg.ptr<uchar>(r);
      for (int c = x0; c <= x1; ++c) {
        if (l[c] != label) {
          if (l[c] != 0 || d[c] == 0) continue;
          bool next_to_blob = false;  // one of the 8 neighbours is in the blob
          for (int rr = std::max(r - 1, 0); rr <= std::min(r + 1, roi.height - 1); ++rr) {
            const int* ln = labels.ptr<int>(rr);
            for (int cc = std::max(c - 1, 0); cc <= std::min(c + 1, roi.width - 1); ++cc)
              next_to_blob = next_to_blob || ln[cc] == label;
          }
          if (!next_to_blob) continue;
        }
        const double contrast = std::max(level - bk[c], min_contrast);
        add(std::min(1.0, d[c] / contrast), c, r);
      }
    }
  }
  Centre out;
  if (!(w > 0)) {  // all-zero weights: the blob's plain centroid
    out.pixel = cv::Point2d(b.sx / b.n, b.sy / b.n);
    out.radius_px = std::sqrt(b.n / std::numbers::pi);
    return out;
  }
  const double u = wx / w, v = wy / w;
  out.pixel = cv::Point2d(u, v);
  // A disc of radius R has var_u + var_v = R^2 / 2; each pixel adds 1/12 per axis.
  out.radius_px = std::sqrt(2 * std::max(wxx / w - u * u + wyy / w - v * v + 1.0 / 6, 0.0));
  return out;
}

}  // namespace foos::vision

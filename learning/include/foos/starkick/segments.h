// The paper's filter (Fig. 5): a sampled rod motion as a few straight line segments, each with
// its slope k and start s; the significant ones (steep enough, long enough) become motor
// primitives, the rest are "irrelevant" movement and are dropped.
#pragma once

#include <vector>

namespace foos::starkick {

struct Segment {
  double start_s = 0, end_s = 0;
  double start_value = 0;  // the fitted line's value at start_s
  double slope = 0;        // k, units of the value per second
  bool significant = false;
};

struct SegmentFilterConfig {
  double tolerance = 0.002;  // a sample farther than this from its segment's line splits it
  double min_slope = 0.02;   // |k| below this is standing still (units/s)
  double min_duration_s = 0.02;
  double merge_slope_ratio = 0.25;  // neighbours whose slopes differ less than this fraction merge
  int smooth_half_window = 1;       // moving average over 2h+1 samples first (noise)
};

// Segments of (t, v), in time order, covering [t.front(), t.back()]. Needs >= 2 samples with
// increasing times; throws std::invalid_argument otherwise.
std::vector<Segment> filter_segments(const std::vector<double>& t, const std::vector<double>& v,
                                     const SegmentFilterConfig& config);

// Only the significant segments: the ones that become motor primitives.
std::vector<Segment> significant_segments(const std::vector<Segment>& segments);

}  // namespace foos::starkick

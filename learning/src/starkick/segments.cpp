#include "foos/starkick/segments.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace foos::starkick {

namespace {

struct Fit {
  double a = 0, k = 0;  // v ~ a + k (t - t0)
};

Fit fit_line(const std::vector<double>& t, const std::vector<double>& v, size_t i0, size_t i1) {
  const double t0 = t[i0];
  double n = 0, st = 0, sv = 0, stt = 0, stv = 0;
  for (size_t i = i0; i <= i1; ++i) {
    const double x = t[i] - t0;
    n += 1, st += x, sv += v[i], stt += x * x, stv += x * v[i];
  }
  const double den = n * stt - st * st;
  Fit f;
  f.k = den > 0 ? (n * stv - st * sv) / den : 0.0;
  f.a = (sv - f.k * st) / n;
  return f;
}

// Douglas-Peucker on the chord: split where the signal is farthest from it.
void split(const std::vector<double>& t, const std::vector<double>& v, size_t i0, size_t i1,
           double tol, std::vector<size_t>& breaks) {
  if (i1 <= i0 + 1) return;
  const double k = (v[i1] - v[i0]) / (t[i1] - t[i0]);
  double worst = 0;
  size_t at = i0;
  for (size_t i = i0 + 1; i < i1; ++i) {
    const double d = std::abs(v[i] - (v[i0] + k * (t[i] - t[i0])));
    if (d > worst) worst = d, at = i;
  }
  if (worst <= tol) return;
  split(t, v, i0, at, tol, breaks);
  breaks.push_back(at);
  split(t, v, at, i1, tol, breaks);
}

bool similar(double k1, double k2, const SegmentFilterConfig& c) {
  const bool flat1 = std::abs(k1) < c.min_slope, flat2 = std::abs(k2) < c.min_slope;
  if (flat1 || flat2) return flat1 && flat2;
  if ((k1 > 0) != (k2 > 0)) return false;
  return std::abs(k1 - k2) <= c.merge_slope_ratio * std::max(std::abs(k1), std::abs(k2));
}

}  // namespace

std::vector<Segment> filter_segments(const std::vector<double>& t, const std::vector<double>& raw,
                                     const SegmentFilterConfig& c) {
  if (t.size() != raw.size() || t.size() < 2)
    throw std::invalid_argument("filter_segments: need >= 2 samples, as many times as values");
  for (size_t i = 1; i < t.size(); ++i)
    if (!(t[i] > t[i - 1])) throw std::invalid_argument("filter_segments: times must increase");
  // Smooth (moving average, shrinking at the ends).
  std::vector<double> v(raw.size());
  const int n = static_cast<int>(raw.size()), h = std::max(0, c.smooth_half_window);
  for (int i = 0; i < n; ++i) {
    const int lo = std::max(0, i - h), hi = std::min(n - 1, i + h);
    double s = 0;
    for (int j = lo; j <= hi; ++j) s += raw[j];
    v[i] = s / (hi - lo + 1);
  }
  std::vector<size_t> breaks{0};
  split(t, v, 0, t.size() - 1, c.tolerance, breaks);
  breaks.push_back(t.size() - 1);

  // Pieces as index ranges; merge short ones into a neighbour and similar neighbours together.
  std::vector<std::pair<size_t, size_t>> pieces;
  for (size_t i = 1; i < breaks.size(); ++i) pieces.push_back({breaks[i - 1], breaks[i]});
  auto slope_of = [&](const std::pair<size_t, size_t>& p) {
    return fit_line(t, v, p.first, p.second).k;
  };
  for (bool changed = true; changed && pieces.size() > 1;) {
    changed = false;
    for (size_t i = 0; i + 1 < pieces.size(); ++i) {
      const bool short_i = t[pieces[i].second] - t[pieces[i].first] < c.min_duration_s;
      const bool short_j = t[pieces[i + 1].second] - t[pieces[i + 1].first] < c.min_duration_s;
      if (short_i || short_j || similar(slope_of(pieces[i]), slope_of(pieces[i + 1]), c)) {
        pieces[i].second = pieces[i + 1].second;
        pieces.erase(pieces.begin() + static_cast<long>(i) + 1);
        changed = true;
        break;
      }
    }
  }
  std::vector<Segment> out;
  for (const auto& p : pieces) {
    const Fit f = fit_line(t, v, p.first, p.second);
    Segment s;
    s.start_s = t[p.first];
    s.end_s = t[p.second];
    s.start_value = f.a;
    s.slope = f.k;
    s.significant = std::abs(f.k) >= c.min_slope && s.end_s - s.start_s >= c.min_duration_s;
    out.push_back(s);
  }
  return out;
}

std::vector<Segment> significant_segments(const std::vector<Segment>& segments) {
  std::vector<Segment> out;
  for (const Segment& s : segments)
    if (s.significant) out.push_back(s);
  return out;
}

}  // namespace foos::starkick

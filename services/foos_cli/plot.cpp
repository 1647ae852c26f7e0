#include "plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

namespace foos::cli::plot {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    cells.push_back(cell);
  }
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

// A colour-blind-friendly palette (Okabe and Ito), BGR.
const cv::Scalar kColours[] = {{178, 114, 0},  {0, 94, 213},   {115, 158, 0}, {167, 121, 204},
                               {233, 180, 86}, {66, 228, 240}, {0, 0, 0}};
cv::Scalar colour(size_t i) {
  return kColours[i % (sizeof kColours / sizeof kColours[0])];
}

// "Nice" tick spacing for a range (1, 2 or 5 times a power of ten).
double tick_step(double span, int target) {
  const double raw = span / std::max(1, target);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string number(double v) {
  char s[32];
  const double a = std::abs(v);
  if (a >= 1e6)
    std::snprintf(s, sizeof s, "%gM", v / 1e6);
  else if (a >= 1e4)
    std::snprintf(s, sizeof s, "%gk", v / 1e3);
  else
    std::snprintf(s, sizeof s, "%g", v);
  return s;
}

void text(cv::Mat& img, const std::string& t, cv::Point p, double scale = 0.5,
          cv::Scalar c = {0, 0, 0}) {
  cv::putText(img, t, p, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

int text_width(const std::string& t, double scale = 0.5) {
  int base = 0;
  return cv::getTextSize(t, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base).width;
}

// The frame of a chart: maps data to pixels and draws axes, grid, ticks and labels.
struct Frame {
  cv::Mat img;
  double x0, x1, y0, y1;
  int left = 80, right = 30, top = 50, bottom = 60;
  Frame(const Axes& a, double x0_, double x1_, double y0_, double y1_)
      : img(a.height, a.width, CV_8UC3, cv::Scalar(255, 255, 255)),
        x0(x0_),
        x1(x1_),
        y0(y0_),
        y1(y1_) {
    if (!(x1 > x0)) x1 = x0 + 1;
    if (!(y1 > y0)) y1 = y0 + 1;
  }
  int px(double x) const {
    return left + static_cast<int>(std::lround((img.cols - left - right) * (x - x0) / (x1 - x0)));
  }
  int py(double y) const {
    return img.rows - bottom -
           static_cast<int>(std::lround((img.rows - top - bottom) * (y - y0) / (y1 - y0)));
  }
  void draw_axes(const Axes& a, bool x_ticks = true) {
    const double ys = tick_step(y1 - y0, 6);
    for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-9 * ys; y += ys) {
      cv::line(img, {px(x0), py(y)}, {px(x1), py(y)}, {225, 225, 225}, 1);
      const std::string t = number(std::abs(y) < 1e-12 * ys ? 0.0 : y);
      text(img, t, {left - 8 - text_width(t, 0.45), py(y) + 5}, 0.45);
    }
    if (x_ticks) {
      const double xs = tick_step(x1 - x0, 8);
      for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9 * xs; x += xs) {
        cv::line(img, {px(x), py(y0)}, {px(x), py(y0) + 5}, {0, 0, 0}, 1);
        const std::string t = number(std::abs(x) < 1e-12 * xs ? 0.0 : x);
        text(img, t, {px(x) - text_width(t, 0.45) / 2, py(y0) + 22}, 0.45);
      }
    }
    cv::rectangle(img, {px(x0), py(y1)}, {px(x1), py(y0)}, {0, 0, 0}, 1);
    text(img, a.title, {left, 30}, 0.6);
    text(img, a.xlabel, {px((x0 + x1) / 2) - text_width(a.xlabel) / 2, img.rows - 15});
    // The y label above the axis, left-aligned (OpenCV cannot rotate text).
    text(img, a.ylabel, {8, top - 8}, 0.45);
  }
  void legend(const std::vector<std::string>& labels) {
    int y = top + 20;
    int w = 0;
    for (const auto& l : labels) w = std::max(w, text_width(l, 0.45));
    const int x = img.cols - right - w - 40;
    for (size_t i = 0; i < labels.size(); ++i, y += 20) {
      cv::rectangle(img, {x, y - 10}, {x + 20, y}, colour(i), cv::FILLED);
      text(img, labels[i], {x + 26, y}, 0.45);
    }
  }
  void save(const std::string& png) const {
    if (!cv::imwrite(png, img)) throw std::runtime_error(png + ": cannot write the PNG");
  }
};

void check(const std::vector<Series>& series, bool with_x = true) {
  if (series.empty()) throw std::runtime_error("plot: no series");
  for (const Series& s : series)
    if (with_x && s.x.size() != s.y.size())
      throw std::runtime_error("plot: series \"" + s.label + "\" has x and y of different sizes");
}

}  // namespace

Table read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  Table t;
  t.path = path;
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty, no header row");
  t.columns = split(line);
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells = split(line);
    if (cells.size() != t.columns.size())
      throw std::runtime_error(path + ":" + std::to_string(n) + ": " +
                               std::to_string(cells.size()) + " cells, the header has " +
                               std::to_string(t.columns.size()));
    t.rows.push_back(std::move(cells));
  }
  return t;
}

std::vector<std::string> Table::text(const std::string& column) const {
  const auto it = std::find(columns.begin(), columns.end(), column);
  if (it == columns.end()) throw std::runtime_error(path + ": no column \"" + column + "\"");
  const size_t c = static_cast<size_t>(it - columns.begin());
  std::vector<std::string> out;
  for (const auto& r : rows) out.push_back(r[c]);
  return out;
}

std::vector<double> Table::numbers(const std::string& column) const {
  const std::vector<std::string> cells = text(column);
  std::vector<double> out;
  for (size_t i = 0; i < cells.size(); ++i) {
    size_t used = 0;
    double v = std::numeric_limits<double>::quiet_NaN();
    try {
      v = std::stod(cells[i], &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != cells[i].size())
      throw std::runtime_error(path + ": column \"" + column + "\", data row " +
                               std::to_string(i + 1) + ": \"" + cells[i] + "\" is not a number");
    out.push_back(v);
  }
  return out;
}

namespace {

cv::Mat lines_image(const std::vector<Series>& series, const Axes& axes, int smooth) {
  check(series);
  for (const Series& s : series)
    if (!s.spread.empty() && s.spread.size() != s.y.size())
      throw std::runtime_error("plot: series \"" + s.label + "\" has a spread of another size");
  std::vector<Series> drawn = series;
  if (smooth > 1)
    for (Series& s : drawn) {
      std::vector<double> y(s.y.size());
      double sum = 0;
      for (size_t i = 0; i < s.y.size(); ++i) {
        sum += s.y[i];
        if (i >= static_cast<size_t>(smooth)) sum -= s.y[i - smooth];
        y[i] = sum / static_cast<double>(std::min<size_t>(i + 1, smooth));
      }
      s.y = y;
    }
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = 0, y1 = -x0;
  for (const Series& s : drawn)
    for (size_t i = 0; i < s.x.size(); ++i) {
      const double band = s.spread.empty() ? 0 : s.spread[i];
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i] - band), y1 = std::max(y1, s.y[i] + band);
    }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y1 = 1;
  y1 += 0.05 * (y1 - y0);
  if (axes.y_min) y0 = *axes.y_min;
  if (axes.y_max) y1 = *axes.y_max;
  Frame f(axes, x0, x1, y0, y1);
  f.draw_axes(axes);
  auto at = [&](double x, double y) { return cv::Point(f.px(x), f.py(std::clamp(y, y0, y1))); };
  std::vector<std::string> labels;
  for (size_t k = 0; k < drawn.size(); ++k) {
    const Series& s = drawn[k];
    if (!s.spread.empty() && !s.x.empty()) {
      cv::Mat band = f.img.clone();
      std::vector<cv::Point> poly;
      for (size_t i = 0; i < s.x.size(); ++i) poly.push_back(at(s.x[i], s.y[i] + s.spread[i]));
      for (size_t i = s.x.size(); i-- > 0;) poly.push_back(at(s.x[i], s.y[i] - s.spread[i]));
      cv::fillPoly(band, std::vector<std::vector<cv::Point>>{poly}, colour(k));
      cv::addWeighted(band, 0.18, f.img, 0.82, 0, f.img);
    }
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (s.dotted || s.x.size() == 1)
        cv::circle(f.img, at(s.x[i], s.y[i]), s.dotted ? 2 : 3, colour(k), -1, cv::LINE_AA);
      else if (i > 0)
        cv::line(f.img, at(s.x[i - 1], s.y[i - 1]), at(s.x[i], s.y[i]), colour(k), 2, cv::LINE_AA);
    }
    labels.push_back(s.label);
  }
  f.legend(labels);
  return f.img;
}

}  // namespace

void lines(const std::string& png, const std::vector<Series>& series, const Axes& axes,
           int smooth) {
  const cv::Mat img = lines_image(series, axes, smooth);
  if (!cv::imwrite(png, img)) throw std::runtime_error(png + ": cannot write the PNG");
}

void stacked_lines(const std::string& png, const std::vector<Chart>& charts) {
  if (charts.empty()) throw std::runtime_error("plot: no chart");
  std::vector<cv::Mat> images;
  for (const Chart& c : charts) images.push_back(lines_image(c.series, c.axes, c.smooth));
  cv::Mat img;
  cv::vconcat(images, img);
  if (!cv::imwrite(png, img)) throw std::runtime_error(png + ": cannot write the PNG");
}

void distribution(const std::string& png, const std::vector<Series>& series, const Axes& axes,
                  double bin) {
  check(series);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Series& s : series)
    for (double v : s.y) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (bin <= 0) bin = std::max(1.0, std::ceil((hi - lo) / 30));
  lo = std::floor(lo / bin) * bin;
  const int bins = std::max(1, static_cast<int>(std::floor((hi - lo) / bin)) + 1);
  std::vector<std::vector<double>> share(series.size(), std::vector<double>(bins, 0));
  double top = 0;
  for (size_t k = 0; k < series.size(); ++k) {
    for (double v : series[k].y)
      share[k][std::min(bins - 1, static_cast<int>((v - lo) / bin))] += 1;
    for (double& c : share[k]) {
      c /= std::max<size_t>(1, series[k].y.size());
      top = std::max(top, c);
    }
  }
  Frame f(axes, lo, lo + bins * bin, 0, top * 1.1);
  f.draw_axes(axes);
  const double width = bin / static_cast<double>(series.size() + 1);
  std::vector<std::string> labels;
  for (size_t k = 0; k < series.size(); ++k) {
    for (int b = 0; b < bins; ++b) {
      if (share[k][b] <= 0) continue;
      const double x = lo + b * bin + width * (k + 0.5);
      cv::rectangle(f.img, {f.px(x), f.py(share[k][b])}, {f.px(x + width) - 1, f.py(0)}, colour(k),
                    cv::FILLED);
    }
    const std::vector<double>& y = series[k].y;
    const double mean = y.empty() ? 0 : std::accumulate(y.begin(), y.end(), 0.0) / y.size();
    const double max = y.empty() ? 0 : *std::max_element(y.begin(), y.end());
    cv::line(f.img, {f.px(mean), f.py(0)}, {f.px(mean), f.py(top * 1.1)}, colour(k), 1,
             cv::LINE_AA);
    char l[160];
    std::snprintf(l, sizeof l, "%s: n %zu, mean %.2f, max %g", series[k].label.c_str(), y.size(),
                  mean, max);
    labels.push_back(l);
  }
  f.legend(labels);
  f.save(png);
}

void bars(const std::string& png, const std::vector<std::string>& categories,
          const std::vector<Series>& series, const Axes& axes) {
  check(series, false);
  double y0 = 0, y1 = 0;
  for (const Series& s : series) {
    if (s.y.size() != categories.size())
      throw std::runtime_error("plot: series \"" + s.label + "\" has " +
                               std::to_string(s.y.size()) + " values for " +
                               std::to_string(categories.size()) + " categories");
    for (double v : s.y) y0 = std::min(y0, v), y1 = std::max(y1, v);
  }
  Frame f(axes, 0, static_cast<double>(categories.size()), y0, y1 * 1.15 + 1e-12);
  f.draw_axes(axes, false);
  const double width = 0.8 / static_cast<double>(series.size());
  std::vector<std::string> labels;
  for (size_t k = 0; k < series.size(); ++k) {
    for (size_t c = 0; c < categories.size(); ++c) {
      const double x = c + 0.1 + width * k;
      const double v = series[k].y[c];
      cv::rectangle(f.img, {f.px(x), f.py(v)}, {f.px(x + width) - 2, f.py(0)}, colour(k),
                    cv::FILLED);
      char t[32];
      std::snprintf(t, sizeof t, "%.3g", v);
      text(f.img, t, {f.px(x + width / 2) - text_width(t, 0.4) / 2, f.py(v) - 4}, 0.4);
    }
    labels.push_back(series[k].label);
  }
  for (size_t c = 0; c < categories.size(); ++c)
    text(f.img, categories[c], {f.px(c + 0.5) - text_width(categories[c], 0.45) / 2, f.py(y0) + 22},
         0.45);
  f.legend(labels);
  f.save(png);
}

}  // namespace foos::cli::plot

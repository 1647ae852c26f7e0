// The project's one plotter, for results pages, drawn with OpenCV (no plotting package on the
// machine): line charts (training logs, Star-Kick's figures, with a +- band and dotted series),
// distributions of per-episode numbers and grouped bars, each with axes, ticks, labels and a
// legend, written as PNG. `foos plot`, `foos train` and `foos starkick` all draw with it.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace foos::cli::plot {

// A CSV file with a header row; numeric cells as numbers, others kept as text.
struct Table {
  std::string path;
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  // The column's values as numbers; throws std::runtime_error naming the file, column and row
  // when the column is missing or a cell is not a number.
  std::vector<double> numbers(const std::string& column) const;
  std::vector<std::string> text(const std::string& column) const;
};
Table read_csv(const std::string& path);  // throws std::runtime_error naming the path

struct Series {
  std::string label;
  std::vector<double> x, y;
  std::vector<double> spread;  // lines(): a band y +- spread (empty: none)
  bool dotted = false;         // lines(): dots at the points instead of a line
};

struct Axes {
  std::string title, xlabel, ylabel;
  int width = 900, height = 540;
  std::optional<double> y_min, y_max;  // lines(): a fixed y range (else from the data)
};

// Lines over x; `smooth` > 1 draws the trailing moving average of that many points.
void lines(const std::string& png, const std::vector<Series>& series, const Axes& axes,
           int smooth = 1);
// Several line charts stacked top to bottom in one PNG.
struct Chart {
  std::vector<Series> series;
  Axes axes;
  int smooth = 1;
};
void stacked_lines(const std::string& png, const std::vector<Chart>& charts);
// The distribution of each series' y values: a histogram per series with integer-friendly bins
// (`bin` wide, 0 = automatic), side by side, with the mean and the maximum in the legend.
void distribution(const std::string& png, const std::vector<Series>& series, const Axes& axes,
                  double bin = 0);
// Grouped bars: one group per category, one bar per series (y[i] is category i's value).
// (x is unused.)
void bars(const std::string& png, const std::vector<std::string>& categories,
          const std::vector<Series>& series, const Axes& axes);

}  // namespace foos::cli::plot

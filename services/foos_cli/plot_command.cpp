#include "plot_command.h"

#include <iostream>
#include <memory>

#include "plot.h"

namespace foos::cli {

namespace {

struct PlotOptions {
  std::string kind, out;
  std::vector<std::string> series;  // FILE[:LABEL[:COLUMN]]
  std::string x = "steps", y, category;
  int smooth = 1;
  double bin = 0;
  plot::Axes axes;
};

struct SeriesSpec {
  std::string file, label, column;
};

SeriesSpec parse_spec(const std::string& s, const std::string& default_column) {
  SeriesSpec spec;
  const size_t a = s.find(':');
  spec.file = s.substr(0, a);
  if (a != std::string::npos) {
    const size_t b = s.find(':', a + 1);
    spec.label = s.substr(a + 1, b == std::string::npos ? std::string::npos : b - a - 1);
    if (b != std::string::npos) spec.column = s.substr(b + 1);
  }
  if (spec.label.empty()) spec.label = spec.file;
  if (spec.column.empty()) spec.column = default_column;
  if (spec.column.empty())
    throw std::runtime_error("--series " + s + ": no column (give --y or FILE:LABEL:COLUMN)");
  return spec;
}

int run_plot(const PlotOptions& o) {
  std::vector<plot::Series> series;
  if (o.kind == "bars") {
    std::vector<std::string> categories;
    std::vector<std::pair<std::vector<std::string>, std::vector<double>>> data;
    for (const std::string& s : o.series) {
      const SeriesSpec spec = parse_spec(s, o.y);
      const plot::Table t = plot::read_csv(spec.file);
      data.emplace_back(t.text(o.category), t.numbers(spec.column));
      for (const std::string& c : data.back().first)
        if (std::find(categories.begin(), categories.end(), c) == categories.end())
          categories.push_back(c);
      series.push_back({spec.label, {}, {}});
    }
    for (size_t k = 0; k < series.size(); ++k)
      for (const std::string& c : categories) {
        const auto& [cats, values] = data[k];
        const auto it = std::find(cats.begin(), cats.end(), c);
        series[k].y.push_back(it == cats.end() ? 0.0 : values[it - cats.begin()]);
      }
    plot::bars(o.out, categories, series, o.axes);
  } else {
    for (const std::string& s : o.series) {
      const SeriesSpec spec = parse_spec(s, o.y);
      const plot::Table t = plot::read_csv(spec.file);
      plot::Series ps{spec.label, {}, t.numbers(spec.column)};
      ps.x = o.kind == "lines" ? t.numbers(o.x) : std::vector<double>(ps.y.size(), 0.0);
      series.push_back(std::move(ps));
    }
    if (o.kind == "lines")
      plot::lines(o.out, series, o.axes, o.smooth);
    else
      plot::distribution(o.out, series, o.axes, o.bin);
  }
  std::printf("wrote %s\n", o.out.c_str());
  return kExitOk;
}

}  // namespace

Command add_plot_command(CLI::App& foos) {
  auto o = std::make_shared<PlotOptions>();
  Command c;
  c.app = foos.add_subcommand("plot", "results plots (PNG) from CSV files");
  c.app->add_option("kind", o->kind, "lines (y over x), dist (distribution of y), bars")
      ->required()
      ->check(CLI::IsMember({"lines", "dist", "bars"}));
  c.app->add_option("out", o->out, "the PNG to write")->required();
  c.app->add_option("--series", o->series, "FILE.csv[:LABEL[:COLUMN]], one per series")->required();
  c.app->add_option("--x", o->x, "x column (lines)");
  c.app->add_option("--y", o->y, "y column, unless a series names its own");
  c.app->add_option("--category", o->category, "category column (bars)");
  c.app->add_option("--smooth", o->smooth, "moving average over N points (lines)")
      ->check(CLI::PositiveNumber);
  c.app->add_option("--bin", o->bin, "histogram bin width (dist; default automatic)");
  c.app->add_option("--title", o->axes.title, "title");
  c.app->add_option("--xlabel", o->axes.xlabel, "x axis label");
  c.app->add_option("--ylabel", o->axes.ylabel, "y axis label");
  c.run = [o] {
    if (o->kind == "bars" && o->category.empty()) {
      std::cerr << "foos plot bars: --category is required\n";
      return kExitBadInput;
    }
    try {
      return run_plot(*o);
    } catch (const std::exception& e) {
      std::cerr << "foos plot: " << e.what() << "\n";
      return kExitBadInput;
    }
  };
  return c;
}

}  // namespace foos::cli

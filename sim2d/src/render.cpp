// Top-down drawing of a table state. The image shows the table frame with +x to the right
// (toward the away goal) and +y up, so a picture reads the same way as the numbers in a state.
#include "foos/sim2d/render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace foos::sim2d {
namespace {

// Colours, BGR.
const cv::Scalar kBackground(45, 45, 45);
const cv::Scalar kField(50, 140, 40);
const cv::Scalar kMarking(235, 235, 235);
const cv::Scalar kWall(40, 85, 140);
const cv::Scalar kPocket(25, 25, 25);
const cv::Scalar kRod(175, 175, 175);
const cv::Scalar kBall(190, 250, 255);
const cv::Scalar kBallEdge(60, 110, 130);
const cv::Scalar kPinRing(0, 140, 255);
const cv::Scalar kText(240, 240, 240);
// Per side: {blocking, raised}.
const cv::Scalar kFigure[kSides][2] = {{{30, 30, 200}, {130, 130, 255}},
                                       {{190, 80, 20}, {255, 180, 120}}};

constexpr int kTextBandPx = 30;
constexpr int kShift = 4;  // sub-pixel bits: AA shapes placed at their true metric positions
constexpr double kSub = 1 << kShift;
constexpr double kWallM = 0.012;
constexpr double kCentreCircleM = 0.06;  // inside the midfield rods, so they don't cross it
constexpr double kMinFootPx = 3;         // a hanging foot stays visible over its rod line
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// Table-frame metres to pixels. The pockets get their own room beside margin_px, so a small
// margin never clips a goal; the text band is a strip above the top margin.
struct Layout {
  double ppm, hl, hw;
  double x0, y0;  // pixel of the field's (-L/2, +W/2) corner
  Layout(const TableModel& m, const RenderOptions& o)
      : ppm(o.pixels_per_metre),
        hl(m.half_length_m),
        hw(m.half_width_m),
        x0(o.margin_px + std::ceil(m.goal_depth_m * ppm)),
        y0(o.margin_px + (o.show_text ? kTextBandPx : 0)) {}
  double px(double x) const { return x0 + (x + hl) * ppm; }
  double py(double y) const { return y0 + (hw - y) * ppm; }
};

cv::Point sub(double px, double py) {
  return {static_cast<int>(std::lround(px * kSub)), static_cast<int>(std::lround(py * kSub))};
}

class Painter {
 public:
  Painter(const TableModel& m, const RenderOptions& o, cv::Mat& img) : l_(m, o), img_(img) {}

  cv::Point at(double x, double y) const { return sub(l_.px(x), l_.py(y)); }
  int len(double metres) const { return static_cast<int>(std::lround(metres * l_.ppm * kSub)); }
  double ppm() const { return l_.ppm; }

  // thickness < 0 fills.
  void box(double xa, double ya, double xb, double yb, const cv::Scalar& c, int thickness = -1) {
    cv::rectangle(img_, at(std::min(xa, xb), std::max(ya, yb)),
                  at(std::max(xa, xb), std::min(ya, yb)), c, thickness, cv::LINE_AA, kShift);
  }
  void line(double xa, double ya, double xb, double yb, const cv::Scalar& c, int thickness) {
    cv::line(img_, at(xa, ya), at(xb, yb), c, thickness, cv::LINE_AA, kShift);
  }
  void circle(double x, double y, double radius_m, const cv::Scalar& c, int thickness = -1) {
    cv::circle(img_, at(x, y), len(radius_m), c, thickness, cv::LINE_AA, kShift);
  }

 private:
  Layout l_;
  cv::Mat& img_;
};

void draw_table(const TableModel& m, Painter& p) {
  const double hl = m.half_length_m, hw = m.half_width_m, gw = m.goal_half_width_m;
  p.box(-hl - kWallM, -hw - kWallM, hl + kWallM, hw + kWallM, kWall);
  p.box(-hl, -hw, hl, hw, kField);
  // Each goal mouth is a gap in its end wall, opening onto the pocket the ball drops into.
  for (const double s : {-1.0, 1.0}) {
    p.box(s * hl, -gw, s * (hl + m.goal_depth_m), gw, kPocket);
    p.box(s * hl, -gw, s * (hl + m.goal_depth_m), gw, kWall, 2);
    p.line(s * hl, -gw, s * hl, gw, kMarking, 1);  // goal line
  }
  p.line(0, -hw, 0, hw, kMarking, 2);
  p.circle(0, 0, kCentreCircleM, kMarking, 2);
  p.circle(0, 0, 0.004, kMarking);
  // Rods run through the side walls.
  for (const RodModel& rod : m.rods) p.line(rod.x_m, -hw - kWallM, rod.x_m, hw + kWallM, kRod, 2);
}

void draw_figures(const TableModel& m, const TableState& s, Painter& p) {
  const double min_dx = kMinFootPx / p.ppm();
  for (int f = 0; f < m.figure_count(); ++f) {
    const FigureModel& fig = m.figures[f];
    const double theta = figure_angle(m, s, f);
    const double y = figure_y(m, s, f);
    // The foot seen from above: from under the axis to the toe, on the side it swings to.
    const double xa = m.rods[fig.rod].x_m + fig.x_offset_m;
    double xb = xa + m.foot_length_m * std::sin(theta);
    if (std::abs(xb - xa) < min_dx) xb = xa + (xb < xa ? -min_dx : min_dx);
    const bool blocks = figure_blocks(m, theta);
    const cv::Scalar& colour = kFigure[m.rods[fig.rod].side][blocks ? 0 : 1];
    const double hy = m.foot_half_width_m;
    // A raised foot lets the ball pass under: outline only, so the ball shows through.
    p.box(xa, y - hy, xb, y + hy, colour, blocks ? -1 : 2);
  }
}

void draw_ball(const TableModel& m, const BallState& b, Painter& p) {
  if (!b.in_play) return;
  p.circle(b.x_m, b.y_m, m.ball_radius_m, kBall);
  p.circle(b.x_m, b.y_m, m.ball_radius_m, kBallEdge, 1);
  if (b.pinned_by >= 0) p.circle(b.x_m, b.y_m, m.ball_radius_m + 5 / p.ppm(), kPinRing, 2);
}

void draw_text(const TableState& s, const RenderOptions& o, cv::Mat& img) {
  char time_text[32], score_text[48];
  std::snprintf(time_text, sizeof time_text, "t = %.2f s", s.time_s);
  std::snprintf(score_text, sizeof score_text, "home %d : %d away", s.score[0], s.score[1]);
  const int baseline = kTextBandPx - 8;  // the band is the image's top strip, above the margin
  int unused = 0;
  const cv::Size score_size = cv::getTextSize(score_text, kFont, 0.7, 2, &unused);
  cv::putText(img, time_text, {o.margin_px, baseline}, kFont, 0.7, kText, 2, cv::LINE_AA);
  cv::putText(img, score_text, {(img.cols - score_size.width) / 2, baseline}, kFont, 0.7, kText, 2,
              cv::LINE_AA);
}

}  // namespace

cv::Size render_size(const TableModel& model, const RenderOptions& options) {
  const Layout l(model, options);
  const int w = static_cast<int>(std::ceil(2 * l.x0 + 2 * l.hl * l.ppm));
  const int h = static_cast<int>(std::ceil(l.y0 + options.margin_px + 2 * l.hw * l.ppm));
  // Even dimensions: the yuv420p frames of an MP4 encoder cannot have odd ones.
  return {w + (w & 1), h + (h & 1)};
}

void render(const TableModel& model, const TableState& state, cv::Mat& image,
            const RenderOptions& options) {
  image.create(render_size(model, options), CV_8UC3);  // no-op when already the right kind
  image.setTo(kBackground);
  Painter p(model, options, image);
  draw_table(model, p);
  draw_figures(model, state, p);
  draw_ball(model, state.ball, p);
  if (options.show_text) draw_text(state, options, image);
}

void write_png(const TableModel& model, const TableState& state, const std::string& path,
               const RenderOptions& options) {
  cv::Mat image;
  render(model, state, image, options);
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception&) {  // e.g. an unknown extension: same failure to the caller
  }
  if (!ok) throw std::runtime_error("cannot write PNG: " + path);
}

VideoRecorder::VideoRecorder(const std::string& path, const TableModel& model, double fps,
                             const RenderOptions& options)
    : model_(model), options_(options), path_(path) {
  // FFmpeg explicitly: other backends (GStreamer) pick encoders and containers of their own.
  writer_.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps,
               render_size(model, options), true);
  if (!writer_.isOpened()) throw std::runtime_error("cannot open video for writing: " + path);
}

void VideoRecorder::add(const TableState& state) {
  if (!writer_.isOpened()) throw std::runtime_error("video already closed: " + path_);
  render(model_, state, frame_, options_);
  writer_.write(frame_);
  ++frames_;
}

void VideoRecorder::close() {
  if (writer_.isOpened()) writer_.release();
}

VideoRecorder::~VideoRecorder() {
  close();
}

}  // namespace foos::sim2d

// The simulated camera. Everything static (the table plane with its markings, the rods, the
// lens and the lighting) is rendered once at construction through a per-pixel map from image
// pixels to the field plane; a frame copies that background, paints the figures and the ball
// as small anti-aliased convex polygons projected through the camera model, and adds noise
// from a pre-generated bank.
#include "foos/vision/sim_camera.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <opencv2/core/hal/intrin.hpp>

namespace foos::vision {

using config::all_of;
using config::at_least;
using config::at_most;
using config::format_number;
using config::in_range;
using config::Node;
using config::non_negative;
using config::positive;
using detail::ConvexPolygon;

namespace {

// Markings (metres): docs/spec.md's field; the circle stays inside the midfield rods as in
// render.cpp.
constexpr double kLineHalfWidthM = 0.003;
constexpr double kEdgeLineHalfWidthM = 0.005;
constexpr double kEdgeLineInsetM = 0.006;
constexpr double kCentreCircleM = 0.06;
constexpr double kCentreSpotM = 0.005;
constexpr double kGoalAreaDepthM = 0.08;
constexpr double kGoalAreaMarginM = 0.05;  // beyond each goal post, along y
constexpr double kRodBeyondWallsM = 0.25;  // rod length visible beyond the side walls, from above
constexpr int kBallOutline = 32;
constexpr int kMaxBlurSamples = 32;
constexpr double kPieceOverlapM = 0.0015;
constexpr double kMinGlassAlpha = 0.08;  // fainter than this through the glass: not drawn

// ---- config ----------------------------------------------------------------------------------

template <size_t N>
std::array<double, N> read_array(const Node& n, const std::string& key,
                                 const std::array<double, N>& fallback,
                                 const config::NumberCheck& check = {}) {
  const std::vector<double> v = n.numbers(key, check);
  if (v.empty() && !n.has(key)) return fallback;
  if (v.size() != N)
    n.fail(key, "must have " + std::to_string(N) + " numbers, got " + std::to_string(v.size()));
  std::array<double, N> out{};
  std::copy(v.begin(), v.end(), out.begin());
  return out;
}

Colour read_colour(const Node& n, const std::string& key, const Colour& fallback, bool grey) {
  if (!n.has(key)) {
    (void)n.number(key, 0);  // marks the key as known
    return fallback;
  }
  const bool list = n.raw()[key].IsSequence();
  if (grey) {
    if (list) n.fail(key, "must be one grey level (a number) for a grey camera, got a list");
    const double g = n.number(key, 0, in_range(0, 255));
    return {g, g, g};
  }
  if (!list) n.fail(key, "must be [b, g, r] for a bgr camera, got " + n.raw()[key].Scalar());
  return read_array<3>(n, key, fallback, in_range(0, 255));
}

Eigen::Vector3d vec(const std::array<double, 3>& a) {
  return {a[0], a[1], a[2]};
}

// ---- lens ------------------------------------------------------------------------------------

// The normalised radius at which the radial polynomial r (1 + k1 r^2 + k2 r^4 + k3 r^6) stops
// increasing: beyond it the lens model folds back and points there are not seen.
double monotonic_radius(const std::array<double, 5>& k) {
  for (double r = 0; r < 5; r += 1e-3) {
    const double r2 = r * r;
    if (1 + 3 * k[0] * r2 + 5 * k[1] * r2 * r2 + 7 * k[4] * r2 * r2 * r2 <= 0) return r;
  }
  return 5;
}

// Distorted -> undistorted normalised coordinates by Newton's method (OpenCV's fixed-point
// iteration converges too slowly at the corners of a wide lens).
bool undistort_normalised(double xd, double yd, const std::array<double, 5>& k, double* xo,
                          double* yo) {
  const double k1 = k[0], k2 = k[1], p1 = k[2], p2 = k[3], k3 = k[4];
  double x = xd, y = yd;
  for (int it = 0; it < 30; ++it) {
    const double r2 = x * x + y * y;
    const double radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
    const double dradial = k1 + 2 * k2 * r2 + 3 * k3 * r2 * r2;  // d radial / d r2
    const double fx = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x) - xd;
    const double fy = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y - yd;
    const double j00 = radial + 2 * x * x * dradial + 2 * p1 * y + 6 * p2 * x;
    const double j01 = 2 * x * y * dradial + 2 * p1 * x + 2 * p2 * y;
    const double j11 = radial + 2 * y * y * dradial + 6 * p1 * y + 2 * p2 * x;
    const double det = j00 * j11 - j01 * j01;
    if (std::abs(det) < 1e-12) return false;
    const double dx = (j11 * fx - j01 * fy) / det, dy = (j00 * fy - j01 * fx) / det;
    x -= dx;
    y -= dy;
    if (dx * dx + dy * dy < 1e-26) break;
  }
  const cv::Point2d back = distort_normalised({x, y}, k);
  if (std::hypot(back.x - xd, back.y - yd) > 1e-9) return false;
  *xo = x;
  *yo = y;
  return true;
}

// ---- polygons --------------------------------------------------------------------------------

double cross(const cv::Point2d& o, const cv::Point2d& a, const cv::Point2d& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// The convex hull of `pts` (monotone chain) as a polygon with its edge lines; false when it
// is degenerate.
bool make_polygon(cv::Point2d* pts, int count, ConvexPolygon* poly) {
  std::sort(pts, pts + count, [](const cv::Point2d& a, const cv::Point2d& b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
  });
  std::array<cv::Point2d, 2 * ConvexPolygon::kMax + 2> hull;
  int k = 0;
  for (int i = 0; i < count; ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (int i = count - 2, lower = k + 1; i >= 0; --i) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  const int n = k - 1;
  if (n < 3 || n > ConvexPolygon::kMax) return false;
  cv::Point2d centre(0, 0);
  for (int i = 0; i < n; ++i) centre += hull[i];
  centre *= 1.0 / n;
  poly->n = n;
  double r_in = 1e30, x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
  for (int i = 0; i < n; ++i) {
    const cv::Point2d a = hull[i], b = hull[i + 1];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len < 1e-12) return false;
    double nx = (b.y - a.y) / len, ny = -(b.x - a.x) / len;
    double c = -(nx * a.x + ny * a.y);
    if (nx * centre.x + ny * centre.y + c > 0) nx = -nx, ny = -ny, c = -c;
    poly->v[i] = a;
    poly->edge[i] = cv::Vec3f(nx, ny, c);
    r_in = std::min(r_in, -(nx * centre.x + ny * centre.y + c));
    x0 = std::min(x0, a.x), y0 = std::min(y0, a.y), x1 = std::max(x1, a.x), y1 = std::max(y1, a.y);
  }
  if (r_in <= 1e-6) return false;  // flat
  poly->bounds = cv::Rect2f(x0, y0, x1 - x0, y1 - y0);
  return true;
}

// Signed distance (approximately, exactly along the edges) from a pixel to the polygon.
inline float polygon_distance(const ConvexPolygon& p, float x, float y) {
  float d = -1e30f;
  for (int i = 0; i < p.n; ++i) {
    const cv::Vec3f& e = p.edge[i];
    d = std::max(d, e[0] * x + e[1] * y + e[2]);
  }
  return d;
}

// Visits the pixels of `clip` the polygon covers: full(y, x0, x1) for a run of fully covered
// pixels, edge(y, x, coverage) for one of the edge band, where coverage ramps from 1 to 0 over
// `feather` pixels across the edge (1: anti-aliasing, more: a soft edge). Row by row, the edge
// lines bound the span of any coverage and the span of full coverage, so only the pixels of
// the edge band need the distance.
template <class Full, class Edge>
void rasterise(const ConvexPolygon& p, float feather, const cv::Rect& clip, Full&& full,
               Edge&& edge) {
  const float half = 0.5f * feather;
  const int y0 = std::max(clip.y, static_cast<int>(std::ceil(p.bounds.y - half)));
  const int y1 = std::min(clip.y + clip.height - 1,
                          static_cast<int>(std::floor(p.bounds.y + p.bounds.height + half)));
  const float clip_x0 = clip.x, clip_x1 = clip.x + clip.width - 1;
  const float inv_feather = 1 / feather;
  for (int y = y0; y <= y1; ++y) {
    // Each edge a x + b y + c < t bounds x from one side; t = half: any cover, -half: full.
    float lo = clip_x0, hi = clip_x1, in_lo = clip_x0, in_hi = clip_x1;
    bool empty = false;
    for (int i = 0; i < p.n && !empty; ++i) {
      const cv::Vec3f& e = p.edge[i];
      const float k = e[1] * y + e[2];
      if (std::abs(e[0]) < 1e-6f) {
        if (k >= half) empty = true;
        if (k > -half) in_lo = 1e30f, in_hi = -1e30f;  // no full pixel on this row
        continue;
      }
      const float any = (half - k) / e[0], full = (-half - k) / e[0];
      if (e[0] > 0) {
        hi = std::min(hi, any);
        in_hi = std::min(in_hi, full);
      } else {
        lo = std::max(lo, any);
        in_lo = std::max(in_lo, full);
      }
    }
    if (empty) continue;
    const int x0 = static_cast<int>(std::ceil(lo)), x1 = static_cast<int>(std::floor(hi));
    const int f0 = std::max(x0, static_cast<int>(std::ceil(in_lo)));
    const int f1 = std::min(x1, static_cast<int>(std::floor(in_hi)));
    const auto band = [&](int from, int to) {
      for (int x = from; x <= to; ++x) {
        const float c = std::clamp(0.5f - polygon_distance(p, x, y) * inv_feather, 0.0f, 1.0f);
        if (c > 0) edge(y, x, c);
      }
    };
    if (f0 > f1) {
      band(x0, x1);
      continue;
    }
    band(x0, f0 - 1);
    full(y, f0, f1);
    band(f1 + 1, x1);
  }
}

// Blends a pixel of 1 or 3 channels toward `colour` (already lit) by k.
inline void blend(uint8_t* px, int channels, const float (&colour)[3], float k) {
  for (int c = 0; c < channels && c < 3; ++c) {
    const float v = px[c] + (colour[c] - px[c]) * k;
    px[c] = static_cast<uint8_t>(std::clamp(v + 0.5f, 0.0f, 255.0f));
  }
}

uint64_t mix64(uint64_t z) {  // splitmix64's finaliser
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Maps a uniform 16-bit number to a Gaussian sample of standard deviation sigma rounded to a
// whole grey level: each level n gets the share of the table that N(0, s) puts on [n - 0.5,
// n + 0.5). s = sqrt(sigma^2 - 1/12) so that the rounded samples have variance sigma^2.
std::vector<int8_t> rounded_gaussian_table(double sigma) {
  const double s = std::sqrt(std::max(sigma * sigma - 1.0 / 12, 0.25 * sigma * sigma));
  const auto cdf = [s](double x) { return 0.5 * std::erfc(-x / (s * std::sqrt(2.0))); };
  std::vector<int8_t> table(1 << 16);
  int level = -127;
  for (size_t i = 0; i < table.size(); ++i) {
    const double u = (i + 0.5) / table.size();
    while (level < 127 && cdf(level + 0.5) < u) ++level;
    table[i] = static_cast<int8_t>(level);
  }
  return table;
}

}  // namespace

// ---- config ----------------------------------------------------------------------------------

SimCameraConfig SimCameraConfig::below() {
  return SimCameraConfig{};
}

SimCameraConfig SimCameraConfig::above() {
  SimCameraConfig c;
  c.mount = Mount::Above;
  c.colour = ColourMode::Bgr;
  c.width = 1280;
  c.height = 720;
  c.latency_s = 0.008;
  c.horizontal_fov_rad = 1.20;
  c.distortion = {-0.08, 0.01, 0, 0, 0};
  c.position_m = {-0.15, 0.0, 1.10};
  c.target_m = {0, 0, 0};
  c.image_up = {0, 1, 0};
  c.noise_sigma = 2.5;
  c.vignetting = 0.20;
  c.light_gradient_per_m = {0.05, 0.05};
  c.light_spot_gain = 0.12;
  c.light_spot_m = {-0.10, 0.05};
  c.light_spot_radius_m = 0.40;
  c.field = {45, 135, 40};
  c.marking = {235, 235, 235};
  c.goal_area = {40, 120, 35};
  c.outside = {35, 35, 35};
  c.pocket = {10, 10, 10};
  c.ball = {30, 120, 220};  // orange, below 255 under the brightest light
  c.rod = {175, 175, 175};
  c.team = {{{40, 40, 200}, {190, 90, 30}}};  // home red, away blue
  return c;
}

Intrinsics SimCameraConfig::intrinsics() const {
  Intrinsics in;
  if (fx_px > 0) {
    in.width = width;
    in.height = height;
    in.fx = fx_px;
    in.fy = fy_px > 0 ? fy_px : fx_px;
    in.cx = 0.5 * (width - 1);
    in.cy = 0.5 * (height - 1);
  } else {
    in = Intrinsics::from_fov(width, height, horizontal_fov_rad);
  }
  in.distortion = distortion;
  return in;
}

CameraModel SimCameraConfig::camera_model() const {
  return CameraModel::look_at(intrinsics(), vec(position_m), vec(target_m), vec(image_up));
}

SimCameraConfig parse_sim_camera_config(const Node& n) {
  const std::string mount = n.choice("mount", "below", {"below", "above"});
  SimCameraConfig c = mount == "above" ? SimCameraConfig::above() : SimCameraConfig::below();
  const bool grey_default = c.colour == SimCameraConfig::ColourMode::Grey;
  const bool grey = n.choice("colour", grey_default ? "grey" : "bgr", {"grey", "bgr"}) == "grey";
  if (grey != grey_default) {
    // The other kind's colours: a grey camera gets grey levels, a bgr one colours.
    const SimCameraConfig other = grey ? SimCameraConfig::below() : SimCameraConfig::above();
    c.field = other.field, c.marking = other.marking, c.goal_area = other.goal_area;
    c.outside = other.outside, c.pocket = other.pocket, c.ball = other.ball, c.rod = other.rod;
    c.team = other.team;
  }
  c.colour = grey ? SimCameraConfig::ColourMode::Grey : SimCameraConfig::ColourMode::Bgr;

  c.width = n.integer("width", c.width, in_range(16, 8192));
  c.height = n.integer("height", c.height, in_range(16, 8192));
  c.fps = n.number("fps", c.fps, positive());
  c.exposure_s = n.number("exposure_s", c.exposure_s, all_of({non_negative(), at_most(1 / c.fps)}));
  c.latency_s = n.number("latency_s", c.latency_s, non_negative());

  const bool has_fov = n.has("horizontal_fov_rad");
  c.horizontal_fov_rad =
      n.number("horizontal_fov_rad", c.horizontal_fov_rad, all_of({positive(), at_most(3.1)}));
  if (n.has("fx_px") && has_fov)
    n.fail("fx_px", "give horizontal_fov_rad or fx_px (and fy_px), not both");
  if (n.has("fy_px") && !n.has("fx_px")) n.fail("fy_px", "needs fx_px");
  c.fx_px = n.number("fx_px", c.fx_px, positive());
  c.fy_px = n.number("fy_px", c.fy_px, positive());
  c.distortion = read_array<5>(n, "distortion", c.distortion);

  c.position_m = read_array<3>(n, "position_m", c.position_m);
  c.target_m = read_array<3>(n, "target_m", c.target_m);
  c.image_up = read_array<3>(n, "image_up", c.image_up);
  const Eigen::Vector3d axis = vec(c.target_m) - vec(c.position_m);
  if (axis.norm() < 1e-6) n.fail("target_m", "must differ from position_m");
  if (axis.normalized().cross(vec(c.image_up)).norm() < 1e-6)
    n.fail("image_up", "must not be zero or parallel to the optical axis (target_m - position_m)");
  if (c.mount == SimCameraConfig::Mount::Below && c.position_m[2] >= 0)
    n.fail("position_m", "a camera mounted below must be below the field (z < 0), got z = " +
                             format_number(c.position_m[2]));
  if (c.mount == SimCameraConfig::Mount::Above && c.position_m[2] <= 0)
    n.fail("position_m", "a camera mounted above must be above the field (z > 0), got z = " +
                             format_number(c.position_m[2]));

  c.noise_sigma = n.number("noise_sigma", c.noise_sigma, in_range(0, 30));
  c.noise_bank_frames = n.integer("noise_bank_frames", c.noise_bank_frames, in_range(1, 64));
  c.vignetting = n.number("vignetting", c.vignetting, all_of({non_negative(), at_most(0.95)}));
  const Node light = n.child("lighting");
  c.light_gradient_per_m = read_array<2>(light, "gradient_per_m", c.light_gradient_per_m);
  c.light_spot_gain = light.number("spot_gain", c.light_spot_gain, at_least(-0.9));
  c.light_spot_m = read_array<2>(light, "spot_m", c.light_spot_m);
  c.light_spot_radius_m = light.number("spot_radius_m", c.light_spot_radius_m, positive());
  light.finish();

  const Node col = n.child("colours");
  c.field = read_colour(col, "field", c.field, grey);
  c.marking = read_colour(col, "marking", c.marking, grey);
  c.goal_area = read_colour(col, "goal_area", c.goal_area, grey);
  c.outside = read_colour(col, "outside", c.outside, grey);
  c.pocket = read_colour(col, "pocket", c.pocket, grey);
  c.ball = read_colour(col, "ball", c.ball, grey);
  c.rod = read_colour(col, "rod", c.rod, grey);
  c.team[0] = read_colour(col, "home", c.team[0], grey);
  c.team[1] = read_colour(col, "away", c.team[1], grey);
  col.finish();

  c.rod_diameter_m = n.number("rod_diameter_m", c.rod_diameter_m, positive());
  c.figure_top_m = n.number("figure_top_m", c.figure_top_m, non_negative());
  const Node glass = n.child("glass");
  c.glass_fade_m = glass.number("fade_m", c.glass_fade_m, positive());
  c.glass_spread = glass.number("spread", c.glass_spread, non_negative());
  glass.finish();
  c.visible_min_fraction =
      n.number("visible_min_fraction", c.visible_min_fraction, all_of({positive(), at_most(1)}));
  c.seed = static_cast<uint64_t>(n.integer("seed", static_cast<int>(c.seed), non_negative()));
  n.finish();
  return c;
}

SimCameraConfig load_sim_camera_config(const std::string& file) {
  const Node root = Node::load_file(file);
  const Node camera = root.child("sim_camera");
  root.finish();
  return parse_sim_camera_config(camera);
}

// ---- camera ----------------------------------------------------------------------------------

SimCamera::SimCamera(const SimCameraConfig& config, const sim2d::TableModel& model)
    : config_(config),
      model_(model),
      camera_(config.camera_model()),
      channels_(config.colour == SimCameraConfig::ColourMode::Bgr ? 3 : 1),
      max_radius_(monotonic_radius(config.distortion)) {
  build_background();
  if (config_.noise_sigma > 0) fill_noise_bank();
  pieces_.reserve(model_.figure_count() * 5);
  ball_polys_.reserve(kMaxBlurSamples);
}

void SimCamera::fill_noise_bank() {
  const std::vector<int8_t> table = rounded_gaussian_table(config_.noise_sigma);
  noise_.resize(background_.total() * channels_ * config_.noise_bank_frames);
  uint64_t state = mix64(config_.seed ^ 0x6e6f697365ULL);
  size_t i = 0;
  while (i < noise_.size()) {
    state += 0x9e3779b97f4a7c15ULL;  // splitmix64: four 16-bit draws per step
    uint64_t bits = mix64(state);
    for (int k = 0; k < 4 && i < noise_.size(); ++k, bits >>= 16)
      noise_[i++] = table[bits & 0xffff];
  }
}

int SimCamera::type() const {
  return channels_ == 3 ? CV_8UC3 : CV_8UC1;
}

bool SimCamera::project(const Eigen::Vector3d& p, cv::Point2d* pixel) const {
  const Eigen::Vector3d c = camera_.to_camera(p);
  if (c.z() <= 1e-6) return false;
  const double r2 = (c.x() * c.x() + c.y() * c.y()) / (c.z() * c.z());
  if (r2 >= max_radius_ * max_radius_) return false;
  return camera_.project(p, pixel);
}

bool SimCamera::behind_rods(double z_m) const {
  const double r = 0.5 * config_.rod_diameter_m, h = model_.axis_height_m;
  return camera_.position().z() > h ? z_m < h - r : z_m > h + r;
}

double SimCamera::glass_alpha(double height_m) const {
  return std::exp(-std::max(height_m, 0.0) / config_.glass_fade_m);
}

double SimCamera::glass_feather_px(double height_m, double depth_m) const {
  const double blur_m = 2 * config_.glass_spread * std::max(height_m, 0.0);
  return std::max(1.0, blur_m * camera_.intrinsics().fx / depth_m);
}

void SimCamera::build_background() {
  const Intrinsics& in = camera_.intrinsics();
  const int w = in.width, h = in.height;
  const Eigen::Matrix3d rt = camera_.rotation().transpose();
  const Eigen::Vector3d pos = camera_.position();
  const bool below = config_.mount == SimCameraConfig::Mount::Below;

  // Each pixel's viewing ray (unit, table frame; zero where the lens model does not reach).
  // Undistorting is the costly part: exactly on a grid of nodes, bilinearly between them (the
  // inverse lens map is smooth: at 4 px spacing the error is ~0.02 px in the corners of the
  // default wide lens, far less elsewhere).
  constexpr int kStep = 4;
  const int gw_nodes = (w + kStep - 2) / kStep + 1, gh_nodes = (h + kStep - 2) / kStep + 1;
  cv::Mat nodes(gh_nodes, gw_nodes, CV_64FC2);
  cv::Mat node_ok(gh_nodes, gw_nodes, CV_8U);
  for (int j = 0; j < gh_nodes; ++j)
    for (int i = 0; i < gw_nodes; ++i) {
      const double u = std::min(i * kStep, w - 1), v = std::min(j * kStep, h - 1);
      double xn = 0, yn = 0;
      const bool ok =
          undistort_normalised((u - in.cx) / in.fx, (v - in.cy) / in.fy, in.distortion, &xn, &yn) &&
          xn * xn + yn * yn < max_radius_ * max_radius_;
      nodes.at<cv::Vec2d>(j, i) = cv::Vec2d(xn, yn);
      node_ok.at<uint8_t>(j, i) = ok;
    }
  cv::Mat rays(h, w, CV_32FC3, cv::Scalar::all(0));
  for (int v = 0; v < h; ++v) {
    const int j = std::min(v / kStep, gh_nodes - 2);
    const double v0 = j * kStep, v1 = std::min((j + 1) * kStep, h - 1);
    const double fv = v1 > v0 ? (v - v0) / (v1 - v0) : 0;
    cv::Vec3f* row = rays.ptr<cv::Vec3f>(v);
    for (int u = 0; u < w; ++u) {
      const int i = std::min(u / kStep, gw_nodes - 2);
      if (!node_ok.at<uint8_t>(j, i) || !node_ok.at<uint8_t>(j, i + 1) ||
          !node_ok.at<uint8_t>(j + 1, i) || !node_ok.at<uint8_t>(j + 1, i + 1))
        continue;
      const double u0 = i * kStep, u1 = std::min((i + 1) * kStep, w - 1);
      const double fu = u1 > u0 ? (u - u0) / (u1 - u0) : 0;
      const cv::Vec2d n =
          (1 - fv) * ((1 - fu) * nodes.at<cv::Vec2d>(j, i) + fu * nodes.at<cv::Vec2d>(j, i + 1)) +
          fv * ((1 - fu) * nodes.at<cv::Vec2d>(j + 1, i) + fu * nodes.at<cv::Vec2d>(j + 1, i + 1));
      const Eigen::Vector3d ray = (rt * Eigen::Vector3d(n[0], n[1], 1)).normalized();
      row[u] = cv::Vec3f(ray.x(), ray.y(), ray.z());
    }
  }
  // The angle between neighbouring rays: a pixel's footprint is this times the distance.
  const auto pixel_angle = [&](int u, int v) {
    const cv::Vec3f a = rays.at<cv::Vec3f>(v, u);
    const cv::Vec3f b = rays.at<cv::Vec3f>(v, u + (u + 1 < w ? 1 : -1));
    const cv::Vec3f c = rays.at<cv::Vec3f>(v + (v + 1 < h ? 1 : -1), u);
    const double da = cv::norm(b), dc = cv::norm(c);
    if (da == 0 || dc == 0) return 1 / in.fx;
    return 0.5 * (cv::norm(a - b) + cv::norm(a - c));
  };

  const double hl = model_.half_length_m, hw = model_.half_width_m;
  const double gw = model_.goal_half_width_m, gd = model_.goal_depth_m;
  const double rod_r = 0.5 * config_.rod_diameter_m, rod_z = model_.axis_height_m;
  const double rod_y_end = below ? hw : hw + kRodBeyondWallsM;
  // From below the rods are shadows through the glass; from above, lit cylinders.
  const double rod_alpha = below ? glass_alpha(rod_z - rod_r) : 1.0;
  const double rod_blur_m = below ? 2 * config_.glass_spread * (rod_z - rod_r) : 0.0;
  const double rc2 = std::max(in.cx * in.cx, (w - 1 - in.cx) * (w - 1 - in.cx)) +
                     std::max(in.cy * in.cy, (h - 1 - in.cy) * (h - 1 - in.cy));
  const double spot_r2 = config_.light_spot_radius_m * config_.light_spot_radius_m;

  const auto lerp = [](Colour& a, const Colour& b, double t) {
    for (int c = 0; c < 3; ++c) a[c] += (b[c] - a[c]) * t;
  };
  // Signed distance to an axis-aligned box centred at (cx, 0).
  const auto box_distance = [](double x, double y, double cx, double hx, double hy) {
    const double qx = std::abs(x - cx) - hx, qy = std::abs(y) - hy;
    const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0);
    return std::sqrt(ox * ox + oy * oy) + std::min(std::max(qx, qy), 0.0);
  };

  gain_.create(h, w, CV_32F);
  rod_alpha_ = cv::Mat(h, w, CV_32F, cv::Scalar(0));
  background_.create(h, w, type());
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const cv::Vec3f rf = rays.at<cv::Vec3f>(v, u);
      const Eigen::Vector3d d(rf[0], rf[1], rf[2]);
      const double du = u - in.cx, dv = v - in.cy;
      double gain = 1 - config_.vignetting * (du * du + dv * dv) / rc2;
      Colour c = config_.outside;
      const double angle = d.squaredNorm() > 0 ? pixel_angle(u, v) : 0;
      const double t_plane = std::abs(d.z()) > 1e-12 ? -pos.z() / d.z() : -1;
      if (d.squaredNorm() > 0 && t_plane > 0) {
        // The field plane, anti-aliased over the pixel's footprint on it.
        const double x = pos.x() + t_plane * d.x(), y = pos.y() + t_plane * d.y();
        const double s = std::max(t_plane * angle / std::sqrt(std::abs(d.z())), 1e-6);
        const auto cover = [s](double inside_m) {
          return std::clamp(0.5 + inside_m / s, 0.0, 1.0);
        };
        const double ax = std::abs(x), ay = std::abs(y);
        lerp(c, config_.pocket, cover(std::min({ax - hl, hl + gd - ax, gw - ay})));
        const double in_field = std::min(hl - ax, hw - ay);
        const double field_cover = cover(in_field);
        lerp(c, config_.field, field_cover);
        const double area_half_y = gw + kGoalAreaMarginM;
        lerp(c, config_.goal_area,
             field_cover * cover(std::min(ax - (hl - kGoalAreaDepthM), area_half_y - ay)));
        const double r = std::sqrt(x * x + y * y);
        double line = std::abs(in_field - kEdgeLineInsetM) - kEdgeLineHalfWidthM;
        line = std::min(line, ax - kLineHalfWidthM);
        line = std::min(line, std::abs(r - kCentreCircleM) - kLineHalfWidthM);
        line = std::min(line, r - kCentreSpotM);
        line = std::min(line, std::abs(box_distance(ax, y, hl - 0.5 * kGoalAreaDepthM,
                                                    0.5 * kGoalAreaDepthM, area_half_y)) -
                                  kLineHalfWidthM);
        lerp(c, config_.marking, field_cover * cover(-line));
        const double sx = x - config_.light_spot_m[0], sy = y - config_.light_spot_m[1];
        gain *= 1 + config_.light_gradient_per_m[0] * x + config_.light_gradient_per_m[1] * y +
                config_.light_spot_gain * std::exp(-(sx * sx + sy * sy) / (2 * spot_r2));
      }
      // The rods (static in the image: a cylinder looks the same at any lateral position and
      // angle): the distance from the ray to each rod's axis against the radius.
      double alpha = 0, shade = 1;
      const double across = d.x() * d.x() + d.z() * d.z();  // the ray's part across the rods
      const double inv_across = across > 1e-12 ? 1 / across : 0;
      const double inv_norm = std::sqrt(inv_across);
      for (const sim2d::RodModel& rod : model_.rods) {
        if (inv_across == 0) break;
        const double wx = rod.x_m - pos.x(), wz = rod_z - pos.z();
        // Along the ray to its closest point to the rod's axis.
        const double t = (wx * d.x() + wz * d.z()) * inv_across;
        if (t <= 0) continue;
        const double dist = std::abs(wz * d.x() - wx * d.z()) * inv_norm;
        if (dist > rod_r + rod_blur_m + 1e-3) continue;
        if (std::abs(pos.y() + t * d.y()) > rod_y_end) continue;
        const double width = std::max(t * angle, rod_blur_m);
        const double a = rod_alpha * std::clamp(0.5 + (rod_r - dist) / width, 0.0, 1.0);
        if (a > alpha) {
          alpha = a;
          const double q = std::min(dist / rod_r, 1.0);
          shade = below ? 1 : 1 - 0.35 * q * q;
        }
      }
      rod_alpha_.at<float>(v, u) = static_cast<float>(alpha);
      gain = std::max(gain, 0.0);
      gain_.at<float>(v, u) = static_cast<float>(gain);
      uint8_t* px = background_.ptr<uint8_t>(v) + u * channels_;
      for (int k = 0; k < channels_; ++k)
        px[k] = cv::saturate_cast<uint8_t>((c[k] * (1 - alpha) + config_.rod[k] * shade * alpha) *
                                           gain);
    }
  }
}

bool SimCamera::ball_polygon(double x, double y, ConvexPolygon* poly) const {
  // The silhouette of a sphere is the circle where the rays from the optical centre touch it.
  const double r = model_.ball_radius_m;
  const Eigen::Vector3d s(x, y, r);
  const Eigen::Vector3d to_ball = s - camera_.position();
  const double d = to_ball.norm();
  if (d <= 1.01 * r) return false;
  const Eigen::Vector3d u = to_ball / d;
  const Eigen::Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
  const Eigen::Vector3d centre = s - (r * r / d) * u;
  const double radius = r * std::sqrt(1 - r * r / (d * d));
  std::array<cv::Point2d, kBallOutline> pts;
  for (int i = 0; i < kBallOutline; ++i) {
    const double a = 2 * M_PI * i / kBallOutline;
    if (!project(centre + radius * (std::cos(a) * e1 + std::sin(a) * e2), &pts[i])) return false;
  }
  return make_polygon(pts.data(), kBallOutline, poly);
}

// Removes the pieces of one figure (from `first` on) that a nearer opaque piece of it covers
// entirely: from above, a hanging figure's head hides most of its leg.
void SimCamera::drop_hidden_pieces(std::vector<Piece>& pieces, size_t first) {
  const auto covers = [](const Piece& near, const Piece& far) {
    if (near.depth_m >= far.depth_m || near.alpha < 1 || near.feather_px > 1) return false;
    if (near.behind_rods && !far.behind_rods) return false;
    for (int i = 0; i < far.poly.n; ++i)
      if (polygon_distance(near.poly, far.poly.v[i].x, far.poly.v[i].y) > -1.0f) return false;
    return true;
  };
  uint32_t hidden = 0;  // a figure has at most 6 pieces
  for (size_t i = first; i < pieces.size(); ++i)
    for (size_t j = first; j < pieces.size(); ++j)
      if (j != i && covers(pieces[j], pieces[i])) hidden |= 1u << (i - first);
  size_t keep = first;
  for (size_t i = first; i < pieces.size(); ++i)
    if (!(hidden & (1u << (i - first)))) pieces[keep++] = pieces[i];
  pieces.resize(keep);
}

// Whether a figure whose axis point is `figure` can be anywhere between the camera and the
// ball centred at `ball`: its bounding sphere against the segment from the optical centre.
bool SimCamera::near_sight_line(const Eigen::Vector3d& ball, const Eigen::Vector3d& figure) const {
  const double reach = std::max(model_.foot_length_m, config_.figure_top_m) +
                       model_.foot_half_width_m + model_.foot_half_thickness_m;
  const Eigen::Vector3d c = camera_.position(), seg = ball - c;
  const double t = std::clamp((figure - c).dot(seg) / seg.squaredNorm(), 0.0, 1.0);
  return (c + t * seg - figure).norm() <= reach + model_.ball_radius_m;
}

void SimCamera::collect_pieces(const sim2d::TableState& state, std::vector<Piece>& pieces,
                               const Eigen::Vector3d* only_in_front_of) const {
  pieces.clear();
  const bool below = config_.mount == SimCameraConfig::Mount::Below;
  const double h = model_.axis_height_m, len = model_.foot_length_m;
  const double hy = model_.foot_half_width_m, ht = model_.foot_half_thickness_m;
  // Along the figure from its top (beyond the axis) to the toe; the foot in quarters so that
  // depth order and, from below, fading work piece by piece.
  const double breaks[] = {-config_.figure_top_m, 0, 0.25 * len, 0.5 * len, 0.75 * len, len};
  const cv::Rect2f image(-0.5f, -0.5f, config_.width, config_.height);
  for (int f = 0; f < model_.figure_count(); ++f) {
    const sim2d::FigureModel& fig = model_.figures[f];
    const double x0 = model_.rods[fig.rod].x_m + fig.x_offset_m;
    const double y0 = sim2d::figure_y(model_, state, f);
    const double th = sim2d::figure_angle(model_, state, f);
    const double dx = std::sin(th), dz = -std::cos(th);  // axis -> toe
    const double nx = std::cos(th), nz = std::sin(th);   // across the foot's thickness
    if (only_in_front_of && !near_sight_line(*only_in_front_of, {x0, y0, h})) continue;
    const size_t first_piece = pieces.size();
    const int last = static_cast<int>(std::size(breaks)) - 1;
    for (int i = 0; i < last; ++i) {
      if (breaks[i + 1] - breaks[i] <= 0) continue;
      // Neighbouring pieces overlap a little so that their anti-aliased edges leave no seam.
      const double from = breaks[i] - (i > 0 ? kPieceOverlapM : 0);
      const double to = breaks[i + 1] + (i + 1 < last ? kPieceOverlapM : 0);
      std::array<cv::Point2d, 8> pts;
      bool ok = true;
      double z_min = 1e9;
      int k = 0;
      for (const double s : {from, to})
        for (const double t : {-ht, ht}) {
          const double px = x0 + s * dx + t * nx, pz = h + s * dz + t * nz;
          z_min = std::min(z_min, pz);
          for (const double yy : {-hy, hy}) ok = ok && project({px, y0 + yy, pz}, &pts[k++]);
        }
      if (!ok) continue;
      const double sm = 0.5 * (breaks[i] + breaks[i + 1]);
      const Eigen::Vector3d mid(x0 + sm * dx, y0, h + sm * dz);
      Piece piece;
      piece.depth_m = static_cast<float>((mid - camera_.position()).norm());
      piece.alpha = below ? glass_alpha(z_min) : 1.0f;
      if (piece.alpha < kMinGlassAlpha) continue;
      piece.feather_px = below ? glass_feather_px(z_min, piece.depth_m) : 1.0f;
      if (!make_polygon(pts.data(), 8, &piece.poly)) continue;
      if ((piece.poly.bounds & image).empty()) continue;
      piece.colour = config_.team[model_.rods[fig.rod].side];
      // The figure's body around its axis encloses the rod: only pieces clear of the rod can
      // be behind it.
      piece.behind_rods = from >= 0.5 * config_.rod_diameter_m && behind_rods(mid.z());
      pieces.push_back(piece);
    }
    drop_hidden_pieces(pieces, first_piece);
  }
  // Painter's order: farthest first.
  std::sort(pieces.begin(), pieces.end(),
            [](const Piece& a, const Piece& b) { return a.depth_m > b.depth_m; });
}

void SimCamera::paint(const Piece& piece, cv::Mat& out) const {
  const cv::Rect image(0, 0, out.cols, out.rows);
  const float colour[3] = {static_cast<float>(piece.colour[0]), static_cast<float>(piece.colour[1]),
                           static_cast<float>(piece.colour[2])};
  const int ch = channels_;
  const auto edge = [&](int y, int x, float cover) {
    float k = piece.alpha * cover;
    if (piece.behind_rods) k *= 1 - rod_alpha_.ptr<float>(y)[x];
    const float g = gain_.ptr<float>(y)[x];
    const float lit[3] = {colour[0] * g, colour[1] * g, colour[2] * g};
    blend(out.ptr<uint8_t>(y) + x * ch, ch, lit, k);
  };
  const auto full = [&](int y, int x0, int x1) {
    const float* g = gain_.ptr<float>(y);
    const float* rod = rod_alpha_.ptr<float>(y);
    uint8_t* px = out.ptr<uint8_t>(y);
    for (int x = x0; x <= x1; ++x) {
      const float k = piece.behind_rods ? piece.alpha * (1 - rod[x]) : piece.alpha;
      uint8_t* p = px + x * ch;
      if (k >= 1) {  // opaque here: the lit colour replaces the pixel
        for (int c = 0; c < ch && c < 3; ++c)
          p[c] = static_cast<uint8_t>(std::min(colour[c] * g[x] + 0.5f, 255.0f));
      } else {
        const float lit[3] = {colour[0] * g[x], colour[1] * g[x], colour[2] * g[x]};
        blend(p, ch, lit, k);
      }
    }
  };
  rasterise(piece.poly, piece.feather_px, image, full, edge);
}

void SimCamera::paint_ball(const sim2d::TableState& state, cv::Mat& out) {
  const sim2d::BallState& b = state.ball;
  const double e = config_.exposure_s;
  // Samples spread evenly over the exposure, about two per pixel of travel.
  int samples = 1;
  cv::Point2d start, end;
  if (e > 0 && (b.vx_mps != 0 || b.vy_mps != 0) &&
      project({b.x_m - b.vx_mps * e, b.y_m - b.vy_mps * e, model_.ball_radius_m}, &start) &&
      project({b.x_m, b.y_m, model_.ball_radius_m}, &end)) {
    const double streak_px = std::hypot(end.x - start.x, end.y - start.y);
    samples = std::clamp(static_cast<int>(std::ceil(2 * streak_px)) + 1, 1, kMaxBlurSamples);
  }
  ball_polys_.clear();
  cv::Rect2f bounds;
  for (int k = 0; k < samples; ++k) {
    const double back = samples == 1 ? 0 : e * (1 - (k + 0.5) / samples);
    ConvexPolygon poly;
    if (!ball_polygon(b.x_m - b.vx_mps * back, b.y_m - b.vy_mps * back, &poly)) continue;
    bounds = ball_polys_.empty() ? poly.bounds : (bounds | poly.bounds);
    ball_polys_.push_back(poly);
  }
  if (ball_polys_.empty()) return;
  const cv::Rect region = cv::Rect(static_cast<int>(std::floor(bounds.x)) - 1,
                                   static_cast<int>(std::floor(bounds.y)) - 1,
                                   static_cast<int>(std::ceil(bounds.width)) + 3,
                                   static_cast<int>(std::ceil(bounds.height)) + 3) &
                          cv::Rect(0, 0, out.cols, out.rows);
  if (region.empty()) return;
  ball_cover_.create(region.height, region.width, CV_32F);
  ball_cover_.setTo(0);
  const float weight = 1.0f / static_cast<float>(ball_polys_.size());
  for (const ConvexPolygon& poly : ball_polys_)
    rasterise(
        poly, 1.0f, region,
        [&](int y, int x0, int x1) {
          float* row = ball_cover_.ptr<float>(y - region.y) - region.x;
          for (int x = x0; x <= x1; ++x) row[x] += weight;
        },
        [&](int y, int x, float cover) {
          ball_cover_.ptr<float>(y - region.y)[x - region.x] += weight * cover;
        });
  const bool hidden_by_rods = behind_rods(model_.ball_radius_m);
  for (int y = region.y; y < region.y + region.height; ++y) {
    const float* cover = ball_cover_.ptr<float>(y - region.y);
    uint8_t* row = out.ptr<uint8_t>(y);
    for (int x = region.x; x < region.x + region.width; ++x) {
      float k = cover[x - region.x];
      if (k <= 0) continue;
      if (hidden_by_rods) k *= 1 - rod_alpha_.at<float>(y, x);
      const float g = gain_.at<float>(y, x);
      const float lit[3] = {static_cast<float>(config_.ball[0]) * g,
                            static_cast<float>(config_.ball[1]) * g,
                            static_cast<float>(config_.ball[2]) * g};
      blend(row + x * channels_, channels_, lit, std::min(k, 1.0f));
    }
  }
}

void SimCamera::add_noise(int64_t frame_index, cv::Mat& out) const {
  if (noise_.empty()) return;
  const size_t n = out.total() * channels_;
  // A seeded offset into the bank: any shift gives other samples at every pixel.
  const size_t offsets = noise_.size() - n + 1;
  const size_t offset =
      mix64(config_.seed * 0x9e3779b97f4a7c15ULL + static_cast<uint64_t>(frame_index)) % offsets;
  uint8_t* p = out.ptr<uint8_t>();
  const int8_t* q = noise_.data() + offset;
  size_t i = 0;
#if CV_SIMD128
  // Saturating signed add around 128: sat(p - 128 + q) + 128 = sat(p + q) on [0, 255].
  const cv::v_uint8x16 bias = cv::v_setall_u8(0x80);
  for (; i + 16 <= n; i += 16) {
    const cv::v_int8x16 a = cv::v_reinterpret_as_s8(cv::v_load(p + i) ^ bias);
    const cv::v_int8x16 s = a + cv::v_load(q + i);
    cv::v_store(p + i, cv::v_reinterpret_as_u8(s) ^ bias);
  }
#endif
  for (; i < n; ++i) p[i] = static_cast<uint8_t>(std::clamp(p[i] + q[i], 0, 255));
}

void SimCamera::render(const sim2d::TableState& state, cv::Mat& out) {
  out.create(config_.height, config_.width, type());
  background_.copyTo(out);
  collect_pieces(state, pieces_);
  const sim2d::BallState& b = state.ball;
  const double ball_depth =
      b.in_play ? (Eigen::Vector3d(b.x_m, b.y_m, model_.ball_radius_m) - camera_.position()).norm()
                : -1;
  size_t i = 0;
  for (; i < pieces_.size() && pieces_[i].depth_m > ball_depth; ++i) paint(pieces_[i], out);
  if (b.in_play) paint_ball(state, out);
  for (; i < pieces_.size(); ++i) paint(pieces_[i], out);
  add_noise(frame_info(state).index, out);
}

SimCamera::Truth SimCamera::truth(const sim2d::TableState& state) const {
  Truth t;
  const sim2d::BallState& b = state.ball;
  const Eigen::Vector3d centre(b.x_m, b.y_m, model_.ball_radius_m);
  if (!project(centre, &t.ball_px)) return t;
  ConvexPolygon ball;
  if (!b.in_play || !ball_polygon(b.x_m, b.y_m, &ball)) return t;
  std::vector<Piece> pieces;
  collect_pieces(state, pieces, &centre);
  const double depth = (centre - camera_.position()).norm();
  const bool hidden_by_rods = behind_rods(model_.ball_radius_m);
  // Sample the silhouette on a grid: a point counts by how much of it shows through the nearer
  // figure pieces and rods, and not at all outside the image.
  constexpr int kGrid = 24;
  double seen = 0;
  int inside = 0;
  for (int j = 0; j < kGrid; ++j) {
    for (int i = 0; i < kGrid; ++i) {
      const float x = ball.bounds.x + (i + 0.5f) * ball.bounds.width / kGrid;
      const float y = ball.bounds.y + (j + 0.5f) * ball.bounds.height / kGrid;
      if (polygon_distance(ball, x, y) > 0) continue;
      ++inside;
      const int px = static_cast<int>(std::lround(x)), py = static_cast<int>(std::lround(y));
      if (px < 0 || py < 0 || px >= config_.width || py >= config_.height) continue;
      double w = hidden_by_rods ? 1 - rod_alpha_.at<float>(py, px) : 1.0;
      for (const Piece& p : pieces)
        if (p.depth_m < depth && polygon_distance(p.poly, x, y) <= 0) w *= 1 - p.alpha;
      seen += w;
    }
  }
  t.visible_fraction = inside ? seen / inside : 0;
  t.visible = t.visible_fraction >= config_.visible_min_fraction;
  return t;
}

SimCamera::FrameInfo SimCamera::frame_info(const sim2d::TableState& state) const {
  FrameInfo info;
  info.index = std::llround(state.time_s * config_.fps);
  info.capture_time_s = state.time_s;
  info.exposure_s = config_.exposure_s;
  info.delivery_time_s = state.time_s + config_.latency_s;
  return info;
}

}  // namespace foos::vision

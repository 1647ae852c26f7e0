// The simulated camera: what a camera below the glass (grey) or above the table (colour) sees
// of a sim2d table state, with perspective, lens distortion, motion blur, uneven lighting,
// occlusion and sensor noise, fast enough to run at 200 fps inside the simulator.
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "foos/config/yaml_config.h"
#include "foos/sim2d/table_model.h"
#include "foos/sim2d/table_state.h"
#include "foos/vision/camera.h"

namespace foos::vision {

// BGR levels 0-255; a grey camera uses the first entry (the loader fills all three).
using Colour = std::array<double, 3>;

struct SimCameraConfig {
  enum class Mount { Below, Above };
  enum class ColourMode { Grey, Bgr };  // CV_8UC1 or CV_8UC3

  Mount mount = Mount::Below;
  ColourMode colour = ColourMode::Grey;
  int width = 640, height = 480;  // pixels
  double fps = 200;
  double exposure_s = 0.002;  // shutter open time ending at the frame's time stamp
  double latency_s = 0.003;   // capture (exposure end) to delivery, for the frame's metadata

  // Lens: horizontal_fov_rad unless fx_px > 0 (then fy_px, default fx_px; principal point at
  // the image centre).
  double horizontal_fov_rad = 1.45;
  double fx_px = 0, fy_px = 0;
  std::array<double, 5> distortion{-0.17, 0.025, 0, 0, 0};  // OpenCV k1, k2, p1, p2, k3

  // Mounting pose in the table frame (CameraModel::look_at).
  std::array<double, 3> position_m{0.04, -0.03, -0.70};
  std::array<double, 3> target_m{0, 0, 0};
  std::array<double, 3> image_up{0, -1, 0};

  double noise_sigma = 2.0;   // Gaussian sensor noise, grey levels
  int noise_bank_frames = 8;  // pre-generated noise images a frame picks from
  // Lens vignetting: gain 1 - vignetting * (r / r_corner)^2, r from the principal point.
  double vignetting = 0.25;
  // Illumination over the field (table frame): 1 + gradient . (x, y) + spot_gain * exp(-d^2 /
  // (2 spot_radius^2)), d the distance to spot_m.
  std::array<double, 2> light_gradient_per_m{0.08, -0.05};
  double light_spot_gain = 0.10;
  std::array<double, 2> light_spot_m{0.15, 0.10};
  double light_spot_radius_m = 0.35;

  // Appearance.
  Colour field{110, 110, 110};
  Colour marking{160, 160, 160};  // centre line and circle, goal areas, field edge
  Colour goal_area{96, 96, 96};   // inside the goal-area boxes
  Colour outside{40, 40, 40};     // frame and walls beyond the field
  Colour pocket{15, 15, 15};      // the goal pockets
  Colour ball{215, 215, 215};     // below 255 under the brightest light: no clipping
  Colour rod{30, 30, 30};
  std::array<Colour, sim2d::kSides> team{{{20, 20, 20}, {20, 20, 20}}};  // home, away figures
  double rod_diameter_m = 0.016;
  double figure_top_m = 0.035;  // how far a figure's body reaches beyond its rod axis
  // Seen through the glass (mount below): an object h above the glass keeps exp(-h / fade)
  // of its contrast and is blurred over spread * h (metres) either side.
  double glass_fade_m = 0.02;
  double glass_spread = 0.25;

  double visible_min_fraction = 0.5;  // Truth::visible needs this much of the ball unoccluded
  uint64_t seed = 1;

  // The default below-the-glass grey camera and the above-the-table colour camera.
  static SimCameraConfig below();
  static SimCameraConfig above();

  Intrinsics intrinsics() const;
  CameraModel camera_model() const;
};

// Reads a camera file (keys under `sim_camera:`) over the defaults of its mount. Every key is
// checked; an error is a config::ConfigError naming file, key path and reason.
SimCameraConfig load_sim_camera_config(const std::string& file);
SimCameraConfig parse_sim_camera_config(const config::Node& sim_camera_node);

namespace detail {
// A convex polygon in pixels with its edge lines (a x + b y + c is the signed distance, > 0
// outside): the shape every object of the simulated camera is painted as.
struct ConvexPolygon {
  static constexpr int kMax = 40;
  int n = 0;
  std::array<cv::Point2f, kMax> v;
  std::array<cv::Vec3f, kMax> edge;
  cv::Rect2f bounds;
};
}  // namespace detail

class SimCamera {
 public:
  explicit SimCamera(const SimCameraConfig& config, const sim2d::TableModel& model);

  const CameraModel& camera() const { return camera_; }
  const SimCameraConfig& config() const { return config_; }
  int type() const;  // CV_8UC1 or CV_8UC3

  // Renders the frame whose exposure ends at state.time_s; the ball's velocity in the state
  // draws its motion blur. `out` is reused when it has the right size and type. The noise is a
  // function of (seed, frame index), so the same state renders the same image.
  void render(const sim2d::TableState& state, cv::Mat& out);
  // The empty table (no ball, no figures, no noise) as this camera sees it.
  cv::Mat background() const { return background_.clone(); }

  // The ball centre's true pixel (distorted) and how much of it the camera sees (inside the
  // image, not hidden by a figure or rod), at the end of the exposure.
  struct Truth {
    cv::Point2d ball_px;
    bool visible = false;
    double visible_fraction = 0;
  };
  Truth truth(const sim2d::TableState& state) const;

  // What a frame's metadata carries.
  struct FrameInfo {
    int64_t index;          // round(time * fps)
    double capture_time_s;  // end of exposure (the state's time)
    double exposure_s;
    double delivery_time_s;  // capture_time_s + latency_s
  };
  FrameInfo frame_info(const sim2d::TableState& state) const;

 private:
  // One flat piece of a figure, projected.
  struct Piece {
    detail::ConvexPolygon poly;
    float depth_m;     // camera to the piece's centre
    float alpha;       // opacity
    float feather_px;  // edge softness
    Colour colour;
    bool behind_rods;  // the rod layer is nearer the camera
  };
  bool project(const Eigen::Vector3d& p_table, cv::Point2d* pixel) const;
  void build_background();
  void fill_noise_bank();
  static void drop_hidden_pieces(std::vector<Piece>& pieces, size_t first);
  // Every figure's pieces, far to near; with only_in_front_of, only the figures that can be
  // between the camera and a ball centred there.
  void collect_pieces(const sim2d::TableState& state, std::vector<Piece>& pieces,
                      const Eigen::Vector3d* only_in_front_of = nullptr) const;
  bool near_sight_line(const Eigen::Vector3d& ball, const Eigen::Vector3d& figure) const;
  bool behind_rods(double z_m) const;
  bool ball_polygon(double x, double y, detail::ConvexPolygon* poly) const;
  double glass_alpha(double height_m) const;
  double glass_feather_px(double height_m, double depth_m) const;
  void paint(const Piece& piece, cv::Mat& out) const;
  void paint_ball(const sim2d::TableState& state, cv::Mat& out);
  void add_noise(int64_t frame_index, cv::Mat& out) const;

  SimCameraConfig config_;
  sim2d::TableModel model_;
  CameraModel camera_;
  int channels_;
  double max_radius_;          // normalised radius where the lens polynomial stops being monotonic
  cv::Mat background_;         // CV_8UC1/3
  cv::Mat gain_;               // CV_32F: vignetting x illumination
  cv::Mat rod_alpha_;          // CV_32F: rod layer opacity
  std::vector<int8_t> noise_;  // noise_bank_frames images, back to back
  std::vector<Piece> pieces_;  // per-frame scratch
  cv::Mat ball_cover_;         // per-frame scratch, CV_32F
  std::vector<detail::ConvexPolygon> ball_polys_;
};

}  // namespace foos::vision

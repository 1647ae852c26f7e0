// What the vision library knows of a real (or simulated) camera: its intrinsics and lens
// distortion, from a checkerboard (cv::calibrateCamera), and the plane the ball's centre moves
// in, from four or more known points (field corners, or ArUco markers at known places) as a
// homography from undistorted pixels to table metres. Saved to and loaded from a YAML file
// (format in vision/README.md); `foos vision calibrate` makes one.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "foos/vision/camera.h"

namespace foos::vision {

struct Calibration {
  Intrinsics intrinsics;
  // Undistorted pixel (u, v, 1) -> table (x, y, 1) on the plane z = plane_z_m, up to a scale
  // that is positive for pixels whose ray meets the plane in front of the camera.
  cv::Matx33d homography = cv::Matx33d::eye();
  double plane_z_m = 0.0175;       // the ball's centre height (radius) by default
  double reprojection_rms_px = 0;  // of the intrinsics fit, 0 if not fitted
  double plane_rms_m = 0;          // of the homography fit over its points

  // The table point (x, y) on the plane seen at a (distorted) pixel; false if outside the
  // plane's valid side (behind the camera).
  bool pixel_to_table(const cv::Point2d& pixel, Eigen::Vector2d* xy) const;
  // The (distorted) pixel where a table point on the plane appears.
  bool table_to_pixel(const Eigen::Vector2d& xy, cv::Point2d* pixel) const;
  // d(table x, y) / d(pixel u, v) at a pixel, numerically: maps pixel noise to table noise.
  // NaN where pixel_to_table fails.
  Eigen::Matrix2d jacobian(const cv::Point2d& pixel) const;

  // The same camera's calibration for another plane z = plane_z_m: its pose is recovered from
  // the homography (the intrinsics known), then the other plane mapped. For points measured at
  // one height (markers on the field, z = 0) and a ball whose centre moves at another.
  Calibration with_plane_z(double plane_z_m) const;

  // The exact calibration of a known camera model (simulation, tests). Throws
  // std::invalid_argument if the camera cannot see the plane.
  static Calibration of(const CameraModel& camera, double plane_z_m);
};

// Throws config::ConfigError ("file: key.path: reason, got X") on a malformed file.
Calibration load_calibration(const std::string& path);
// Atomic: writes a temporary file in the same folder, then renames it over `path`. Numbers are
// written so that they load back exactly. Throws std::invalid_argument for a calibration that
// load_calibration would refuse, std::runtime_error when the file cannot be written.
void save_calibration(const Calibration& calibration, const std::string& path);

struct CheckerboardResult {
  Intrinsics intrinsics;
  double rms_px = 0;          // cv::calibrateCamera's reprojection error
  int views_used = 0;         // images where the board was found
  std::vector<int> rejected;  // indices of images where it was not
};
// inner_corners: e.g. 9x6; square_m: the side of one square. All images the same size, grey or
// BGR. Throws std::invalid_argument when the board is found in fewer than 3 of them.
CheckerboardResult calibrate_checkerboard(const std::vector<cv::Mat>& images,
                                          cv::Size inner_corners, double square_m);

// The plane homography from >= 4 pixel / table point pairs (pixels distorted, as seen).
// Throws std::invalid_argument with fewer than 4, mismatched or degenerate (collinear) points.
Calibration fit_plane(const Intrinsics& intrinsics, const std::vector<cv::Point2d>& pixels,
                      const std::vector<Eigen::Vector2d>& table_xy, double plane_z_m);

// ArUco markers (DICT_4X4_50) found in an image: id and the pixel of the marker's centre (the
// mean of its four corners), sorted by id.
struct MarkerSighting {
  int id;
  cv::Point2d centre;
};
std::vector<MarkerSighting> find_aruco_markers(const cv::Mat& image);

}  // namespace foos::vision

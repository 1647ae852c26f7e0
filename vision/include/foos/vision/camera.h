// A camera's geometry: a pinhole with OpenCV's lens distortion (k1, k2, p1, p2, k3) and a pose
// in the table frame (docs/spec.md: metres, origin at the field's centre, x toward the away goal,
// y along the rods, z up). Shared by the simulated camera (which projects the table into
// pixels) and by calibration and tracking (which map pixels back to the table).
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>

namespace foos::vision {

struct Intrinsics {
  int width = 640, height = 480;
  double fx = 500, fy = 500, cx = 319.5, cy = 239.5;  // pixels
  std::array<double, 5> distortion{0, 0, 0, 0, 0};    // OpenCV order: k1, k2, p1, p2, k3

  // Square pixels, the principal point at the image centre, no distortion.
  static Intrinsics from_fov(int width, int height, double horizontal_fov_rad);
  cv::Matx33d camera_matrix() const;
  cv::Mat dist_coeffs() const;  // 1x5, CV_64F
  cv::Size size() const { return {width, height}; }
};

class CameraModel {
 public:
  CameraModel() = default;
  // rotation: table frame -> camera frame (camera x right, y down in the image, z the optical
  // axis); position: the optical centre in the table frame.
  CameraModel(const Intrinsics& intrinsics, const Eigen::Matrix3d& rotation,
              const Eigen::Vector3d& position);
  // A camera at `position` whose optical axis goes through `target`; `image_up` is the table
  // direction that should point up in the image (it must not be parallel to the axis).
  static CameraModel look_at(const Intrinsics& intrinsics, const Eigen::Vector3d& position,
                             const Eigen::Vector3d& target, const Eigen::Vector3d& image_up);

  const Intrinsics& intrinsics() const { return intrinsics_; }
  const Eigen::Matrix3d& rotation() const { return rotation_; }
  const Eigen::Vector3d& position() const { return position_; }

  // The table point in the camera frame.
  Eigen::Vector3d to_camera(const Eigen::Vector3d& p_table) const {
    return rotation_ * (p_table - position_);
  }
  // The pixel (with distortion) where a table point appears; false when it is behind the
  // camera. The pixel may lie outside the image.
  bool project(const Eigen::Vector3d& p_table, cv::Point2d* pixel) const;
  // The point of the plane z = plane_z (table frame) seen at `pixel` (distortion removed);
  // false when that ray does not meet the plane in front of the camera.
  bool back_project(const cv::Point2d& pixel, double plane_z, Eigen::Vector3d* p_table) const;

  // The homography from undistorted pixels to (x, y) on the plane z = plane_z.
  cv::Matx33d plane_homography(double plane_z) const;

 private:
  Intrinsics intrinsics_;
  Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();
};

// Normalised image coordinates (x/z, y/z) -> distorted normalised coordinates (OpenCV model).
cv::Point2d distort_normalised(const cv::Point2d& xy, const std::array<double, 5>& k);

}  // namespace foos::vision

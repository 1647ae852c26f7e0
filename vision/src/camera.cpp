#include "foos/vision/camera.h"

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <stdexcept>
#include <vector>

namespace foos::vision {

Intrinsics Intrinsics::from_fov(int width, int height, double horizontal_fov_rad) {
  if (width <= 0 || height <= 0 || !(horizontal_fov_rad > 0 && horizontal_fov_rad < M_PI))
    throw std::invalid_argument("Intrinsics::from_fov: bad size or field of view");
  Intrinsics in;
  in.width = width;
  in.height = height;
  in.fx = in.fy = 0.5 * width / std::tan(0.5 * horizontal_fov_rad);
  in.cx = 0.5 * (width - 1);
  in.cy = 0.5 * (height - 1);
  return in;
}

cv::Matx33d Intrinsics::camera_matrix() const {
  return {fx, 0, cx, 0, fy, cy, 0, 0, 1};
}

cv::Mat Intrinsics::dist_coeffs() const {
  cv::Mat d(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) d.at<double>(0, i) = distortion[i];
  return d;
}

CameraModel::CameraModel(const Intrinsics& intrinsics, const Eigen::Matrix3d& rotation,
                         const Eigen::Vector3d& position)
    : intrinsics_(intrinsics), rotation_(rotation), position_(position) {}

CameraModel CameraModel::look_at(const Intrinsics& intrinsics, const Eigen::Vector3d& position,
                                 const Eigen::Vector3d& target, const Eigen::Vector3d& image_up) {
  const Eigen::Vector3d z = (target - position).normalized();
  Eigen::Vector3d down = -(image_up - image_up.dot(z) * z);
  if (down.norm() < 1e-9)
    throw std::invalid_argument("CameraModel::look_at: image_up is parallel to the optical axis");
  down.normalize();
  const Eigen::Vector3d x = down.cross(z);  // right-handed: x = y × z
  Eigen::Matrix3d r;
  r.row(0) = x.transpose();
  r.row(1) = down.transpose();
  r.row(2) = z.transpose();
  return CameraModel(intrinsics, r, position);
}

cv::Point2d distort_normalised(const cv::Point2d& p, const std::array<double, 5>& k) {
  const double x = p.x, y = p.y, r2 = x * x + y * y;
  const double radial = 1 + k[0] * r2 + k[1] * r2 * r2 + k[4] * r2 * r2 * r2;
  return {x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x),
          y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y};
}

bool CameraModel::project(const Eigen::Vector3d& p_table, cv::Point2d* pixel) const {
  const Eigen::Vector3d c = to_camera(p_table);
  if (c.z() <= 1e-9) return false;
  const cv::Point2d d = distort_normalised({c.x() / c.z(), c.y() / c.z()}, intrinsics_.distortion);
  *pixel = {intrinsics_.fx * d.x + intrinsics_.cx, intrinsics_.fy * d.y + intrinsics_.cy};
  return true;
}

bool CameraModel::back_project(const cv::Point2d& pixel, double plane_z,
                               Eigen::Vector3d* p_table) const {
  std::vector<cv::Point2d> in{pixel}, out;
  // More iterations than OpenCV's default 5, which leave 0.1 mm at the corners of a wide lens.
  cv::undistortPoints(
      in, out, intrinsics_.camera_matrix(), intrinsics_.dist_coeffs(), cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14));
  const Eigen::Vector3d ray = rotation_.transpose() * Eigen::Vector3d(out[0].x, out[0].y, 1.0);
  if (std::abs(ray.z()) < 1e-12) return false;
  const double s = (plane_z - position_.z()) / ray.z();
  if (s <= 0) return false;
  *p_table = position_ + s * ray;
  return true;
}

cv::Matx33d CameraModel::plane_homography(double plane_z) const {
  // Plane point (x, y, plane_z) -> camera: R [x y plane_z]^T - R position = [r1 r2 t'] [x y 1]^T
  // with t' = R (plane_z e_z - position); pixels = K [r1 r2 t'] (x, y, 1). Invert it.
  const Eigen::Vector3d t = rotation_ * (Eigen::Vector3d(0, 0, plane_z) - position_);
  Eigen::Matrix3d m;
  m.col(0) = rotation_.col(0);
  m.col(1) = rotation_.col(1);
  m.col(2) = t;
  Eigen::Matrix3d k;
  k << intrinsics_.fx, 0, intrinsics_.cx, 0, intrinsics_.fy, intrinsics_.cy, 0, 0, 1;
  const Eigen::Matrix3d h = (k * m).inverse();
  cv::Matx33d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = h(i, j) / h(2, 2);
  return out;
}

}  // namespace foos::vision

#include "foos/vision/calibration.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "foos/config/files.h"
#include "foos/config/yaml_config.h"

namespace foos::vision {

namespace {

// More iterations than OpenCV's default 5, which leave 0.1 mm at the corners of a wide lens
// (as in CameraModel::back_project).
const cv::TermCriteria kUndistortCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100,
                                          1e-14);

// Distorted pixels -> undistorted pixels (the same camera matrix, no lens distortion).
std::vector<cv::Point2d> undistort_pixels(const Intrinsics& in,
                                          const std::vector<cv::Point2d>& pixels) {
  std::vector<cv::Point2d> out;
  if (pixels.empty()) return out;
  cv::undistortPoints(pixels, out, in.camera_matrix(), in.dist_coeffs(), cv::noArray(),
                      in.camera_matrix(), kUndistortCriteria);
  return out;
}

bool all_finite(const cv::Matx33d& m) {
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(m.val[i])) return false;
  return true;
}

// A homography mixes pixels (hundreds) and metres (a thousandth per pixel), so its singular
// values spread over a few decades; a singular one written out in full is 1e-16 apart.
bool invertible(const cv::Matx33d& h) {
  if (!all_finite(h)) return false;
  cv::Vec3d w;
  cv::Matx33d u, vt;
  cv::SVD::compute(h, w, u, vt);
  return w[0] > 0 && w[2] / w[0] > 1e-12;
}

std::string format_list(const double* v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + config::format_number(v[i]);
  return s + "]";
}

// Points (nearly) on one line: the spread across is under 1/1000 of the spread along.
bool nearly_collinear(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::MatrixXd centred(2, points.size());
  for (size_t i = 0; i < points.size(); ++i) centred.col(i) = points[i] - mean;
  const Eigen::Vector2d s = Eigen::JacobiSVD<Eigen::MatrixXd>(centred).singularValues();
  return !(s[0] > 0) || s[1] / s[0] < 1e-3;
}

// Four points define a homography only if no three of them are on one line.
bool has_collinear_triple(const std::vector<Eigen::Vector2d>& p) {
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = i + 1; j < p.size(); ++j)
      for (size_t k = j + 1; k < p.size(); ++k)
        if (nearly_collinear({p[i], p[j], p[k]})) return true;
  return false;
}

cv::Mat to_grey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return grey;
}

std::string size_text(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

// cornerSubPix's half window: large enough to see the corner's edges, well short of the
// neighbouring corners (at least 0.4 of the spacing away from the window's edge).
int subpix_half_window(const std::vector<cv::Point2f>& corners, cv::Size inner) {
  double spacing = std::numeric_limits<double>::infinity();
  for (int r = 0; r < inner.height; ++r)
    for (int c = 0; c < inner.width; ++c) {
      const cv::Point2f p = corners[r * inner.width + c];
      if (c + 1 < inner.width)
        spacing = std::min(spacing, cv::norm(corners[r * inner.width + c + 1] - p));
      if (r + 1 < inner.height)
        spacing = std::min(spacing, cv::norm(corners[(r + 1) * inner.width + c] - p));
    }
  return std::clamp(static_cast<int>(0.4 * spacing), 2, 11);
}

}  // namespace

bool Calibration::pixel_to_table(const cv::Point2d& pixel, Eigen::Vector2d* xy) const {
  const cv::Point2d u = undistort_pixels(intrinsics, {pixel})[0];
  const cv::Vec3d q = homography * cv::Vec3d(u.x, u.y, 1);
  // The homography is scaled so that the third coordinate is positive in front of the camera.
  if (!(q[2] > 0)) return false;
  const Eigen::Vector2d p(q[0] / q[2], q[1] / q[2]);
  if (!p.allFinite()) return false;
  *xy = p;
  return true;
}

bool Calibration::table_to_pixel(const Eigen::Vector2d& xy, cv::Point2d* pixel) const {
  const cv::Vec3d q = homography.inv() * cv::Vec3d(xy.x(), xy.y(), 1);
  if (!(q[2] > 0)) return false;  // behind the camera
  const Intrinsics& in = intrinsics;
  const cv::Point2d normalised((q[0] / q[2] - in.cx) / in.fx, (q[1] / q[2] - in.cy) / in.fy);
  const cv::Point2d d = distort_normalised(normalised, in.distortion);
  const cv::Point2d p(in.fx * d.x + in.cx, in.fy * d.y + in.cy);
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return false;
  *pixel = p;
  return true;
}

Eigen::Matrix2d Calibration::jacobian(const cv::Point2d& pixel) const {
  // Central differences; undistortion converges to far below this step's truncation error.
  const double h = 0.01;  // pixels
  Eigen::Matrix2d j;
  Eigen::Vector2d plus, minus;
  for (int axis = 0; axis < 2; ++axis) {
    const cv::Point2d step = axis == 0 ? cv::Point2d(h, 0) : cv::Point2d(0, h);
    if (!pixel_to_table(pixel + step, &plus) || !pixel_to_table(pixel - step, &minus))
      return Eigen::Matrix2d::Constant(std::numeric_limits<double>::quiet_NaN());
    j.col(axis) = (plus - minus) / (2 * h);
  }
  return j;
}

Calibration Calibration::with_plane_z(double new_plane_z_m) const {
  if (new_plane_z_m == plane_z_m) return *this;
  // homography^-1 = s K [r1 r2 t] with s > 0 by the sign convention, for plane points
  // (x, y, plane_z_m): camera = R ((x, y, plane_z_m) - position) = x r1 + y r2 + t.
  const cv::Matx33d m = intrinsics.camera_matrix().inv() * homography.inv();
  Eigen::Matrix3d cols;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) cols(i, j) = m(i, j);
  const double s = 0.5 * (cols.col(0).norm() + cols.col(1).norm());
  Eigen::Matrix3d r;
  r.col(0) = cols.col(0) / s;
  r.col(1) = cols.col(1) / s;
  r.col(2) = r.col(0).cross(r.col(1));
  // A fitted homography is not exactly rigid: the nearest rotation.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d rotation = svd.matrixU() * svd.matrixV().transpose();
  const Eigen::Vector3d t = cols.col(2) / s;
  const Eigen::Vector3d position = Eigen::Vector3d(0, 0, plane_z_m) - rotation.transpose() * t;
  Calibration out = of(CameraModel(intrinsics, rotation, position), new_plane_z_m);
  out.reprojection_rms_px = reprojection_rms_px;
  out.plane_rms_m = plane_rms_m;
  return out;
}

Calibration Calibration::of(const CameraModel& camera, double plane_z_m) {
  Calibration c;
  c.intrinsics = camera.intrinsics();
  c.plane_z_m = plane_z_m;
  // plane_homography is normalised to h22 = 1, which may flip its sign. The true inverse
  // (K [r1 r2 t])^-1 has the sign of det [r1 r2 t] = t . r3 = plane_z - camera z; restore it.
  cv::Matx33d h = camera.plane_homography(plane_z_m);
  if (!invertible(h))
    throw std::invalid_argument("Calibration::of: the camera does not see the plane z = " +
                                config::format_number(plane_z_m));
  if (cv::determinant(h) * (plane_z_m - camera.position().z()) < 0) h = -h;
  c.homography = h;
  return c;
}

Calibration load_calibration(const std::string& path) {
  const config::Node root = config::Node::load_file(path);
  const config::Node node = root.child("calibration");
  root.finish();
  if (!root.has("calibration"))
    root.fail("calibration", "is required (a map with width, height, fx, fy, cx, cy, ...)");

  // Every key is read before any is required, so that a misspelt key is named as such (with
  // its likely meaning) rather than reported missing.
  Calibration c;
  Intrinsics& in = c.intrinsics;
  in.width = node.integer("width", 0, config::positive());
  in.height = node.integer("height", 0, config::positive());
  in.fx = node.number("fx", 0, config::positive());
  in.fy = node.number("fy", 0, config::positive());
  in.cx = node.number("cx", 0);
  in.cy = node.number("cy", 0);
  const std::vector<double> d = node.numbers("distortion");
  const std::vector<double> h = node.numbers("homography");
  c.plane_z_m = node.number("plane_z_m", 0);
  c.reprojection_rms_px = node.number("reprojection_rms_px", 0, config::non_negative());
  c.plane_rms_m = node.number("plane_rms_m", 0, config::non_negative());
  node.finish();
  const std::pair<const char*, const char*> required[] = {
      {"width", "pixels, a whole number"},
      {"height", "pixels, a whole number"},
      {"fx", "a number, pixels"},
      {"fy", "a number, pixels"},
      {"cx", "a number, pixels"},
      {"cy", "a number, pixels"},
      {"distortion", "a list of 5 numbers: k1, k2, p1, p2, k3"},
      {"homography", "a list of 9 numbers, row-major"},
      {"plane_z_m", "a number, metres"},
  };
  for (const auto& [key, what] : required)
    if (!node.has(key)) node.fail(key, std::string("is required (") + what + ")");

  if (d.size() != 5)
    node.fail("distortion",
              "must be a list of 5 numbers [k1, k2, p1, p2, k3], got " + std::to_string(d.size()));
  std::copy(d.begin(), d.end(), in.distortion.begin());
  if (h.size() != 9)
    node.fail("homography",
              "must be a list of 9 numbers (3x3, row-major), got " + std::to_string(h.size()));
  std::copy(h.begin(), h.end(), c.homography.val);
  if (!invertible(c.homography))
    node.fail("homography", "must be invertible, got " + format_list(h.data(), 9));
  return c;
}

void save_calibration(const Calibration& calibration, const std::string& path) {
  const Calibration& c = calibration;
  const Intrinsics& in = c.intrinsics;
  // Refuse what load_calibration would refuse, so that a saved file always loads.
  const auto finite = [](double v) { return std::isfinite(v); };
  if (in.width <= 0 || in.height <= 0 || !(in.fx > 0) || !(in.fy > 0) || !finite(in.fx) ||
      !finite(in.fy) || !finite(in.cx) || !finite(in.cy) || !finite(c.plane_z_m) ||
      !(c.reprojection_rms_px >= 0) || !(c.plane_rms_m >= 0) ||
      !std::all_of(in.distortion.begin(), in.distortion.end(), finite))
    throw std::invalid_argument("save_calibration: " + path +
                                ": the calibration has a bad size, focal length or value");
  if (!invertible(c.homography))
    throw std::invalid_argument("save_calibration: " + path + ": the homography is not invertible");

  // format_number writes the shortest text that reads back to the same double.
  const auto num = config::format_number;
  std::string text =
      "# A camera calibration for foos vision (format: vision/README.md, \"Calibration "
      "file\").\n"
      "calibration:\n";
  text += "  width: " + std::to_string(in.width) + "\n";
  text += "  height: " + std::to_string(in.height) + "\n";
  text += "  fx: " + num(in.fx) + "\n";
  text += "  fy: " + num(in.fy) + "\n";
  text += "  cx: " + num(in.cx) + "\n";
  text += "  cy: " + num(in.cy) + "\n";
  text += "  distortion: " + format_list(in.distortion.data(), 5) + "  # k1, k2, p1, p2, k3\n";
  text += "  # undistorted pixel (u, v, 1) -> table (x, y, 1) in metres, row-major\n";
  text += "  homography: " + format_list(c.homography.val, 9) + "\n";
  text += "  plane_z_m: " + num(c.plane_z_m) + "\n";
  text += "  reprojection_rms_px: " + num(c.reprojection_rms_px) + "\n";
  text += "  plane_rms_m: " + num(c.plane_rms_m) + "\n";

  // A crash leaves the old file or the new one, never half of one.
  try {
    config::write_file_atomically(path, text);
  } catch (const config::FileWriteError& e) {
    throw std::runtime_error(std::string("save_calibration: ") + e.what());
  }
}

CheckerboardResult calibrate_checkerboard(const std::vector<cv::Mat>& images,
                                          cv::Size inner_corners, double square_m) {
  const std::string board = size_text(inner_corners);
  if (inner_corners.width < 2 || inner_corners.height < 2)
    throw std::invalid_argument(
        "calibrate_checkerboard: the board needs at least 2x2 inner "
        "corners, got " +
        board);
  if (!(square_m > 0) || !std::isfinite(square_m))
    throw std::invalid_argument("calibrate_checkerboard: the square size must be > 0 m, got " +
                                config::format_number(square_m));
  if (images.empty()) throw std::invalid_argument("calibrate_checkerboard: no images");
  const cv::Size size = images[0].size();
  for (size_t i = 0; i < images.size(); ++i) {
    if (images[i].empty())
      throw std::invalid_argument("calibrate_checkerboard: image " + std::to_string(i) +
                                  " is empty");
    if (images[i].size() != size)
      throw std::invalid_argument("calibrate_checkerboard: image " + std::to_string(i) + " is " +
                                  size_text(images[i].size()) + ", image 0 is " + size_text(size));
  }

  // Corner (c, r) of the board, row by row as findChessboardCorners orders them.
  std::vector<cv::Point3f> board_points;
  for (int r = 0; r < inner_corners.height; ++r)
    for (int c = 0; c < inner_corners.width; ++c)
      board_points.emplace_back(static_cast<float>(c * square_m), static_cast<float>(r * square_m),
                                0.f);

  CheckerboardResult result;
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  for (size_t i = 0; i < images.size(); ++i) {
    const cv::Mat grey = to_grey(images[i]);
    std::vector<cv::Point2f> corners;
    const bool found = cv::findChessboardCorners(
        grey, inner_corners, corners,
        cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
    if (!found) {
      result.rejected.push_back(static_cast<int>(i));
      continue;
    }
    const int half = subpix_half_window(corners, inner_corners);
    cv::cornerSubPix(grey, corners, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-4));
    image_points.push_back(std::move(corners));
    object_points.push_back(board_points);
  }
  result.views_used = static_cast<int>(image_points.size());
  if (result.views_used < 3)
    throw std::invalid_argument("calibrate_checkerboard: the " + board + " board was found in " +
                                std::to_string(result.views_used) + " of " +
                                std::to_string(images.size()) +
                                " images; at least 3 views are needed");

  cv::Mat k, d;
  std::vector<cv::Mat> rvecs, tvecs;
  // flags 0: fx, fy, cx, cy and k1, k2, p1, p2, k3 all free.
  result.rms_px = cv::calibrateCamera(
      object_points, image_points, size, k, d, rvecs, tvecs, 0,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, DBL_EPSILON));
  Intrinsics& in = result.intrinsics;
  in.width = size.width;
  in.height = size.height;
  in.fx = k.at<double>(0, 0);
  in.fy = k.at<double>(1, 1);
  in.cx = k.at<double>(0, 2);
  in.cy = k.at<double>(1, 2);
  for (int i = 0; i < 5; ++i) in.distortion[i] = d.at<double>(0, i);
  if (!(in.fx > 0) || !(in.fy > 0) || !std::isfinite(result.rms_px))
    throw std::invalid_argument("calibrate_checkerboard: the fit failed (focal length " +
                                config::format_number(in.fx) + " px); use more varied views");
  return result;
}

Calibration fit_plane(const Intrinsics& intrinsics, const std::vector<cv::Point2d>& pixels,
                      const std::vector<Eigen::Vector2d>& table_xy, double plane_z_m) {
  if (pixels.size() != table_xy.size())
    throw std::invalid_argument("fit_plane: " + std::to_string(pixels.size()) + " pixels but " +
                                std::to_string(table_xy.size()) + " table points");
  if (pixels.size() < 4)
    throw std::invalid_argument("fit_plane: " + std::to_string(pixels.size()) +
                                " point pairs; the plane needs at least 4");
  if (!(intrinsics.fx > 0) || !(intrinsics.fy > 0))
    throw std::invalid_argument("fit_plane: the focal lengths must be > 0");
  for (size_t i = 0; i < pixels.size(); ++i)
    if (!std::isfinite(pixels[i].x) || !std::isfinite(pixels[i].y) || !table_xy[i].allFinite())
      throw std::invalid_argument("fit_plane: point " + std::to_string(i) + " is not finite");

  const std::vector<cv::Point2d> undistorted = undistort_pixels(intrinsics, pixels);
  std::vector<Eigen::Vector2d> u_eigen;
  std::vector<cv::Point2d> table_cv;
  for (size_t i = 0; i < pixels.size(); ++i) {
    u_eigen.emplace_back(undistorted[i].x, undistorted[i].y);
    table_cv.emplace_back(table_xy[i].x(), table_xy[i].y());
  }
  if (nearly_collinear(table_xy) || nearly_collinear(u_eigen))
    throw std::invalid_argument(
        "fit_plane: the points lie on one line; they must spread over the plane");
  if (pixels.size() == 4 && (has_collinear_triple(table_xy) || has_collinear_triple(u_eigen)))
    throw std::invalid_argument("fit_plane: three of the four points lie on one line");

  // Method 0: least squares over all points, then Levenberg-Marquardt on the table residuals.
  const cv::Mat h_mat = cv::findHomography(undistorted, table_cv, 0);
  if (h_mat.empty()) throw std::invalid_argument("fit_plane: no homography fits the points");
  cv::Matx33d h;
  h_mat.convertTo(cv::Mat(3, 3, CV_64F, h.val), CV_64F);
  if (!invertible(h)) throw std::invalid_argument("fit_plane: the points are degenerate");

  // Scale the homography so that its third coordinate is positive where the points are (in
  // front of the camera); points on both sides of the horizon cannot be one plane.
  int in_front = 0;
  for (const cv::Point2d& u : undistorted)
    if ((h * cv::Vec3d(u.x, u.y, 1))[2] > 0) ++in_front;
  if (in_front == 0)
    h = -h;
  else if (in_front != static_cast<int>(undistorted.size()))
    throw std::invalid_argument(
        "fit_plane: the points do not fit one plane seen by the camera; check the pairs");

  Calibration c;
  c.intrinsics = intrinsics;
  c.homography = h;
  c.plane_z_m = plane_z_m;
  double sum_sq = 0;
  for (size_t i = 0; i < undistorted.size(); ++i) {
    const cv::Vec3d q = h * cv::Vec3d(undistorted[i].x, undistorted[i].y, 1);
    sum_sq += (Eigen::Vector2d(q[0] / q[2], q[1] / q[2]) - table_xy[i]).squaredNorm();
  }
  c.plane_rms_m = std::sqrt(sum_sq / static_cast<double>(undistorted.size()));
  return c;
}

std::vector<MarkerSighting> find_aruco_markers(const cv::Mat& image) {
  if (image.empty()) throw std::invalid_argument("find_aruco_markers: empty image");
  const cv::Ptr<cv::aruco::Dictionary> dictionary =
      cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  const cv::Ptr<cv::aruco::DetectorParameters> parameters = cv::aruco::DetectorParameters::create();
  parameters->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(to_grey(image), dictionary, corners, ids, parameters);
  std::vector<MarkerSighting> out;
  for (size_t i = 0; i < ids.size(); ++i) {
    cv::Point2d centre(0, 0);
    for (const cv::Point2f& p : corners[i]) centre += cv::Point2d(p.x, p.y);
    out.push_back({ids[i], centre / static_cast<double>(corners[i].size())});
  }
  std::sort(out.begin(), out.end(), [](const MarkerSighting& a, const MarkerSighting& b) {
    return a.id < b.id || (a.id == b.id && a.centre.x < b.centre.x);
  });
  return out;
}

}  // namespace foos::vision

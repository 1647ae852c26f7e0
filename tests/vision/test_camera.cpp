// The camera model: projection and back-projection agree, look_at points the axis at its
// target, and the plane homography maps undistorted pixels to the plane as back_project does.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <opencv2/calib3d.hpp>

#include "foos/vision/camera.h"

namespace foos::vision {
namespace {

CameraModel below_camera(bool distorted) {
  Intrinsics in = Intrinsics::from_fov(640, 480, 1.6);
  if (distorted) in.distortion = {-0.25, 0.08, 0.001, -0.0005, -0.01};
  // 0.6 m below the field, a little off centre, looking up at it.
  return CameraModel::look_at(in, {0.05, -0.02, -0.6}, {0, 0, 0}, {1, 0, 0});
}

TEST(Camera, LookAtPutsTheTargetOnThePrincipalPoint) {
  const CameraModel cam = below_camera(false);
  cv::Point2d px;
  ASSERT_TRUE(cam.project({0, 0, 0}, &px));
  EXPECT_NEAR(px.x, cam.intrinsics().cx, 1e-9);
  EXPECT_NEAR(px.y, cam.intrinsics().cy, 1e-9);
  // Rotation is orthonormal with determinant +1.
  EXPECT_NEAR((cam.rotation() * cam.rotation().transpose() - Eigen::Matrix3d::Identity()).norm(),
              0, 1e-12);
  EXPECT_NEAR(cam.rotation().determinant(), 1.0, 1e-12);
  // image_up = +x: a point toward +x appears higher in the image (smaller row).
  cv::Point2d up;
  ASSERT_TRUE(cam.project({0.2, 0, 0}, &up));
  EXPECT_LT(up.y, px.y - 50);
}

TEST(Camera, ProjectionMatchesOpenCvWithDistortion) {
  const CameraModel cam = below_camera(true);
  cv::Matx33d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = cam.rotation()(i, j);
  const Eigen::Vector3d t = -cam.rotation() * cam.position();
  cv::Mat rvec;
  cv::Rodrigues(r, rvec);
  std::vector<cv::Point3d> pts;
  for (double x = -0.5; x <= 0.5; x += 0.25)
    for (double y = -0.3; y <= 0.3; y += 0.15) pts.push_back({x, y, 0.0175});
  std::vector<cv::Point2d> ref;
  cv::projectPoints(pts, rvec, cv::Vec3d(t.x(), t.y(), t.z()), cam.intrinsics().camera_matrix(),
                    cam.intrinsics().dist_coeffs(), ref);
  for (size_t i = 0; i < pts.size(); ++i) {
    cv::Point2d px;
    ASSERT_TRUE(cam.project({pts[i].x, pts[i].y, pts[i].z}, &px));
    EXPECT_NEAR(px.x, ref[i].x, 1e-6);
    EXPECT_NEAR(px.y, ref[i].y, 1e-6);
  }
}

TEST(Camera, BackProjectionInvertsProjectionToWithinAMicrometre) {
  const CameraModel cam = below_camera(true);
  for (double x = -0.55; x <= 0.55; x += 0.1)
    for (double y = -0.32; y <= 0.32; y += 0.08) {
      cv::Point2d px;
      ASSERT_TRUE(cam.project({x, y, 0.0175}, &px));
      Eigen::Vector3d p;
      ASSERT_TRUE(cam.back_project(px, 0.0175, &p));
      EXPECT_NEAR(p.x(), x, 1e-6);
      EXPECT_NEAR(p.y(), y, 1e-6);
      EXPECT_NEAR(p.z(), 0.0175, 1e-12);
    }
}

TEST(Camera, PlaneHomographyAgreesWithBackProjection) {
  const CameraModel cam = below_camera(false);
  const cv::Matx33d h = cam.plane_homography(0.0175);
  for (double x = -0.5; x <= 0.5; x += 0.25) {
    cv::Point2d px;
    ASSERT_TRUE(cam.project({x, 0.1, 0.0175}, &px));
    const cv::Vec3d q = h * cv::Vec3d(px.x, px.y, 1);
    EXPECT_NEAR(q[0] / q[2], x, 1e-9);
    EXPECT_NEAR(q[1] / q[2], 0.1, 1e-9);
  }
}

TEST(Camera, PointsBehindTheCameraDoNotProject) {
  const CameraModel cam = below_camera(false);
  cv::Point2d px;
  EXPECT_FALSE(cam.project({0, 0, -1.0}, &px));
  Eigen::Vector3d p;
  EXPECT_FALSE(cam.back_project({10, 10}, -1.0, &p));  // the plane is behind it
}

}  // namespace
}  // namespace foos::vision

# The exact calibration of the default simulated camera (sim_below.yaml: 640x480, 1.45 rad,
# k1 -0.17, k2 0.025, 0.70 m below the field), as Calibration::of gives it for the ball's centre
# plane. An example of the format (vision/README.md, "Calibration file"); foos-vision
# --sim-camera uses the simulated geometry itself. Made with save_calibration.
calibration:
  width: 640
  height: 480
  fx: 361.1929021124099
  fy: 361.1929021124099
  cx: 319.5
  cy: 239.5
  distortion: [-0.17, 0.025, 0, 0, 0]  # k1, k2, p1, p2, k3
  # undistorted pixel (u, v, 1) -> table (x, y, 1) in metres, row-major
  homography: [0.002039955764996498, 1.2115341619919563e-07, -0.6528176097657941, -4.858483512941927e-06, 0.002038567765439861, -0.4859176493857869, 0.00016194945043139812, -0.00012115341619920331, 1]
  plane_z_m: 0.0175
  reprojection_rms_px: 0
  plane_rms_m: 0

# The default simulated camera: grey, under the glass field, looking up at the whole field from
# 0.70 m, a little off the centre so that the view is a true perspective one. These are the
# values of SimCameraConfig::below(); a file names only what it changes.
sim_camera:
  mount: below          # below | above
  colour: grey          # grey | bgr
  width: 640
  height: 480
  fps: 200
  exposure_s: 0.002     # shutter open before the frame's time stamp
  latency_s: 0.003      # exposure end to delivery
  horizontal_fov_rad: 1.45   # or fx_px / fy_px
  distortion: [-0.17, 0.025, 0, 0, 0]   # OpenCV k1, k2, p1, p2, k3
  position_m: [0.04, -0.03, -0.70]
  target_m: [0, 0, 0]
  image_up: [0, -1, 0]  # from below, so that +x runs to the right of the image
  noise_sigma: 2.0      # grey levels
  noise_bank_frames: 8
  vignetting: 0.25      # corner gain 1 - 0.25 of the centre's
  lighting:
    gradient_per_m: [0.08, -0.05]
    spot_gain: 0.10
    spot_m: [0.15, 0.10]
    spot_radius_m: 0.35
  colours:              # grey levels for a grey camera
    field: 110
    marking: 160
    goal_area: 96
    outside: 40
    pocket: 15
    ball: 215
    rod: 30
    home: 20
    away: 20
  rod_diameter_m: 0.016
  figure_top_m: 0.035   # the figure's body beyond its rod axis
  glass:
    fade_m: 0.02        # contrast exp(-height / fade_m) through the glass
    spread: 0.25        # blur: spread * height either side
  visible_min_fraction: 0.5
  seed: 1

# The simulated colour camera above the table: 1.10 m over the field, a little toward the home
# goal and looking at the centre, so slightly oblique. The values of SimCameraConfig::above().
sim_camera:
  mount: above
  colour: bgr
  width: 1280
  height: 720
  fps: 200
  exposure_s: 0.002
  latency_s: 0.008
  horizontal_fov_rad: 1.20
  distortion: [-0.08, 0.01, 0, 0, 0]
  position_m: [-0.15, 0.0, 1.10]
  target_m: [0, 0, 0]
  image_up: [0, 1, 0]   # +x to the right, +y up, as the top-down renderer draws it
  noise_sigma: 2.5
  noise_bank_frames: 8
  vignetting: 0.20
  lighting:
    gradient_per_m: [0.05, 0.05]
    spot_gain: 0.12
    spot_m: [-0.10, 0.05]
    spot_radius_m: 0.40
  colours:              # [b, g, r] for a bgr camera
    field: [45, 135, 40]
    marking: [235, 235, 235]
    goal_area: [40, 120, 35]
    outside: [35, 35, 35]
    pocket: [10, 10, 10]
    ball: [30, 120, 220]   # orange
    rod: [175, 175, 175]
    home: [40, 40, 200]    # red
    away: [190, 90, 30]    # blue
  rod_diameter_m: 0.016
  figure_top_m: 0.035
  glass:
    fade_m: 0.02
    spread: 0.25
  visible_min_fraction: 0.5
  seed: 1

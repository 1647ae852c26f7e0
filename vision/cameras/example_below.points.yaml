# Pixel / table point pairs for `foos vision calibrate --points`: where the default simulated
# camera (sim_below.yaml, calibrated in example_below.calibration.yaml) sees the field's
# corners, edge midpoints and centre at the ball's centre height (z = 0.0175 m).
points:
  - {pixel: [64.84, 93.91], table: [-0.6, -0.34]}
  - {pixel: [60.67, 238.54], table: [-0.6, 0]}
  - {pixel: [71.97, 379.19], table: [-0.6, 0.34]}
  - {pixel: [319.99, 71.70], table: [0, -0.34]}
  - {pixel: [320.00, 239.12], table: [0, 0]}
  - {pixel: [319.97, 400.48], table: [0, 0.34]}
  - {pixel: [593.69, 84.60], table: [0.6, -0.34]}
  - {pixel: [599.26, 239.83], table: [0.6, 0]}
  - {pixel: [585.40, 390.35], table: [0.6, 0.34]}

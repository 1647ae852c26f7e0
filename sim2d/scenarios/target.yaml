# Target mode: the controller's PIDs bring home.goalie from raised and centred to hanging down
# at +0.06 m (lateral 0.5 of its 0.12 m travel) in time to block a 2 m/s shot aimed at
# y = 0.06 m, which a centred goalie would let through.
description: "target: home.goalie turns down and moves to y = 0.06 m to block a shot"
all_rods: {angle_rad: 1.5708}
ball: {x_m: 0.0, y_m: 0.06, vx_mps: -2.0, vy_mps: 0.0}
commands:
  - {t_s: 0.0, rod: home.goalie, mode: target, lateral: 0.5, rotary: 0.0}
video: {fps: 50, slowdown: 2}
duration_s: 0.5
stop_on: [goal]

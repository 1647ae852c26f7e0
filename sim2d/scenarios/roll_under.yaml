# home.attack raised horizontal (above the roll-under angle, ~60.9 deg) with its middle figure
# right over the ball's path: the ball rolls under it without a touch. away.defense hangs down,
# but its two figures (y = +-0.12 m) leave the ball's lane free.
description: "roll under: a 1 m/s ball passes under a raised home.attack without a touch"
rods:
  - {id: home.attack, lateral_m: 0.0, angle_rad: 1.5708}
ball: {x_m: 0.10, y_m: 0.0, vx_mps: 1.0, vy_mps: 0.0}
duration_s: 0.35

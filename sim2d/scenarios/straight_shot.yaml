# Every rod raised horizontal, so nothing touches the ball: it rolls from the centre spot
# straight into the away goal.
description: "straight shot: a 3 m/s ball from midfield into the away goal under raised rods"
all_rods: {angle_rad: 1.5708}
ball: {x_m: 0.0, y_m: 0.0, vx_mps: 3.0, vy_mps: 0.0}
duration_s: 0.5
stop_on: [goal]

# A kick at full motor speed: home.attack wound back to -1.2 rad behind a ball at rest just in
# front of its middle figure (x = 0.225 + 0.035), then full rotary power. The foot reaches
# 80 rad/s before it meets the ball and moves at (h_axis - r_ball) * omega = 4.84 m/s at the
# ball's centre height; with restitution 0.5 the ball leaves at 1.5 * 4.84 = 7.26 m/s. The
# other rods are raised so it flies into the away goal.
description: "kick: home.attack swings at 80 rad/s into a ball at rest, ~7.3 m/s into the away goal"
all_rods: {angle_rad: 1.5708}
rods:
  - {id: home.attack, lateral_m: 0.0, angle_rad: -1.2}
ball: {x_m: 0.26, y_m: 0.0}
commands:
  - {t_s: 0.0, rod: home.attack, mode: power, rotary: 1.0}
  # Stop the swing before the figure comes round again (one turn at 80 rad/s is 79 ms).
  - {t_s: 0.05, rod: home.attack, mode: hold}
# Slow motion: the interesting part lasts tens of milliseconds.
video: {fps: 50, slowdown: 10}
duration_s: 0.3
stop_on: [goal]

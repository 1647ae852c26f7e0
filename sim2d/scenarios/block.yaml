# A ball rolling toward the home goal meets home.attack's middle figure standing upright and
# held: it bounces back at about the figure restitution (0.5) times its speed. Every other rod
# is raised so the ball meets only that figure.
description: "block: a 3 m/s ball bounces off an upright, held home.attack figure"
all_rods: {angle_rad: 1.5708}
rods:
  - {id: home.attack, lateral_m: 0.0, angle_rad: 0.0}
ball: {x_m: 0.45, y_m: 0.0, vx_mps: -3.0, vy_mps: 0.0}
commands:
  - {t_s: 0.0, rod: home.attack, mode: hold}
# Slow motion: the interesting part lasts tens of milliseconds.
video: {fps: 50, slowdown: 4}
duration_s: 0.15

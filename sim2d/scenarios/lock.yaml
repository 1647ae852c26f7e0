# Star-Kick's lock (paper 000): home.attack waits raised at 1.3 rad, its toe above the ball's
# path; a slow pass from behind (0.8 m/s along x from x = 0.10) runs under it, and when the
# ball is ~30 mm past the rod axis (x = 0.255, which x(t) = 0.10 + 0.8 t - 0.075 t^2 reaches
# at t = 0.1974 s) the figure turns down gently and pins it against the field. The rod then
# drags the pinned ball sideways and lifts to release it.
description: "lock: pin a slow pass under home.attack, drag it sideways, lift to release"
all_rods: {angle_rad: 1.5708}
rods:
  - {id: home.attack, lateral_m: 0.0, angle_rad: 1.3}
ball: {x_m: 0.10, y_m: 0.0, vx_mps: 0.8, vy_mps: 0.0}
commands:
  # A gentle turn (8 rad/s) from the first step past 0.1974 s: faster slams the ball away,
  # later misses it.
  - {t_s: 0.198, rod: home.attack, mode: power, lateral: 0.0, rotary: -0.1}
  # Drag at 1.05 m/s for 40 ms with the foot resting on the ball (rotary speed 0: pressing on
  # for more than pin.squeeze_time_s would squeeze the ball out).
  - {t_s: 0.35, rod: home.attack, mode: power, lateral: 0.3, rotary: 0.0}
  - {t_s: 0.39, rod: home.attack, mode: power, lateral: 0.0, rotary: 0.0}
  # Lift: the foot leaves the ball where the drag put it.
  - {t_s: 0.50, rod: home.attack, mode: power, lateral: 0.0, rotary: 0.3}
  - {t_s: 0.53, rod: home.attack, mode: hold}
video: {fps: 50, slowdown: 2}
duration_s: 0.7

# Paper 000's motor primitives: one command plans both axes of home.attack. The rod slides
# +y at half power (1.75 m/s) for 34 ms and stops under the ball's lane, then the figure, wound
# back at -1.2 rad, kicks at full power: a slide then a kick, with no further command.
description: "primitives: home.attack slides 60 mm to the ball's lane, then kicks it into the away goal"
all_rods: {angle_rad: 1.5708}
rods:
  - {id: home.attack, lateral_m: 0.0, angle_rad: -1.2}
ball: {x_m: 0.26, y_m: 0.06}
commands:
  - t_s: 0.0
    rod: home.attack
    mode: primitives
    lateral_primitives:
      steps: [[0.0, 0.5], [0.034, 0.0]]  # [start_s, power]: from 34 ms on the drive stops
      end_s: 0.08                        # then it holds
    rotary_primitives:
      steps: [[0.06, 1.0]]
      end_s: 0.11
# Slow motion: the interesting part lasts tens of milliseconds.
video: {fps: 50, slowdown: 10}
duration_s: 0.4
stop_on: [goal]

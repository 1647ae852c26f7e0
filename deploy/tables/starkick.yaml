# Star-Kick's table (paper 000, docs/starkick.md): docs/spec.md's default table with the per-figure
# mechanical errors of `foos starkick`'s rig (RigConfig): each figure's angle off by up to
# +-0.20 rad and its x by up to +-20 mm, drawn from the processes' --seed. The learner never
# reads them; they are why the lock parameters must be learned per table.
table:
  mechanical_errors:
    random: {angle_offset_rad: 0.20, x_offset_m: 0.020}

// The 2.5D figure in the plane of its rod (x along the table from the rod axis, z up from the
// field): the foot is a segment from the axis to the toe, thickened by half its thickness.
#pragma once

#include <algorithm>
#include <cmath>

#include "foos/sim2d/table_model.h"

namespace foos::sim2d::detail {

struct FootContact {
  double distance_m;  // ball centre to the foot's centre line; touching when <= r + t/2
  double normal_x;    // unit normal from the foot to the ball centre, x part
  double normal_z;    // and z part (< 0: the foot presses the ball down)
  double depth_m;     // depth of the closest foot point below the axis (lever for the rod)
};

// Ball centre at (dx, r) relative to the figure's axis; figure at angle phi.
inline FootContact foot_contact(const TableModel& m, double phi, double dx) {
  const double h = m.axis_height_m, L = m.foot_length_m, r = m.ball_radius_m;
  const double tx = L * std::sin(phi), tz = h - L * std::cos(phi);  // toe
  // Closest point on segment axis(0, h) -> toe(tx, tz) to C(dx, r).
  const double sx = tx, sz = tz - h;
  const double s = std::clamp((dx * sx + (r - h) * sz) / (L * L), 0.0, 1.0);
  const double px = s * sx, pz = h + s * sz;
  const double ex = dx - px, ez = r - pz;
  const double d = std::sqrt(ex * ex + ez * ez);
  FootContact c;
  c.distance_m = d;
  c.normal_x = d > 0 ? ex / d : 1.0;
  c.normal_z = d > 0 ? ez / d : 0.0;
  c.depth_m = h - pz;
  return c;
}

inline double contact_distance(const TableModel& m) {
  return m.ball_radius_m + m.foot_half_thickness_m;
}

}  // namespace foos::sim2d::detail

// Side frames (docs/spec.md): every agent sees and commands its own side as if attacking toward +x.
// The away side's frame is the table frame turned 180 degrees about z.
#pragma once

#include "foos/sim2d/table_config.h"

namespace foos::sim2d {

// +1 for home, -1 for away: the sign that maps table-frame x, y, lateral, angle and power to
// the side frame and back (the map is its own inverse).
inline double side_sign(int side) {
  return side == 0 ? 1.0 : -1.0;
}

struct Vec2 {
  double x, y;
};
inline Vec2 to_side_frame(int side, Vec2 table) {
  return {side_sign(side) * table.x, side_sign(side) * table.y};
}
inline Vec2 to_table_frame(int side, Vec2 own) {
  return to_side_frame(side, own);
}
// A rod's lateral position, angle, or either axis's power, between frames.
inline double rod_value_to_side_frame(int side, double table_value) {
  return side_sign(side) * table_value;
}
inline double rod_value_to_table_frame(int side, double own_value) {
  return side_sign(side) * own_value;
}

inline int rod_side(int rod_index) {
  return rod_index / kRodsPerSide;
}
inline Role rod_role(int rod_index) {
  return static_cast<Role>(rod_index % kRodsPerSide);
}
inline int rod_of(int side, Role role) {
  return side * kRodsPerSide + static_cast<int>(role);
}

}  // namespace foos::sim2d

#include "foos/sim2d/table_state.h"

#include <algorithm>
#include <cmath>

namespace foos::sim2d {

TableState initial_state(const TableModel& /*model*/) {
  TableState s;
  for (auto& slots : s.pending.slots) slots.fill(LatencyQueue::kHoldCode);
  return s;
}

void place_ball(TableState& state, double x_m, double y_m, double vx_mps, double vy_mps) {
  BallState& b = state.ball;
  b.x_m = x_m;
  b.y_m = y_m;
  b.vx_mps = vx_mps;
  b.vy_mps = vy_mps;
  b.in_play = true;
  b.pinned_by = -1;
  b.pin_dy_m = 0;
  b.pin_press_s = 0;
  b.squeezed_by = -1;
  state.rest_time_s = 0;
  state.stuck_reported = false;
  state.touching_mask = 0;
}

void place_rod(const TableModel& model, TableState& state, int rod, double lateral_m,
               double angle_rad) {
  const double travel = model.rods[rod].travel_m;
  RodState& r = state.rods[rod];
  r.lateral = AxisState{std::clamp(lateral_m, -travel, travel), 0, 0, true};
  r.rotary = AxisState{angle_rad, 0, 0, true};
  state.pending.slots[2 * rod].fill(LatencyQueue::kHoldCode);
  state.pending.slots[2 * rod + 1].fill(LatencyQueue::kHoldCode);
}

double figure_y(const TableModel& model, const TableState& state, int figure) {
  const FigureModel& f = model.figures[figure];
  return state.rods[f.rod].lateral.position + f.y_on_rod_m;
}

double figure_angle(const TableModel& model, const TableState& state, int figure) {
  const FigureModel& f = model.figures[figure];
  return state.rods[f.rod].rotary.position + f.angle_offset_rad;
}

double figure_cut_x(const TableModel& model, const TableState& state, int figure) {
  const FigureModel& f = model.figures[figure];
  return model.rods[f.rod].x_m + f.x_offset_m +
         model.contact_depth_m * std::tan(figure_angle(model, state, figure));
}

bool figure_blocks(const TableModel& model, double angle_rad) {
  // cos(theta) >= (h - r) / L, for unwrapped angles too.
  return model.foot_length_m * std::cos(angle_rad) >= model.contact_depth_m;
}

}  // namespace foos::sim2d

#include "foos/control/players.h"

#include <algorithm>

namespace foos::control {

namespace {

using sim2d::rod_of;
using sim2d::rod_value_to_side_frame;

RodGeometry rod_geometry(const sim2d::TableModel& model, int rod, int side) {
  const sim2d::RodConfig& rc = model.config.rods[rod];
  RodGeometry g;
  g.x_m = sim2d::to_side_frame(side, {rc.x_m, 0}).x;
  g.travel_m = rc.travel_m;
  g.figures = rc.figures;
  for (int k = 0; k < rc.figures; ++k)
    g.figure_y_m[k] = rod_value_to_side_frame(side, (k - (rc.figures - 1) / 2.0) * rc.spacing_m);
  std::sort(g.figure_y_m.begin(), g.figure_y_m.begin() + g.figures);
  return g;
}

}  // namespace

PlayerGeometry player_geometry(const sim2d::TableModel& m, int side) {
  PlayerGeometry g;
  g.half_length_m = m.half_length_m;
  g.half_width_m = m.half_width_m;
  g.goal_half_width_m = m.goal_half_width_m;
  g.ball_radius_m = m.ball_radius_m;
  g.rolling_deceleration_mps2 = m.config.ball.rolling_deceleration_mps2;
  g.contact_depth_m = m.contact_depth_m;
  g.foot_length_m = m.foot_length_m;
  g.foot_half_width_m = m.foot_half_width_m;
  g.foot_half_thickness_m = m.foot_half_thickness_m;
  g.block_angle_rad = m.block_angle_rad;
  g.roll_under_angle_rad = m.roll_under_angle_rad;
  g.block_reach_x_m = m.block_reach_x_m;
  const int own_goalie = rod_of(side, Role::Goalie);
  g.lateral_speed_mps = m.rods[own_goalie].lateral.max_speed;
  g.angular_speed_radps = m.rods[own_goalie].rotary.max_speed;
  g.latency_s = m.rods[own_goalie].rotary.latency_steps * m.step_s;
  for (int role = 0; role < kRodsPerSide; ++role) {
    g.own[role] = rod_geometry(m, rod_of(side, static_cast<Role>(role)), side);
    g.opponent[role] = rod_geometry(m, rod_of(1 - side, static_cast<Role>(role)), side);
  }
  return g;
}

BallEstimate ball_in_side_frame(bool visible, double x_m, double y_m, double vx_mps, double vy_mps,
                                int side) {
  if (!visible) return {};
  const sim2d::Vec2 p = sim2d::to_side_frame(side, {x_m, y_m});
  const sim2d::Vec2 vel = sim2d::to_side_frame(side, {vx_mps, vy_mps});
  return {true, p.x, p.y, vel.x, vel.y};
}

PlayerView view_of(const TableReading& t, int side) {
  PlayerView v;
  v.time_s = t.time_s;
  v.ball = ball_in_side_frame(t.ball_in_play, t.ball_x_m, t.ball_y_m, t.ball_vx_mps, t.ball_vy_mps,
                              side);
  for (int role = 0; role < kRodsPerSide; ++role) {
    for (int which = 0; which < 2; ++which) {
      const int rod = rod_of(which == 0 ? side : 1 - side, static_cast<Role>(role));
      RodView& out = which == 0 ? v.own[role] : v.opponent[role];
      out.lateral_m = rod_value_to_side_frame(side, t.lateral_m[rod]);
      out.angle_rad = rod_value_to_side_frame(side, t.angle_rad[rod]);
    }
  }
  return v;
}

PlayerView view_of(const sim2d::TableModel& /*model*/, const sim2d::TableState& state, int side) {
  TableReading t;
  t.time_s = state.time_s;
  const sim2d::BallState& b = state.ball;
  t.ball_in_play = b.in_play;
  t.ball_x_m = b.x_m, t.ball_y_m = b.y_m, t.ball_vx_mps = b.vx_mps, t.ball_vy_mps = b.vy_mps;
  for (int r = 0; r < sim2d::kRods; ++r) {
    t.lateral_m[r] = state.rods[r].lateral.position;
    t.angle_rad[r] = state.rods[r].rotary.position;
  }
  return view_of(t, side);
}

RodCommand target_command(double lateral_fraction, double angle_rad) {
  RodCommand c;
  c.mode = Mode::Target;
  c.lateral = std::clamp(lateral_fraction, -1.0, 1.0);
  c.rotary = angle_rad;
  return c;
}

}  // namespace foos::control

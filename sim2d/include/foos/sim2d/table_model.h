// What never changes during a run (MuJoCo's mjModel): geometry, motor limits and each figure's
// mechanical error, derived once from a TableConfig and a seed.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "foos/sim2d/table_config.h"

namespace foos::sim2d {

struct AxisModel {
  double max_speed;  // m/s or rad/s
  double max_accel;  // m/s^2 or rad/s^2
  double lag_s;
  int latency_steps;  // latency in whole physics steps
};

struct FigureModel {
  int rod;
  int index_on_rod;
  double y_on_rod_m;        // figure centre relative to the rod's lateral position, error included
  double x_offset_m;        // along x from the rod axis
  double angle_offset_rad;  // added to the rod angle
};

struct RodModel {
  int side;
  Role role;
  double x_m;
  double travel_m;
  AxisModel lateral, rotary;
  double lateral_mass_kg;
  double rotary_inertia_kgm2;
  double bumper_restitution;
  int first_figure;  // index into TableModel::figures
  int figure_count;
};

struct TableModel {
  TableConfig config;
  uint64_t seed = 0;

  // Geometry, metres.
  double half_length_m, half_width_m, goal_half_width_m, goal_depth_m;
  double ball_radius_m, ball_mass_kg;
  double axis_height_m, foot_length_m, foot_half_width_m, foot_half_thickness_m;
  // The ball centre's depth below the rod axis, h_axis - r_ball: the lever of every contact.
  double contact_depth_m;
  // |theta| below which the foot cuts the ball's centre plane (block, kick).
  double block_angle_rad;
  // |theta| above which the toe clears the ball (the ball rolls under): acos((h - 2r - t/2) /
  // L) with the foot's thickness t, 60.9 deg on the default table.
  double roll_under_angle_rad;
  // How far along x from its axis a figure can touch a ball at all, and while blocking.
  double reach_x_m, block_reach_x_m;

  double step_s;
  std::array<RodModel, kRods> rods;
  std::vector<FigureModel> figures;

  // Equal for two models whose Box2D worlds are the same (field and figure shapes); the
  // per-thread physics workspace is rebuilt when it changes.
  uint64_t geometry_hash;

  int figure_count() const { return static_cast<int>(figures.size()); }
};

// Derives the model; per-figure errors = explicit errors + uniform draws from the ranges,
// seeded by `seed` (a batch uses seed + table_index). Validates the config first.
TableModel build_model(const TableConfig& config, uint64_t seed = 0);

}  // namespace foos::sim2d

// The table as a user describes it: geometry, ball, motors, mechanical errors. Defaults are the
// Tornado-class table of docs/spec.md; a YAML file overrides any of them and is validated at load.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "foos/config/yaml_config.h"

namespace foos::sim2d {

inline constexpr int kSides = 2;        // 0 = home (defends x = -L/2), 1 = away
inline constexpr int kRodsPerSide = 4;  // goalie, defense, midfield, attack
inline constexpr int kRods = kSides * kRodsPerSide;
inline constexpr int kMaxFiguresPerRod = 8;
inline constexpr int kMaxFigures = kRods * kMaxFiguresPerRod;
inline constexpr int kMaxLatencySteps = 64;  // the latency queue's capacity, in physics steps

enum class Role { Goalie = 0, Defense = 1, Midfield = 2, Attack = 3 };

// "home.goalie" ... "away.attack"; index = side * 4 + role.
std::string rod_id(int rod_index);
// -1 when the name is not a rod id.
int rod_index(const std::string& id);

struct FieldConfig {
  double length_m = 1.200;
  double width_m = 0.680;
  double goal_width_m = 0.205;
  double goal_depth_m = 0.080;  // the pocket behind each goal line
};

struct BallConfig {
  double diameter_m = 0.035;
  double mass_kg = 0.022;
  // Rolling resistance as a constant deceleration (Coulomb rolling friction mu_r * g, here
  // mu_r ~ 0.015): a ball rolling on the field slows at this rate whatever its speed.
  double rolling_deceleration_mps2 = 0.15;
  // Extra speed-proportional loss (air, felt), dv/dt = -c * v. Zero by default.
  double linear_damping_per_s = 0.0;
  double wall_restitution = 0.70;
  double figure_restitution = 0.50;
  double wall_friction = 0.10;
  double figure_friction = 0.20;
};

// One figure's shape; the 2.5D model of docs/spec.md uses these.
struct FigureGeometry {
  double axis_height_m = 0.078;     // rod axis above the field
  double foot_length_m = 0.074;     // axis to toe
  double foot_width_m = 0.022;      // along y
  double foot_thickness_m = 0.014;  // along x
};

// How a figure tilted onto the ball holds it.
struct PinConfig {
  // Friction of ball on field and foot. A foot pressing the ball within 2 atan(mu) of straight
  // down jams it (a wedge); a flatter contact pushes it out instead. 0.5: a 53 degree cone.
  double jam_friction = 0.5;
  // A ball that comes into a tilted foot faster than this (along the contact normal) bounces
  // off instead of being held: the Star-Kick paper's "too fast".
  double capture_speed_mps = 1.0;
  // The most lateral acceleration friction passes to a pinned ball; a faster rod slips. Above
  // the lateral motors' 100 m/s^2: a firmly pinned ball follows every move (pull shots).
  double max_drag_accel_mps2 = 150.0;
  // The ball stays pinned while its centre is within foot_width/2 + this of the foot's centre.
  double lateral_margin_m = 0.006;
  // The foot lifting this far off the ball releases it.
  double release_gap_m = 0.001;
  // A foot driven into a pinned ball for this long squeezes it out at squeeze_speed_mps.
  double squeeze_time_s = 0.25;
  double squeeze_speed_mps = 0.5;
};

struct AxisConfig {
  double max_speed = 0;      // m/s (lateral) or rad/s (rotary)
  double max_accel = 0;      // m/s^2 or rad/s^2
  double lag_s = 0.005;      // first-order lag of the drive's speed setpoint
  double latency_s = 0.010;  // actuation latency: a command acts this long after it is given
};

struct RodConfig {
  std::string id;
  double x_m = 0;  // rod axis position along the table
  int figures = 0;
  double spacing_m = 0;  // between neighbouring figures
  double travel_m = 0;   // ± from centre to bumper
  AxisConfig lateral{3.5, 100.0};
  AxisConfig rotary{80.0, 4000.0};
  double lateral_mass_kg = 1.0;         // what a ball impact pushes against along y
  double rotary_inertia_kgm2 = 2.0e-4;  // what a ball impact turns
  double bumper_restitution = 0.3;      // speed ratio of a rebound off a travel-limit bumper
};

// One figure's mechanical error: what the calibration does not know (Star-Kick paper).
struct FigureError {
  std::string rod;  // rod id
  int figure = 0;   // 0 = the figure at the most negative y
  double angle_offset_rad = 0;
  double x_offset_m = 0;
  double y_offset_m = 0;
};

// Errors drawn uniformly from [-range, +range] per figure from the model's seed, added to
// the explicit ones.
struct ErrorRanges {
  double angle_offset_rad = 0;
  double x_offset_m = 0;
  double y_offset_m = 0;
};

struct PhysicsConfig {
  double step_s = 0.001;
  int velocity_iterations = 8;
  int position_iterations = 3;
  // The ball counts as at rest below this speed, and as stuck once at rest out of every
  // figure's reach for stuck_time_s.
  double rest_speed_mps = 0.02;
  double stuck_time_s = 1.0;
};

struct TableConfig {
  FieldConfig field;
  BallConfig ball;
  FigureGeometry figure;
  PinConfig pin;
  PhysicsConfig physics;
  std::vector<RodConfig> rods;  // kRods of them, in index order (see rod_index)
  ErrorRanges random_errors;
  std::vector<FigureError> figure_errors;

  // The default table of docs/spec.md: Tornado-class, 8 rods, 3-man goalie.
  static TableConfig defaults();
};

// Reads a table file (its keys under `table:`) over the defaults. Every key is checked; an
// error is a config::ConfigError naming file, key path and reason.
TableConfig load_table_config(const std::string& file);
TableConfig parse_table_config(const config::Node& table_node);
// Cross-field checks (rods fit the field, latency fits the queue, ...); throws ConfigError.
void validate(const TableConfig& config, const std::string& where = "table");

}  // namespace foos::sim2d

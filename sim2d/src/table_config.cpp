#include "foos/sim2d/table_config.h"

#include <cmath>

namespace foos::sim2d {

using config::ConfigError;
using config::format_number;
using config::in_range;
using config::Node;
using config::non_negative;
using config::positive;

namespace {

constexpr const char* kSideNames[kSides] = {"home", "away"};
constexpr const char* kRoleNames[kRodsPerSide] = {"goalie", "defense", "midfield", "attack"};

struct RodDefault {
  double x_m;  // for home; away mirrors
  int figures;
  double spacing_m;
  double travel_m;
};
// docs/spec.md's default table, index by role.
constexpr RodDefault kRodDefaults[kRodsPerSide] = {
    {-0.525, 3, 0.205, 0.120},
    {-0.375, 2, 0.240, 0.180},
    {-0.075, 5, 0.120, 0.060},
    {+0.225, 3, 0.185, 0.118},
};

void read_axis(const Node& n, AxisConfig& a, bool rotary) {
  a.max_speed = n.number(rotary ? "max_speed_radps" : "max_speed_mps", a.max_speed, positive());
  a.max_accel = n.number(rotary ? "max_accel_radps2" : "max_accel_mps2", a.max_accel, positive());
  a.lag_s = n.number("lag_s", a.lag_s, non_negative());
  a.latency_s = n.number("latency_s", a.latency_s, non_negative());
  n.finish();
}

}  // namespace

std::string rod_id(int rod_index) {
  if (rod_index < 0 || rod_index >= kRods) return "rod?" + std::to_string(rod_index);
  return std::string(kSideNames[rod_index / kRodsPerSide]) + "." +
         kRoleNames[rod_index % kRodsPerSide];
}

int rod_index(const std::string& id) {
  for (int i = 0; i < kRods; ++i)
    if (rod_id(i) == id) return i;
  return -1;
}

TableConfig TableConfig::defaults() {
  TableConfig c;
  for (int i = 0; i < kRods; ++i) {
    const RodDefault& d = kRodDefaults[i % kRodsPerSide];
    RodConfig r;
    r.id = rod_id(i);
    r.x_m = i < kRodsPerSide ? d.x_m : -d.x_m;
    r.figures = d.figures;
    r.spacing_m = d.spacing_m;
    r.travel_m = d.travel_m;
    // More figures, more to turn: a ~35 g figure spread over ~0.1 m below and above the axis
    // is ~8e-5 kg m^2, plus the rod's own.
    r.rotary_inertia_kgm2 = 2.0e-5 + d.figures * 8.0e-5;
    r.lateral_mass_kg = 0.6 + d.figures * 0.05;
    c.rods.push_back(r);
  }
  return c;
}

TableConfig parse_table_config(const Node& t) {
  TableConfig c = TableConfig::defaults();

  const Node field = t.child("field");
  c.field.length_m = field.number("length_m", c.field.length_m, positive());
  c.field.width_m = field.number("width_m", c.field.width_m, positive());
  c.field.goal_width_m = field.number("goal_width_m", c.field.goal_width_m, positive());
  c.field.goal_depth_m = field.number("goal_depth_m", c.field.goal_depth_m, positive());
  field.finish();

  const Node ball = t.child("ball");
  c.ball.diameter_m = ball.number("diameter_m", c.ball.diameter_m, positive());
  c.ball.mass_kg = ball.number("mass_kg", c.ball.mass_kg, positive());
  c.ball.rolling_deceleration_mps2 =
      ball.number("rolling_deceleration_mps2", c.ball.rolling_deceleration_mps2, non_negative());
  c.ball.linear_damping_per_s =
      ball.number("linear_damping_per_s", c.ball.linear_damping_per_s, non_negative());
  c.ball.wall_restitution =
      ball.number("wall_restitution", c.ball.wall_restitution, in_range(0, 1));
  c.ball.figure_restitution =
      ball.number("figure_restitution", c.ball.figure_restitution, in_range(0, 1));
  c.ball.wall_friction = ball.number("wall_friction", c.ball.wall_friction, non_negative());
  c.ball.figure_friction = ball.number("figure_friction", c.ball.figure_friction, non_negative());
  ball.finish();

  const Node fig = t.child("figure");
  c.figure.axis_height_m = fig.number("axis_height_m", c.figure.axis_height_m, positive());
  c.figure.foot_length_m = fig.number("foot_length_m", c.figure.foot_length_m, positive());
  c.figure.foot_width_m = fig.number("foot_width_m", c.figure.foot_width_m, positive());
  c.figure.foot_thickness_m = fig.number("foot_thickness_m", c.figure.foot_thickness_m, positive());
  fig.finish();

  const Node pin = t.child("pin");
  c.pin.jam_friction = pin.number("jam_friction", c.pin.jam_friction, non_negative());
  c.pin.capture_speed_mps =
      pin.number("capture_speed_mps", c.pin.capture_speed_mps, non_negative());
  c.pin.max_drag_accel_mps2 =
      pin.number("max_drag_accel_mps2", c.pin.max_drag_accel_mps2, non_negative());
  c.pin.lateral_margin_m = pin.number("lateral_margin_m", c.pin.lateral_margin_m, non_negative());
  c.pin.release_gap_m = pin.number("release_gap_m", c.pin.release_gap_m, non_negative());
  c.pin.squeeze_time_s = pin.number("squeeze_time_s", c.pin.squeeze_time_s, positive());
  c.pin.squeeze_speed_mps =
      pin.number("squeeze_speed_mps", c.pin.squeeze_speed_mps, non_negative());
  pin.finish();

  const Node ph = t.child("physics");
  c.physics.step_s = ph.number("step_s", c.physics.step_s, in_range(1e-5, 0.01));
  c.physics.velocity_iterations =
      ph.integer("velocity_iterations", c.physics.velocity_iterations, in_range(1, 100));
  c.physics.position_iterations =
      ph.integer("position_iterations", c.physics.position_iterations, in_range(1, 100));
  c.physics.rest_speed_mps = ph.number("rest_speed_mps", c.physics.rest_speed_mps, positive());
  c.physics.stuck_time_s = ph.number("stuck_time_s", c.physics.stuck_time_s, positive());
  ph.finish();

  // Motor settings for every rod; a rod's own `lateral` / `rotary` keys override them.
  const Node motors = t.child("motors");
  if (motors.has("lateral") || motors.has("rotary")) {
    AxisConfig lat = c.rods[0].lateral, rot = c.rods[0].rotary;
    read_axis(motors.child("lateral"), lat, false);
    read_axis(motors.child("rotary"), rot, true);
    for (RodConfig& rc : c.rods) rc.lateral = lat, rc.rotary = rot;
  }
  motors.finish();

  std::vector<bool> seen(kRods, false);
  for (const Node& r : t.items("rods")) {
    const std::string id = r.require_string("id");
    const int idx = rod_index(id);
    if (idx < 0)
      r.fail("id", "'" + id + "' is not a rod id (home|away).(goalie|defense|midfield|attack)");
    if (seen[idx]) r.fail("id", "rod '" + id + "' is listed twice");
    seen[idx] = true;
    RodConfig& rc = c.rods[idx];
    rc.x_m = r.number("x_m", rc.x_m);
    rc.figures = r.integer("figures", rc.figures, in_range(1, kMaxFiguresPerRod));
    rc.spacing_m = r.number("spacing_m", rc.spacing_m, positive());
    rc.travel_m = r.number("travel_m", rc.travel_m, positive());
    rc.lateral_mass_kg = r.number("lateral_mass_kg", rc.lateral_mass_kg, positive());
    rc.rotary_inertia_kgm2 = r.number("rotary_inertia_kgm2", rc.rotary_inertia_kgm2, positive());
    rc.bumper_restitution = r.number("bumper_restitution", rc.bumper_restitution, in_range(0, 1));
    read_axis(r.child("lateral"), rc.lateral, false);
    read_axis(r.child("rotary"), rc.rotary, true);
    r.finish();
  }

  const Node err = t.child("mechanical_errors");
  const Node range = err.child("random");
  c.random_errors.angle_offset_rad =
      range.number("angle_offset_rad", c.random_errors.angle_offset_rad, non_negative());
  c.random_errors.x_offset_m =
      range.number("x_offset_m", c.random_errors.x_offset_m, non_negative());
  c.random_errors.y_offset_m =
      range.number("y_offset_m", c.random_errors.y_offset_m, non_negative());
  range.finish();
  for (const Node& f : err.items("figures")) {
    FigureError fe;
    fe.rod = f.require_string("rod");
    const int idx = rod_index(fe.rod);
    if (idx < 0) f.fail("rod", "'" + fe.rod + "' is not a rod id");
    fe.figure = f.require_integer("figure", in_range(0, c.rods[idx].figures - 1));
    fe.angle_offset_rad = f.number("angle_offset_rad", 0.0, in_range(-0.5, 0.5));
    fe.x_offset_m = f.number("x_offset_m", 0.0, in_range(-0.02, 0.02));
    fe.y_offset_m = f.number("y_offset_m", 0.0, in_range(-0.02, 0.02));
    f.finish();
    c.figure_errors.push_back(fe);
  }
  err.finish();
  t.finish();

  validate(c, t.file().empty() ? t.path() : t.file() + ": " + t.path());
  return c;
}

TableConfig load_table_config(const std::string& file) {
  const Node root = Node::load_file(file);
  const Node table = root.child("table");
  root.finish();
  return parse_table_config(table);
}

void validate(const TableConfig& c, const std::string& where) {
  auto fail = [&](const std::string& key, const std::string& reason) {
    throw ConfigError(where + "." + key + ": " + reason);
  };
  const double r = c.ball.diameter_m / 2;
  if (c.field.goal_width_m >= c.field.width_m)
    fail("field.goal_width_m", "must be < field.width_m (" + format_number(c.field.width_m) +
                                   "), got " + format_number(c.field.goal_width_m));
  if (c.field.goal_width_m <= c.ball.diameter_m)
    fail("field.goal_width_m", "must be wider than the ball (" + format_number(c.ball.diameter_m) +
                                   " m), got " + format_number(c.field.goal_width_m));
  if (c.field.goal_depth_m <= c.ball.diameter_m)
    fail("field.goal_depth_m", "must be deeper than the ball (" + format_number(c.ball.diameter_m) +
                                   " m), got " + format_number(c.field.goal_depth_m));
  if (c.figure.foot_length_m >= c.figure.axis_height_m)
    fail("figure.foot_length_m", "must be < figure.axis_height_m (the toe would hit the field)");
  if (c.figure.axis_height_m - c.figure.foot_length_m >= c.ball.diameter_m)
    fail("figure.foot_length_m",
         "too short: the toe never reaches the ball (axis_height_m - "
         "foot_length_m must be < ball.diameter_m)");
  if (c.figure.axis_height_m <= r) fail("figure.axis_height_m", "must be above the ball's centre");
  if (static_cast<int>(c.rods.size()) != kRods)
    fail("rods", "must have " + std::to_string(kRods) + " rods");
  for (int i = 0; i < kRods; ++i) {
    const RodConfig& rc = c.rods[i];
    const std::string key = "rods[" + std::to_string(i) + "]";
    if (rc.travel_m <= 0) fail(key + ".travel_m", "must be > 0, got " + format_number(rc.travel_m));
    if (std::abs(rc.x_m) + c.figure.foot_length_m > c.field.length_m / 2)
      fail(key + ".x_m", "the rod's figures must fit inside the field (|x_m| <= " +
                             format_number(c.field.length_m / 2 - c.figure.foot_length_m) +
                             "), got " + format_number(rc.x_m));
    const double span =
        (rc.figures - 1) * rc.spacing_m / 2 + rc.travel_m + c.figure.foot_width_m / 2;
    if (span > c.field.width_m / 2)
      fail(key + ".travel_m",
           "the outer figure would leave the field (figures, spacing_m and "
           "travel_m reach " +
               format_number(span) + " m > half width " + format_number(c.field.width_m / 2) + ")");
    if (rc.figures > 1 && rc.spacing_m <= c.figure.foot_width_m)
      fail(key + ".spacing_m", "must be > figure.foot_width_m");
    for (const AxisConfig* a : {&rc.lateral, &rc.rotary}) {
      const std::string ak = key + (a == &rc.lateral ? ".lateral" : ".rotary");
      const double steps = a->latency_s / c.physics.step_s;
      if (steps > kMaxLatencySteps - 1)
        fail(ak + ".latency_s", "at most " +
                                    format_number((kMaxLatencySteps - 1) * c.physics.step_s) +
                                    " s at this physics step, got " + format_number(a->latency_s));
    }
  }
}

}  // namespace foos::sim2d

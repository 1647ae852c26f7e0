#include "foos/sim2d/table_model.h"

#include <cmath>
#include <random>

#include "foot_geometry.h"

namespace foos::sim2d {

namespace {

// Uniform in [-range, range], the same on every platform (std distributions are not).
double symmetric_uniform(std::mt19937_64& rng, double range) {
  const double unit = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return range * (2.0 * unit - 1.0);
}

void hash_mix(uint64_t& h, double v) {
  uint64_t bits;
  static_assert(sizeof bits == sizeof v);
  __builtin_memcpy(&bits, &v, sizeof bits);
  for (int i = 0; i < 8; ++i) {
    h ^= (bits >> (8 * i)) & 0xff;
    h *= 1099511628211ull;
  }
}

AxisModel axis_model(const AxisConfig& a, double step_s) {
  return {a.max_speed, a.max_accel, a.lag_s, static_cast<int>(std::lround(a.latency_s / step_s))};
}

}  // namespace

TableModel build_model(const TableConfig& config, uint64_t seed) {
  validate(config);
  TableModel m;
  m.config = config;
  m.seed = seed;
  m.half_length_m = config.field.length_m / 2;
  m.half_width_m = config.field.width_m / 2;
  m.goal_half_width_m = config.field.goal_width_m / 2;
  m.goal_depth_m = config.field.goal_depth_m;
  m.ball_radius_m = config.ball.diameter_m / 2;
  m.ball_mass_kg = config.ball.mass_kg;
  m.axis_height_m = config.figure.axis_height_m;
  m.foot_length_m = config.figure.foot_length_m;
  m.foot_half_width_m = config.figure.foot_width_m / 2;
  m.foot_half_thickness_m = config.figure.foot_thickness_m / 2;
  m.contact_depth_m = m.axis_height_m - m.ball_radius_m;
  m.block_angle_rad = std::acos(std::min(1.0, m.contact_depth_m / m.foot_length_m));
  // The toe clears the ball once its tip, half the foot's thickness included, is above the
  // ball's top: the contact distance of the foot's geometry (foot_geometry.h).
  m.roll_under_angle_rad = std::acos(std::clamp(
      (m.axis_height_m - 2 * m.ball_radius_m - m.foot_half_thickness_m) / m.foot_length_m, -1.0,
      1.0));
  m.block_reach_x_m = m.contact_depth_m * std::tan(m.block_angle_rad) +
                      m.foot_half_thickness_m / std::cos(m.block_angle_rad) + m.ball_radius_m;
  // The farthest ball centre any tilt of the foot still touches: scan the tilt.
  m.reach_x_m = m.block_reach_x_m;
  const double touch = detail::contact_distance(m);
  for (double phi = 0; phi < M_PI / 2; phi += 1e-3) {
    const double tx = m.foot_length_m * std::sin(phi);
    const double tz = m.axis_height_m - m.foot_length_m * std::cos(phi);
    const double dz = tz - m.ball_radius_m;
    if (std::abs(dz) <= touch)
      m.reach_x_m = std::max(m.reach_x_m, tx + std::sqrt(touch * touch - dz * dz));
  }
  m.step_s = config.physics.step_s;

  std::mt19937_64 rng(seed);
  for (int i = 0; i < kRods; ++i) {
    const RodConfig& rc = config.rods[i];
    RodModel& r = m.rods[i];
    r.side = i / kRodsPerSide;
    r.role = static_cast<Role>(i % kRodsPerSide);
    r.x_m = rc.x_m;
    r.travel_m = rc.travel_m;
    r.lateral = axis_model(rc.lateral, m.step_s);
    r.rotary = axis_model(rc.rotary, m.step_s);
    r.lateral_mass_kg = rc.lateral_mass_kg;
    r.rotary_inertia_kgm2 = rc.rotary_inertia_kgm2;
    r.bumper_restitution = rc.bumper_restitution;
    r.first_figure = m.figure_count();
    r.figure_count = rc.figures;
    for (int k = 0; k < rc.figures; ++k) {
      FigureModel f;
      f.rod = i;
      f.index_on_rod = k;
      f.y_on_rod_m = (k - (rc.figures - 1) / 2.0) * rc.spacing_m;
      // Draw all three always, so one range changing leaves the others' draws alone.
      f.angle_offset_rad = symmetric_uniform(rng, config.random_errors.angle_offset_rad);
      f.x_offset_m = symmetric_uniform(rng, config.random_errors.x_offset_m);
      f.y_on_rod_m += symmetric_uniform(rng, config.random_errors.y_offset_m);
      m.figures.push_back(f);
    }
  }
  for (const FigureError& e : config.figure_errors) {
    FigureModel& f = m.figures[m.rods[rod_index(e.rod)].first_figure + e.figure];
    f.angle_offset_rad += e.angle_offset_rad;
    f.x_offset_m += e.x_offset_m;
    f.y_on_rod_m += e.y_offset_m;
  }

  uint64_t h = 14695981039346656037ull;
  for (double v :
       {m.half_length_m, m.half_width_m, m.goal_half_width_m, m.goal_depth_m, m.ball_radius_m,
        m.ball_mass_kg, m.foot_half_width_m, m.foot_half_thickness_m, config.ball.wall_restitution,
        config.ball.figure_restitution, config.ball.wall_friction, config.ball.figure_friction})
    hash_mix(h, v);
  for (const RodModel& r : m.rods) hash_mix(h, r.figure_count);
  m.geometry_hash = h;
  return m;
}

}  // namespace foos::sim2d

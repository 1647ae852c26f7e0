#include "foos/starkick/table_rig.h"

#include <algorithm>
#include <cmath>

#include "foos/starkick/session.h"

namespace foos::starkick {

namespace {

constexpr double kRaised_rad = 1.5708;  // horizontal: every ball rolls under

}  // namespace

sim2d::TableModel rig_model(const RigConfig& config, uint64_t seed) {
  sim2d::TableConfig tc = sim2d::TableConfig::defaults();
  tc.random_errors.angle_offset_rad = config.angle_error_range_rad;
  tc.random_errors.x_offset_m = config.x_error_range_m;
  tc.random_errors.y_offset_m = config.y_error_range_m;
  return sim2d::build_model(tc, seed);
}

TableRig::TableRig(const RigConfig& config, uint64_t seed)
    : config_(config),
      model_(rig_model(config, seed)),
      state_(sim2d::initial_state(model_)),
      loop_(model_),
      sensor_(config.sensor, model_, seed ^ 0x5eed5eedull),
      rng_(seed * 6364136223846793005ull + 0x0d21e5ull) {
  loop_.drive_only({config.rod});  // the other rods stay where reset() placed them, holding
}

double TableRig::figure_nominal_y_m() const {
  const sim2d::RodConfig& rc = model_.config.rods[config_.rod];
  return (config_.figure_on_rod - (rc.figures - 1) / 2.0) * rc.spacing_m;
}

sim2d::TableState trial_table(const sim2d::TableModel& model, const RigConfig& config,
                              double lateral_m, double angle_rad) {
  sim2d::TableState s = sim2d::initial_state(model);
  for (int rod = 0; rod < sim2d::kRods; ++rod) sim2d::place_rod(model, s, rod, 0, kRaised_rad);
  sim2d::place_rod(model, s, config.rod, lateral_m, angle_rad);
  sim2d::place_rod(model, s, 4, config.goalie_lateral_m, 0.0);  // away.goalie upright
  return s;
}

void TableRig::reset(double lateral_m, double angle_rad) {
  const RepeatabilityConfig& r = config_.repeatability;
  std::normal_distribution<double> unit(0.0, 1.0);
  const double lateral_error = r.lateral_sigma_m * unit(rng_);
  const double angle_error = r.angle_sigma_rad * unit(rng_);
  state_ = trial_table(model_, config_, lateral_m + lateral_error, angle_rad + angle_error);
  loop_.reset();
  loop_.rod(config_.rod).set_command(control::RodCommand{}, state_.time_s);  // hold
  sensor_.reset();
  next_tick_s_ = state_.time_s;
  pending_.reset();
}

void TableRig::pass(double speed_mps, double vy_mps) {
  sim2d::place_ball(state_, config_.pass.x_m, config_.pass.y_m, speed_mps, vy_mps);
}

double TableRig::draw_pass_speed(std::mt19937_64& rng) const {
  return starkick::draw_pass_speed(config_.pass, rng);
}

control::CommandResult TableRig::command(const control::RodCommand& c) {
  const control::CommandResult ok = control::validate_command(c);
  if (!ok.ok) return ok;
  std::uniform_real_distribution<double> delay(0.0, config_.repeatability.command_delay_max_s);
  pending_ = c;
  pending_start_s_ = state_.time_s + delay(rng_);
  return ok;
}

control::RodFeedback TableRig::feedback() const {
  const sim2d::RodState& r = state_.rods[config_.rod];
  return {state_.time_s, r.lateral.position, r.rotary.position};
}

std::vector<sim2d::Event> TableRig::run(double duration_s, const std::function<bool()>& on_tick) {
  std::vector<sim2d::Event> events;
  const auto steps = static_cast<long>(std::lround(duration_s / model_.step_s));
  for (long k = 0; k < steps; ++k) {
    if (on_tick && state_.time_s + 1e-9 >= next_tick_s_) {
      next_tick_s_ += config_.decision_period_s;
      if (!on_tick()) break;
    }
    if (pending_ && state_.time_s + 1e-9 >= pending_start_s_) {
      loop_.rod(config_.rod).set_command(*pending_, state_.time_s);
      pending_.reset();
    }
    loop_.step(model_, state_, &events);
    sensor_.observe(state_);
  }
  return events;
}

}  // namespace foos::starkick

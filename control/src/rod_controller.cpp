#include "foos/control/rod_controller.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace foos::control {

namespace {

// Times this close count as equal, so that a schedule on the control tick's grid (arrival +
// 20 ms) lands on the tick it names despite rounding in the sums.
constexpr double kTimeTolerance_s = 1e-9;

const ControllerConfig& validated(const ControllerConfig& config) {
  validate_controller_config(config);
  return config;
}

AxisOutput power(double u) {
  return {false, u};
}
constexpr AxisOutput kHold{};

AxisOutput discrete_output(double v) {
  return v == 0 ? kHold : power(v);
}

// Between primitives the last one's power continues; before the first and from end_s: hold.
AxisOutput primitive_output(const AxisPrimitives& p, double t_s) {
  if (t_s + kTimeTolerance_s >= p.end_s) return kHold;
  const Primitive* active = nullptr;
  for (const Primitive& step : p.steps) {
    if (step.start_s > t_s + kTimeTolerance_s) break;
    active = &step;
  }
  return active ? power(active->u) : kHold;
}

AxisOutput clamp_speed(AxisOutput out, double max_u) {
  if (!out.hold) out.u = std::clamp(out.u, -max_u, max_u);
  return out;
}

}  // namespace

double wrap_angle(double x_rad) {
  constexpr double kPi = std::numbers::pi;
  double w = std::remainder(x_rad, 2 * kPi);  // [-pi, pi]
  if (w >= kPi) w -= 2 * kPi;
  return w;
}

RodController::RodController(const ControllerConfig& config)
    : config_(validated(config)),
      max_lateral_u_(config.limits.max_lateral_speed_mps / config.motor.lateral_mps),
      max_rotary_u_(config.limits.max_angular_speed_radps / config.motor.angular_radps),
      lateral_pid_(config.lateral_pid, max_lateral_u_),
      rotary_pid_(config.rotary_pid, max_rotary_u_) {}

CommandResult RodController::set_command(const RodCommand& command, double now_s) {
  CommandResult result = validate_command(command);
  if (result.ok && !std::isfinite(now_s)) result = {false, "now_s: not a finite number"};
  if (!result.ok) {
    ++refused_commands_;
    return result;
  }
  command_ = command;
  arrival_s_ = now_s;
  in_force_s_ = config_.watchdog_s;
  if (command.mode == Mode::Primitives) {
    in_force_s_ =
        std::max({in_force_s_, command.lateral_primitives.end_s, command.rotary_primitives.end_s});
  }
  has_command_ = true;
  watchdog_tripped_ = false;
  return result;
}

RodOutput RodController::update(const RodFeedback& fb) {
  if (!std::isfinite(fb.time_s) || !std::isfinite(fb.lateral_m) || !std::isfinite(fb.angle_rad)) {
    ++bad_feedbacks_;
    return {};
  }
  double dt_s = 0;
  if (has_feedback_) {
    dt_s = fb.time_s - last_feedback_.time_s;
    if (dt_s > 0) {
      lateral_speed_mps_ = (fb.lateral_m - last_feedback_.lateral_m) / dt_s;
      angular_speed_radps_ = (fb.angle_rad - last_feedback_.angle_rad) / dt_s;
    } else if (dt_s < 0) {
      lateral_speed_mps_ = angular_speed_radps_ = 0;  // the clock restarted
    }
  }
  // A repeated sample (dt = 0) keeps the earlier one as the base of the next difference.
  if (!has_feedback_ || dt_s != 0) last_feedback_ = fb;
  has_feedback_ = true;

  const double since_arrival_s = fb.time_s - arrival_s_;
  if (has_command_ && !watchdog_tripped_ &&
      (since_arrival_s > in_force_s_ + kTimeTolerance_s || since_arrival_s < -config_.watchdog_s)) {
    watchdog_tripped_ = true;
    ++watchdog_trips_;
  }
  const Mode mode = has_command_ && !watchdog_tripped_ ? command_.mode : Mode::Hold;
  if (mode != Mode::Target) pid_running_ = false;

  RodOutput out;
  switch (mode) {
    case Mode::Hold:
      break;
    case Mode::Power:
      out = {power(command_.lateral), power(command_.rotary)};
      break;
    case Mode::Discrete:
      out = {discrete_output(command_.lateral), discrete_output(command_.rotary)};
      break;
    case Mode::Target:
      out = target_output(fb, dt_s);
      break;
    case Mode::Primitives:
      out = {primitive_output(command_.lateral_primitives, since_arrival_s),
             primitive_output(command_.rotary_primitives, since_arrival_s)};
      break;
  }
  out.lateral = limit_lateral(clamp_speed(out.lateral, max_lateral_u_), fb.lateral_m);
  out.rotary = clamp_speed(out.rotary, max_rotary_u_);
  return out;
}

RodOutput RodController::target_output(const RodFeedback& fb, double dt_s) {
  if (!pid_running_) {
    // An integral from an earlier target episode means nothing for this one.
    lateral_pid_.reset();
    rotary_pid_.reset();
    pid_running_ = true;
  }
  const double reach_m = config_.limits.travel_m - config_.limits.travel_margin_m;
  const double target_m = std::clamp(command_.lateral * config_.limits.travel_m, -reach_m, reach_m);
  const double lateral_error_m = target_m - fb.lateral_m;
  const double angle_error_rad = wrap_angle(command_.rotary - fb.angle_rad);
  return {power(lateral_pid_.update_error(lateral_error_m, lateral_speed_mps_, dt_s)),
          power(rotary_pid_.update_error(angle_error_rad, angular_speed_radps_, dt_s))};
}

// Pushing a stalled rod against its bumper heats the motor and wears the stop.
AxisOutput RodController::limit_lateral(AxisOutput out, double x_m) const {
  if (out.hold) return out;
  const double edge_m = config_.limits.travel_m - config_.limits.travel_margin_m;
  if ((x_m >= edge_m && out.u > 0) || (x_m <= -edge_m && out.u < 0)) return kHold;
  return out;
}

}  // namespace foos::control

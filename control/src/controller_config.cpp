#include "foos/control/controller_config.h"

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

namespace foos::control {

namespace {

using foos::config::all_of;
using foos::config::at_most;
using foos::config::Node;
using foos::config::non_negative;
using foos::config::positive;

PidGains load_gains(const Node& node, const PidGains& fallback) {
  PidGains g;
  g.kp = node.number("kp", fallback.kp, non_negative());
  g.ki = node.number("ki", fallback.ki, non_negative());
  g.kd = node.number("kd", fallback.kd, non_negative());
  g.integral_limit = node.number("integral_limit", fallback.integral_limit, non_negative());
  return g;
}

void demand(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("ControllerConfig: " + what);
}

// Names the key the bound comes from, so the reader knows which of the two to change.
foos::config::NumberCheck at_most_motor(double motor_speed, const std::string& motor_key) {
  return [=](double v) -> std::optional<std::string> {
    if (v <= motor_speed) return std::nullopt;
    return "must be <= " + motor_key + " (" + foos::config::format_number(motor_speed) + ")";
  };
}

bool finite_at_least(double v, double lo) {
  return std::isfinite(v) && v >= lo;
}

void demand_gains(const PidGains& g, const std::string& name) {
  demand(finite_at_least(g.kp, 0) && finite_at_least(g.ki, 0) && finite_at_least(g.kd, 0) &&
             finite_at_least(g.integral_limit, 0),
         name + ": gains must be finite and >= 0");
}

}  // namespace

void validate_controller_config(const ControllerConfig& c) {
  demand_gains(c.lateral_pid, "lateral_pid");
  demand_gains(c.rotary_pid, "rotary_pid");
  demand(std::isfinite(c.watchdog_s) && c.watchdog_s > 0, "watchdog_s must be > 0");
  demand(std::isfinite(c.motor.lateral_mps) && c.motor.lateral_mps > 0,
         "motor.lateral_mps must be > 0");
  demand(std::isfinite(c.motor.angular_radps) && c.motor.angular_radps > 0,
         "motor.angular_radps must be > 0");
  const RodLimits& l = c.limits;
  demand(std::isfinite(l.travel_m) && l.travel_m > 0, "limits.travel_m must be > 0");
  demand(finite_at_least(l.travel_margin_m, 0) && l.travel_margin_m < l.travel_m,
         "limits.travel_margin_m must be in [0, travel_m)");
  demand(l.max_lateral_speed_mps > 0 && l.max_lateral_speed_mps <= c.motor.lateral_mps,
         "limits.max_lateral_speed_mps must be in (0, motor.lateral_mps]");
  demand(l.max_angular_speed_radps > 0 && l.max_angular_speed_radps <= c.motor.angular_radps,
         "limits.max_angular_speed_radps must be in (0, motor.angular_radps]");
}

ControllerConfig load_controller_config(const Node& node) {
  const ControllerConfig defaults;
  ControllerConfig c;
  c.watchdog_s = node.number("watchdog_s", defaults.watchdog_s, positive());
  // The margin must leave room to move on the shortest rod (midfield, ±0.060 m).
  c.limits.travel_margin_m = node.number("travel_margin_m", defaults.limits.travel_margin_m,
                                         all_of({non_negative(), at_most(0.05)}));

  const Node lateral = node.child("lateral");
  c.lateral_pid = load_gains(lateral, defaults.lateral_pid);
  c.motor.lateral_mps = lateral.number("motor_speed_mps", defaults.motor.lateral_mps, positive());
  c.limits.max_lateral_speed_mps =
      lateral.number("max_speed_mps", c.motor.lateral_mps,
                     all_of({positive(), at_most_motor(c.motor.lateral_mps, "motor_speed_mps")}));
  lateral.finish();

  const Node rotary = node.child("rotary");
  c.rotary_pid = load_gains(rotary, defaults.rotary_pid);
  c.motor.angular_radps =
      rotary.number("motor_speed_radps", defaults.motor.angular_radps, positive());
  c.limits.max_angular_speed_radps = rotary.number(
      "max_speed_radps", c.motor.angular_radps,
      all_of({positive(), at_most_motor(c.motor.angular_radps, "motor_speed_radps")}));
  rotary.finish();

  node.finish();
  return c;
}

}  // namespace foos::control

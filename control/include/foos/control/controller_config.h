// Settings of the rod controller: PID gains per axis, the watchdog, and the limits it enforces
// on every rod whatever the caller asks; read from YAML with defaults and checks.
#pragma once

#include "foos/config/yaml_config.h"
#include "foos/control/pid.h"

namespace foos::control {

// The speed each drive runs at u = 1: what a normalised power means.
struct MotorSpeeds {
  double lateral_mps = 3.5;
  double angular_radps = 80.0;
};

// Enforced by RodController on every command.
struct RodLimits {
  double travel_m = 0.120;                // ± centre to bumper; per rod, from the table config
  double travel_margin_m = 0.005;         // no pushing outward closer than this to the bumper
  double max_lateral_speed_mps = 3.5;     // <= MotorSpeeds::lateral_mps
  double max_angular_speed_radps = 80.0;  // <= MotorSpeeds::angular_radps
};

struct ControllerConfig {
  // Tuned on the default plant (10 ms latency, 5 ms lag, acceleration-limited speed servo):
  // see tests/control/test_rod_controller.cpp for the settle times they give.
  // kd/kp = 5 ms on both axes. No integral: the drive is a speed servo, so the loop integrates
  // already and P alone leaves no steady-state error on a free rod (set ki for friction).
  PidGains lateral_pid{.kp = 8.0, .ki = 0.0, .kd = 0.04, .integral_limit = 0.2};     // per m
  PidGains rotary_pid{.kp = 0.35, .ki = 0.0, .kd = 0.00175, .integral_limit = 0.2};  // per rad
  double watchdog_s = 0.1;  // hold when no command was accepted for this long
  MotorSpeeds motor;
  RodLimits limits;
};

// Throws std::invalid_argument naming the first bad member (for configs built in code).
void validate_controller_config(const ControllerConfig& config);

// Reads the controller's own map, e.g. `root.child("control")`, and refuses unknown keys in it:
//   watchdog_s, travel_margin_m,
//   lateral: {kp, ki, kd, integral_limit, motor_speed_mps, max_speed_mps},
//   rotary:  {kp, ki, kd, integral_limit, motor_speed_radps, max_speed_radps}.
// Absent keys keep the defaults above. travel_m is not read: it is per rod and belongs to the
// table config, so the caller sets limits.travel_m for each rod's controller.
// Throws foos::config::ConfigError naming file and key path.
ControllerConfig load_controller_config(const foos::config::Node& node);

}  // namespace foos::control

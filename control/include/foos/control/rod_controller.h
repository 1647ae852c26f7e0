// One rod's controller: takes agents' commands (50 Hz), turns them into motor outputs at the
// control rate (1 kHz), and enforces travel and speed limits and a command watchdog.
#pragma once

#include <cstdint>

#include "foos/control/controller_config.h"
#include "foos/control/pid.h"
#include "foos/control/rod_command.h"

namespace foos::control {

// Times (command arrival, feedback) are on one clock: the feedback's, i.e. simulation time in
// lockstep, the drive's clock on a real table.
//
// Watchdog: a command stays in force until watchdog_s after its arrival; a primitive sequence
// is itself a plan with an end, so it stays in force until max(watchdog_s, its longest end_s)
// and is never cut short (end_s <= 10 s bounds the blind time). After that the rod holds both
// axes until the next accepted command. A command whose arrival lies more than watchdog_s in
// the feedback's future (the clock was reset, or two clocks are mixed) trips it as well.
class RodController {
 public:
  // Throws std::invalid_argument for an invalid config (validate_controller_config).
  explicit RodController(const ControllerConfig& config);

  // Refused commands leave the command in force untouched.
  CommandResult set_command(const RodCommand& command, double now_s);
  // A feedback with a non-finite number gives hold on both axes and is otherwise ignored.
  RodOutput update(const RodFeedback& feedback);

  const RodCommand& command() const { return command_; }
  const RodLimits& limits() const { return config_.limits; }
  bool watchdog_tripped() const { return watchdog_tripped_; }
  std::uint64_t watchdog_trips() const { return watchdog_trips_; }
  std::uint64_t refused_commands() const { return refused_commands_; }
  std::uint64_t bad_feedbacks() const { return bad_feedbacks_; }
  // Estimated from successive feedbacks.
  double lateral_speed_mps() const { return lateral_speed_mps_; }
  double angular_speed_radps() const { return angular_speed_radps_; }

 private:
  RodOutput target_output(const RodFeedback& feedback, double dt_s);
  AxisOutput limit_lateral(AxisOutput out, double lateral_m) const;

  ControllerConfig config_;
  double max_lateral_u_;  // the speed limit as a power: max_lateral_speed_mps / motor speed
  double max_rotary_u_;   // likewise for max_angular_speed_radps
  Pid lateral_pid_, rotary_pid_;

  // command
  RodCommand command_;
  double arrival_s_ = 0;
  double in_force_s_ = 0;  // how long after arrival the watchdog lets the command run
  bool has_command_ = false;
  bool watchdog_tripped_ = false;
  bool pid_running_ = false;  // false: the PIDs start afresh on the next Target output

  // feedback
  RodFeedback last_feedback_;
  bool has_feedback_ = false;
  double lateral_speed_mps_ = 0;
  double angular_speed_radps_ = 0;

  std::uint64_t watchdog_trips_ = 0;
  std::uint64_t refused_commands_ = 0;
  std::uint64_t bad_feedbacks_ = 0;
};

// x wrapped to [-pi, pi).
double wrap_angle(double x_rad);

}  // namespace foos::control

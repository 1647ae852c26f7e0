// One side's rod control as a plain system: side-frame rod commands and the table's encoder
// readings in, motor commands out. Four RodControllers (goalie .. attack) whose travel comes
// from the table model, so the travel and speed limits and the watchdog are enforced here,
// whoever the caller is: foos-control on DDS, the in-process table loop, the learning tasks,
// Star-Kick's rig and the scenario runner all drive rods through this one class.
#pragma once

#include <array>
#include <cstdint>

#include "foos/control/controller_config.h"
#include "foos/control/rod_controller.h"
#include "foos/sim2d/frames.h"
#include "foos/sim2d/step.h"

namespace foos::control {

using sim2d::kRodsPerSide;
using sim2d::Role;

// What a table's encoders read at one instant, every rod, table frame (foos/rod_feedback).
struct TableFeedback {
  double time_s = 0;
  std::array<double, sim2d::kRods> lateral_m{};
  std::array<double, sim2d::kRods> angle_rad{};
};
// The encoders of a simulated table: its rods' positions now.
TableFeedback feedback_of(const sim2d::TableState& state);

// A side's motor outputs, by role, table frame.
using SideOutput = std::array<RodOutput, kRodsPerSide>;
using SideMotors = std::array<sim2d::RodMotorCommand, kRodsPerSide>;

// A controller output as the motor command the simulator and the drives take.
sim2d::AxisCommand to_motor(const AxisOutput& output);
SideMotors to_motors(const SideOutput& output);

// `base` with the travel of table rod `rod`: the one place a rod's controller gets its limits.
// Throws std::invalid_argument naming the rod when the result is invalid
// (validate_controller_config).
ControllerConfig rod_controller_config(const sim2d::TableModel& model, int rod,
                                       const ControllerConfig& base = {});

// A side-frame command to the table frame of the controller and the motors: lateral and
// rotary values (power, discrete, targets) and every primitive's u change sign for the away
// side; hold is hold. Its own inverse.
RodCommand command_to_table_frame(int side, const RodCommand& side_command);

class SideController {
 public:
  // Throws std::invalid_argument for a side other than 0 or 1 or a config invalid for one of
  // the side's rods (rod_controller_config).
  SideController(const sim2d::TableModel& model, int side, const ControllerConfig& config = {});

  int side() const { return side_; }

  // A player's decision: each role's side-frame command, mirrored to the table frame and
  // checked by its rod's controller; a refused one leaves that rod's command in force.
  std::array<CommandResult, kRodsPerSide> command(
      const std::array<RodCommand, kRodsPerSide>& side_commands, double now_s);
  CommandResult command(Role role, const RodCommand& side_command, double now_s);
  // A command already in the table frame (scenario files, Star-Kick's rig).
  CommandResult command_table_frame(Role role, const RodCommand& table_command, double now_s);

  // One control step on the encoders' readings: every rod's output (hold for a rod that has
  // no command in force).
  SideOutput update(const TableFeedback& feedback);

  // Fresh controllers (no command: hold), as at construction; for one rod or all.
  void reset(Role role);
  void reset();

  RodController& rod(Role role) { return rods_[static_cast<int>(role)]; }
  const RodController& rod(Role role) const { return rods_[static_cast<int>(role)]; }
  std::uint64_t watchdog_trips() const;
  std::uint64_t refused_commands() const;

 private:
  int side_;
  std::array<ControllerConfig, kRodsPerSide> configs_;
  std::array<RodController, kRodsPerSide> rods_;
};

}  // namespace foos::control

#include "foos/sim2d/motor_inputs.h"

#include <limits>

#include "foos/sim2d/frames.h"

namespace foos::sim2d {

MotorInputs::MotorInputs(double watchdog_s)
    : watchdog_s_(watchdog_s),
      commands_(sim2d::hold_all()),
      last_set_s_{-std::numeric_limits<double>::infinity(),
                  -std::numeric_limits<double>::infinity()} {}

void MotorInputs::set_side(int side, const SideMotorCommands& commands, double now_s) {
  for (int role = 0; role < kRodsPerSide; ++role)
    commands_[rod_of(side, static_cast<Role>(role))] = commands[role];
  last_set_s_[side] = now_s;
}

void MotorInputs::set_rod(int rod, const RodMotorCommand& command, double now_s) {
  commands_[rod] = command;
  last_set_s_[rod_side(rod)] = now_s;
}

void MotorInputs::expire(double now_s) {
  if (watchdog_s_ <= 0) return;
  for (int side = 0; side < kSides; ++side)
    if (now_s - last_set_s_[side] > watchdog_s_)
      for (int role = 0; role < kRodsPerSide; ++role)
        commands_[rod_of(side, static_cast<Role>(role))] = {AxisCommand::hold_position(),
                                                            AxisCommand::hold_position()};
}

void MotorInputs::hold_all() {
  commands_ = sim2d::hold_all();
}

}  // namespace foos::sim2d

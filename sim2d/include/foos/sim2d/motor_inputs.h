// The motor commands a table's drives are running, per side, with the drives' own watchdog: a
// side whose commands stop arriving holds its rods, whatever the last command said. The
// simulator's drives (foos-sim, the in-process table loop) and a real table's hold the same way.
#pragma once

#include <array>

#include "foos/sim2d/step.h"

namespace foos::sim2d {

using SideMotorCommands = std::array<RodMotorCommand, kRodsPerSide>;

class MotorInputs {
 public:
  // watchdog_s <= 0: no watchdog (an in-process loop that sets the motors every control step).
  explicit MotorInputs(double watchdog_s = 0);

  // A side's commands (table frame, by role), received at now_s.
  void set_side(int side, const SideMotorCommands& commands, double now_s);
  // One rod's command (table rod index), received at now_s: its side's receive time too.
  void set_rod(int rod, const RodMotorCommand& command, double now_s);
  // Every side whose last commands are more than watchdog_s older than now_s holds all its
  // rods; the commands are kept held until the side's next set_side.
  void expire(double now_s);
  // Every axis on hold; the sides' receive times are kept.
  void hold_all();

  const MotorCommands& commands() const { return commands_; }
  double watchdog_s() const { return watchdog_s_; }
  // When the side's last commands arrived (-infinity before the first).
  double last_set_s(int side) const { return last_set_s_[side]; }

 private:
  double watchdog_s_;
  MotorCommands commands_;
  std::array<double, kSides> last_set_s_;
};

}  // namespace foos::sim2d

// One physics step of the table: step(model, state, commands), as mj_step.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "foos/sim2d/table_state.h"

namespace foos::sim2d {

// What a motor is told, per axis: hold, or a normalised power u in [-1, 1] that the drive turns
// into a speed setpoint u * max_speed reached within the acceleration limit.
struct AxisCommand {
  bool hold = true;
  float u = 0.0f;
  static AxisCommand power(double u) { return {false, static_cast<float>(u)}; }
  static AxisCommand hold_position() { return {true, 0.0f}; }
};
struct RodMotorCommand {
  AxisCommand lateral, rotary;
};
using MotorCommands = std::array<RodMotorCommand, kRods>;
// Every axis on hold.
MotorCommands hold_all();

enum class EventType {
  Touch,     // a figure's contact with the ball began (figure, rod, value = ball speed after)
  Goal,      // side = the side that scored, value = ball speed at the line
  Pinned,    // a figure pinned the ball (figure, rod)
  Released,  // the pinning figure let go (figure, rod); value 0 lifted, 1 slipped, 2 squeezed out
  Stuck,     // the ball has been at rest out of every figure's reach for stuck_time_s
  Bumper,    // a rod hit a travel-limit bumper (rod, value = impact speed m/s)
  Reset,     // not physics: the simulator service reset the table for an experiment
             // (sim_control action 3); value = the tick of the reset's ack
};
const char* to_string(EventType type);

struct Event {
  EventType type;
  double time_s;
  int rod = -1;
  int figure = -1;
  int side = -1;
  double value = 0;
};
std::string describe(const Event& event);

// Advances the state by model.step_s. Commands take effect after each axis's latency. A NaN or
// out-of-range power never reaches a motor: NaN holds, |u| > 1 is clamped (the control library
// refuses such commands before they get here). Events of this step are appended to `events`.
void step(const TableModel& model, TableState& state, const MotorCommands& commands,
          std::vector<Event>* events = nullptr);

// Whether a ball at rest at (x, y) could be struck by some figure's foot in the blocking band,
// with the rods moved anywhere within their travel.
bool ball_reachable(const TableModel& model, double x_m, double y_m);

}  // namespace foos::sim2d

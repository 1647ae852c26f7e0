// Everything that changes during a run (MuJoCo's mjData), as plain values: copying a state is a
// memcpy-sized assignment, and stepping a copy gives the same bits as stepping the original.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "foos/sim2d/table_model.h"

namespace foos::sim2d {

// One axis of a rod's motor: the plant a MotorCommand drives.
struct AxisState {
  double position = 0;  // m (lateral, 0 = centred) or rad (rotary, 0 = hanging down)
  double velocity = 0;  // m/s or rad/s
  double drive = 0;     // lagged power setpoint in [-1, 1]
  bool holding = true;  // hold in force (braking, then locked at rest)
};

struct RodState {
  AxisState lateral, rotary;
};

struct BallState {
  double x_m = 0, y_m = 0;
  double vx_mps = 0, vy_mps = 0;
  bool in_play = false;    // false once it dropped into a goal, until it is placed again
  int pinned_by = -1;      // figure index holding it, or -1
  double pin_dy_m = 0;     // ball y minus the pinning figure's y
  double pin_press_s = 0;  // how long the pinning foot has been driven into the ball
  int squeezed_by = -1;    // the figure that squeezed it out, until their contact ends
};

// Commands given but not yet acting (actuation latency), per axis, as a ring of power levels
// where kHoldCode stands for hold.
struct LatencyQueue {
  static constexpr float kHoldCode = 2.0f;
  std::array<std::array<float, kMaxLatencySteps>, kRods * 2> slots;
  int head = 0;
};

struct TableState {
  // time
  double time_s = 0;
  uint64_t step_count = 0;
  // ball and rods
  BallState ball;
  std::array<RodState, kRods> rods;
  LatencyQueue pending;
  // match bookkeeping
  std::array<int, kSides> score{0, 0};
  double rest_time_s = 0;  // how long the ball has been at rest out of reach
  bool stuck_reported = false;
  uint64_t touching_mask = 0;  // figures in contact with the ball after the last step
  // profiling: steps whose ball needed the Box2D world (a wall or blocking figure within reach)
  uint64_t contact_steps = 0;
};

// A state with every rod centred, hanging down and holding, and no ball in play.
TableState initial_state(const TableModel& model);
// Puts the ball in play at (x, y) with velocity (vx, vy); clears pin and stuck timers.
void place_ball(TableState& state, double x_m, double y_m, double vx_mps = 0, double vy_mps = 0);
// Sets a rod's lateral position (clamped to travel) and angle, at rest and holding; the
// latency queue of that rod is refilled with hold.
void place_rod(const TableModel& model, TableState& state, int rod, double lateral_m,
               double angle_rad);

// The whole state as text, a field a line ("ball.x_m 0.125"), each number in its shortest
// exact form: decode_table_state(encode(s)) has the same bits as s, so a table stepped on from
// the decoded state goes on exactly as the original would (a simulator's state file).
std::string encode(const TableState& state);
// Throws std::invalid_argument naming the field that is missing, unknown, given twice or not
// readable.
TableState decode_table_state(std::string_view text);

// Figure geometry derived from a state.
double figure_y(const TableModel& model, const TableState& state, int figure);
double figure_angle(const TableModel& model, const TableState& state, int figure);
// Where the figure's foot cuts the ball's centre plane, x_rod + dx + (h - r) tan(theta).
double figure_cut_x(const TableModel& model, const TableState& state, int figure);
// True while the foot reaches down to the ball's centre height (blocks and kicks).
bool figure_blocks(const TableModel& model, double angle_rad);

}  // namespace foos::sim2d

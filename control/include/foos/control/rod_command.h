// What an agent asks of one rod, and what the controller sends to its two motors.
#pragma once

#include <string>
#include <vector>

namespace foos::control {

// To one motor: hold (brake to rest, keep the position), or a normalised power u in [-1, 1]
// that the drive runs as the speed setpoint u * (motor max speed).
struct AxisOutput {
  bool hold = true;
  double u = 0.0;  // [-1, 1], used when !hold
};

struct RodOutput {
  AxisOutput lateral, rotary;
};

// Encoder readings of one rod.
struct RodFeedback {
  double time_s = 0;
  double lateral_m = 0;  // along the rod, 0 at the centre of travel
  double angle_rad = 0;  // not wrapped
};

enum class Mode { Hold, Power, Discrete, Target, Primitives };

// Paper 000's motor primitive (m_i, t_i): from start_s, relative to the command's arrival,
// the axis runs at power u until the next primitive starts.
struct Primitive {
  double start_s = 0;
  double u = 0;  // [-1, 1]
};

struct AxisPrimitives {
  std::vector<Primitive> steps;  // start_s non-decreasing
  double end_s = 0;              // from here on the axis holds; >= last start_s, <= 10 s
};

struct RodCommand {
  Mode mode = Mode::Hold;
  // Power: u in [-1, 1]. Discrete: paper 001's ternary choice -p, 0 or +p at its power level
  // p in (0, 1] (usually 1); 0 = hold, unlike Power's 0. Target: position in [-1, 1] of the
  // travel (-1 = -travel_m).
  double lateral = 0;
  // Power: u. Discrete: -p/0/+p. Target: absolute angle in rad, reached the short way round.
  double rotary = 0;
  AxisPrimitives lateral_primitives, rotary_primitives;  // Primitives mode only
};

// The longest primitive sequence accepted: it runs blind of the watchdog, so it must end.
inline constexpr double kMaxPrimitiveDuration_s = 10.0;

struct CommandResult {
  bool ok = true;
  std::string reason;  // names the field: "rotary: not a finite number (nan)"
};

// Checks a command without applying it. Every number must be finite, whatever the mode; the
// ranges are checked for the fields the mode uses.
CommandResult validate_command(const RodCommand& command);

const char* mode_name(Mode mode);

}  // namespace foos::control

// What every paper-001 task shows its agent and how its action becomes rod commands, shared by
// the in-process tasks (learning/), `foos eval` and the `foos-agent` service, so that a policy
// sees the same numbers on a simulated table, over DDS and on a real table.
//
// Observation (paper 001, 4.1): positions only, no velocities. One frame is the ball's x, y and,
// for each observed rod, its lateral position and angle, all in the agent's SIDE frame
// (control::PlayerView); the observation is the three last decision steps' frames, oldest
// first, followed by the task's extra inputs (the dribble's requested pair, ...).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "foos/control/players.h"
#include "foos/control/rod_command.h"

namespace foos::learning {

enum class ActionSpace { Discrete, Continuous };

// Discrete: per controlled rod two ternary choices (lateral, rotation), each 0, 1, 2 for
// -1, hold, +1 (paper 001's l_t, r_t). Continuous: per rod a lateral target in [-1, 1] of the
// travel and a rotation target in [0, 1] of kRotationRange, reached by the rods' PID.
struct Action {
  std::vector<int> discrete;      // 2 per controlled rod
  std::vector<float> continuous;  // 2 per controlled rod
};
// The power level dial of paper 001's motors (its 3.1: "a power level dial, indicating
// percentage of max power") for discrete actions: a non-hold lateral or rotation choice drives
// its axis at this fraction of full power, in (0, 1]. Full power (1, 1) is the default; a
// task that needs soft touches (the forward pass's catchable passes) can train with less, and
// the trained policy carries its levels so that eval and foos-agent play it the same way.
struct DiscretePower {
  double lateral = 1;
  double rotary = 1;
  bool operator==(const DiscretePower&) const = default;
};
// A power level is in (0, 1]; NaN is not. The one rule for training files, tasks and policies.
inline bool valid_power_level(double level) {
  return level > 0 && level <= 1;
}
// Throws std::invalid_argument naming `where` and the axis for a level that is not valid.
void validate(const DiscretePower& power, const std::string& where);

// Continuous rotation targets span [-kRotationRange/2, +kRotationRange/2] rad.
inline constexpr double kRotationRange_rad = 3.14159265358979323846;

// One rod the agent sees: its own side's or the opponent's, by role.
struct ObservedRod {
  bool opponent = false;
  control::Role role = control::Role::Midfield;
  bool operator==(const ObservedRod&) const = default;
};

struct ObservationLayout {
  std::vector<ObservedRod> rods;  // in observation order
  int extra = 0;                  // task inputs after the history
  static constexpr int kHistory = 3;
  int frame_size() const { return 2 + 2 * static_cast<int>(rods.size()); }
  int size() const { return kHistory * frame_size() + extra; }
};

// The last three frames; restart() fills all three with the same one (an episode's start).
class PositionHistory {
 public:
  explicit PositionHistory(ObservationLayout layout);
  const ObservationLayout& layout() const { return layout_; }
  void restart(const control::PlayerView& view);
  void push(const control::PlayerView& view);
  // layout().size() floats: the frames then `extra` (layout().extra values; may be null when
  // extra is 0).
  void write(float* out, const float* extra) const;

 private:
  std::array<float, 2 + 2 * 8> frame_of(const control::PlayerView& view) const;
  ObservationLayout layout_;
  std::array<std::array<float, 2 + 2 * 8>, ObservationLayout::kHistory> frames_{};
};

// The side-frame command for the k-th controlled rod from an action for `rods` rods. Refuses
// (std::invalid_argument naming the problem) an action of the wrong shape, a discrete value
// outside 0..2 or a NaN continuous one; continuous values are clamped to their ranges. A
// discrete choice becomes a Mode::Discrete command of -power, 0 (hold) or +power per axis.
control::RodCommand rod_command_of(ActionSpace space, const Action& action, int k, int rods,
                                   const DiscretePower& power = {});

}  // namespace foos::learning

// Paper 001's reward shaping (section 5.3), switched on by Hyperparameters::reward_shaping:
// a movement penalty per non-hold action and a ball-stillness reward after the catch.
#pragma once

#include <vector>

#include "foos/learning/observation.h"

namespace foos::learning {

// Per decision step and controlled rod, for a non-hold lateral / rotation choice.
inline constexpr double kTranslationPenalty = -9e-4;
inline constexpr double kRotationPenalty = -1.5e-3;

// The continuous analogue: an axis "moves" in a decision step when its target changed by more
// than this fraction of its range since the previous step (lateral range [-1, 1], rotation
// [0, 1]); a target kept where it was is the PID's hold.
inline constexpr double kTargetMoveFraction = 0.01;

// Stillness: r = kStillnessReward * scale^2, scale = clamp(1 - k * v_ball, 0, 1), per decision
// step (20 ms, one step of the paper's 50 Hz Unity physics) after the receiver caught the ball.
inline constexpr double kStillnessReward = 0.002667;
// k in s/m. The paper's 100 is in Unity units of its imported model, which it does not state.
// We choose 10 s/m: the reward vanishes at 0.1 m/s, the speed at which a ball crosses the
// receiver's reach (about +-5 cm around the rod) in about half a second -- a ball that fast is
// rolling away, not held; a ball at rest or pinned under a holding figure (a pinned ball moves
// with the rod) earns it in full, one creeping at 1 cm/s 81 %.
inline constexpr double kStillnessSpeedScale_spm = 10.0;

double stillness_reward(double ball_speed_mps, double k_spm = kStillnessSpeedScale_spm);

// The movement penalty of successive decision steps of one episode.
class MovementPenalty {
 public:
  MovementPenalty(ActionSpace space, int rods);
  // An episode starts: continuous targets are compared with where the rods are, per rod the
  // side-frame lateral position as a fraction of the travel and the angle (rad).
  void reset(const std::vector<double>& lateral_fraction, const std::vector<double>& angle_rad);
  // The (negative) penalty of this action; remembers continuous targets for the next step.
  double operator()(const Action& action);
  // The continuous rotation target in [0, 1] that an angle corresponds to (rod_command_of's
  // inverse, angles wrapped and clamped to its range).
  static double rotation_target_of(double angle_rad);

 private:
  ActionSpace space_;
  int rods_;
  std::vector<double> previous_;  // 2 per rod: lateral in [-1, 1], rotation in [0, 1]
};

}  // namespace foos::learning

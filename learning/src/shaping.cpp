#include "foos/learning/shaping.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "foos/control/rod_controller.h"

namespace foos::learning {

double stillness_reward(double ball_speed_mps, double k_spm) {
  const double scale = std::clamp(1.0 - k_spm * std::abs(ball_speed_mps), 0.0, 1.0);
  return kStillnessReward * scale * scale;
}

MovementPenalty::MovementPenalty(ActionSpace space, int rods)
    : space_(space), rods_(rods), previous_(2 * rods, 0.0) {
  if (rods < 1) throw std::invalid_argument("MovementPenalty: rods must be >= 1");
}

double MovementPenalty::rotation_target_of(double angle_rad) {
  return std::clamp(control::wrap_angle(angle_rad) / kRotationRange_rad + 0.5, 0.0, 1.0);
}

void MovementPenalty::reset(const std::vector<double>& lateral_fraction,
                            const std::vector<double>& angle_rad) {
  if (static_cast<int>(lateral_fraction.size()) != rods_ ||
      static_cast<int>(angle_rad.size()) != rods_)
    throw std::invalid_argument("MovementPenalty::reset: one position per rod expected");
  for (int k = 0; k < rods_; ++k) {
    previous_[2 * k] = std::clamp(lateral_fraction[k], -1.0, 1.0);
    previous_[2 * k + 1] = rotation_target_of(angle_rad[k]);
  }
}

double MovementPenalty::operator()(const Action& action) {
  double penalty = 0;
  if (space_ == ActionSpace::Discrete) {
    if (static_cast<int>(action.discrete.size()) != 2 * rods_)
      throw std::invalid_argument("MovementPenalty: wrong action size");
    for (int k = 0; k < rods_; ++k) {
      if (action.discrete[2 * k] != 1) penalty += kTranslationPenalty;
      if (action.discrete[2 * k + 1] != 1) penalty += kRotationPenalty;
    }
    return penalty;
  }
  if (static_cast<int>(action.continuous.size()) != 2 * rods_)
    throw std::invalid_argument("MovementPenalty: wrong action size");
  for (int k = 0; k < rods_; ++k) {
    const double l = std::clamp(static_cast<double>(action.continuous[2 * k]), -1.0, 1.0);
    const double r = std::clamp(static_cast<double>(action.continuous[2 * k + 1]), 0.0, 1.0);
    if (std::abs(l - previous_[2 * k]) > kTargetMoveFraction * 2.0) penalty += kTranslationPenalty;
    if (std::abs(r - previous_[2 * k + 1]) > kTargetMoveFraction) penalty += kRotationPenalty;
    previous_[2 * k] = l;
    previous_[2 * k + 1] = r;
  }
  return penalty;
}

}  // namespace foos::learning

#include "foos/learning/observation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "foos/config/yaml_config.h"

namespace foos::learning {

PositionHistory::PositionHistory(ObservationLayout layout) : layout_(std::move(layout)) {
  if (layout_.rods.size() > 8) throw std::invalid_argument("ObservationLayout: at most 8 rods");
  if (layout_.extra < 0) throw std::invalid_argument("ObservationLayout: extra must be >= 0");
}

std::array<float, 2 + 2 * 8> PositionHistory::frame_of(const control::PlayerView& v) const {
  std::array<float, 2 + 2 * 8> f{};
  f[0] = static_cast<float>(v.ball.x_m);
  f[1] = static_cast<float>(v.ball.y_m);
  for (size_t i = 0; i < layout_.rods.size(); ++i) {
    const ObservedRod& r = layout_.rods[i];
    const control::RodView& rod = (r.opponent ? v.opponent : v.own)[static_cast<int>(r.role)];
    f[2 + 2 * i] = static_cast<float>(rod.lateral_m);
    f[3 + 2 * i] = static_cast<float>(rod.angle_rad);
  }
  return f;
}

void PositionHistory::restart(const control::PlayerView& view) {
  const auto f = frame_of(view);
  frames_.fill(f);
}

void PositionHistory::push(const control::PlayerView& view) {
  for (int k = 0; k + 1 < ObservationLayout::kHistory; ++k) frames_[k] = frames_[k + 1];
  frames_[ObservationLayout::kHistory - 1] = frame_of(view);
}

void PositionHistory::write(float* out, const float* extra) const {
  const int n = layout_.frame_size();
  for (int k = 0; k < ObservationLayout::kHistory; ++k)
    std::copy_n(frames_[k].begin(), n, out + k * n);
  if (layout_.extra > 0) std::copy_n(extra, layout_.extra, out + ObservationLayout::kHistory * n);
}

void validate(const DiscretePower& power, const std::string& where) {
  auto check = [&](double v, const char* axis) {
    if (!valid_power_level(v))
      throw std::invalid_argument(where + "." + axis + ": discrete power must be in (0, 1], got " +
                                  config::format_number(v));
  };
  check(power.lateral, "lateral");
  check(power.rotary, "rotary");
}

control::RodCommand rod_command_of(ActionSpace space, const Action& action, int k, int rods,
                                   const DiscretePower& power) {
  if (k < 0 || k >= rods) throw std::invalid_argument("rod_command_of: rod index out of range");
  control::RodCommand c;
  if (space == ActionSpace::Discrete) {
    if (static_cast<int>(action.discrete.size()) != 2 * rods)
      throw std::invalid_argument("action: " + std::to_string(2 * rods) +
                                  " discrete values expected, got " +
                                  std::to_string(action.discrete.size()));
    const int l = action.discrete[2 * k], r = action.discrete[2 * k + 1];
    if (l < 0 || l > 2 || r < 0 || r > 2)
      throw std::invalid_argument("action: discrete value not in 0..2 for rod " +
                                  std::to_string(k));
    c.mode = control::Mode::Discrete;
    c.lateral = (l - 1) * power.lateral;
    c.rotary = (r - 1) * power.rotary;
    return c;
  }
  if (static_cast<int>(action.continuous.size()) != 2 * rods)
    throw std::invalid_argument("action: " + std::to_string(2 * rods) +
                                " continuous values expected, got " +
                                std::to_string(action.continuous.size()));
  const double l = action.continuous[2 * k], r = action.continuous[2 * k + 1];
  if (!std::isfinite(l) || !std::isfinite(r))
    throw std::invalid_argument("action: continuous value not finite for rod " + std::to_string(k));
  return control::target_command(std::clamp(l, -1.0, 1.0),
                                 (std::clamp(r, 0.0, 1.0) - 0.5) * kRotationRange_rad);
}

}  // namespace foos::learning

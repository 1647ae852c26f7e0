#include "foos/control/rod_command.h"

#include <cmath>
#include <optional>
#include <string>

#include "foos/config/yaml_config.h"

namespace foos::control {

namespace {

using foos::config::format_number;

CommandResult refuse(const std::string& field, const std::string& reason) {
  return {false, field + ": " + reason};
}

std::optional<CommandResult> check_finite(const std::string& field, double v) {
  if (std::isfinite(v)) return std::nullopt;
  return refuse(field, "not a finite number (" + format_number(v) + ")");
}

std::optional<CommandResult> check_primitives_finite(const std::string& field,
                                                     const AxisPrimitives& p) {
  for (size_t i = 0; i < p.steps.size(); ++i) {
    const std::string step = field + ".steps[" + std::to_string(i) + "]";
    if (auto r = check_finite(step + ".start_s", p.steps[i].start_s)) return r;
    if (auto r = check_finite(step + ".u", p.steps[i].u)) return r;
  }
  return check_finite(field + ".end_s", p.end_s);
}

std::optional<CommandResult> check_primitives(const std::string& field, const AxisPrimitives& p) {
  double last_start_s = 0;
  for (size_t i = 0; i < p.steps.size(); ++i) {
    const std::string step = field + ".steps[" + std::to_string(i) + "]";
    const Primitive& s = p.steps[i];
    if (s.start_s < last_start_s) {
      return refuse(step + ".start_s",
                    i == 0 ? "must be >= 0 (got " + format_number(s.start_s) + ")"
                           : "start times must not decrease (got " + format_number(s.start_s) +
                                 " after " + format_number(last_start_s) + ")");
    }
    if (std::abs(s.u) > 1)
      return refuse(step + ".u", "must be in [-1, 1] (got " + format_number(s.u) + ")");
    last_start_s = s.start_s;
  }
  if (p.end_s < last_start_s) {
    return refuse(field + ".end_s", "must be >= the last start_s " + format_number(last_start_s) +
                                        " (got " + format_number(p.end_s) + ")");
  }
  if (p.end_s > kMaxPrimitiveDuration_s) {
    return refuse(field + ".end_s", "must be <= " + format_number(kMaxPrimitiveDuration_s) +
                                        " s (got " + format_number(p.end_s) + ")");
  }
  return std::nullopt;
}

std::optional<CommandResult> check_range(const std::string& field, double v, const char* what) {
  if (std::abs(v) <= 1) return std::nullopt;
  return refuse(field, std::string(what) + " must be in [-1, 1] (got " + format_number(v) + ")");
}

// Paper 001's ternary choice at its power level dial: -p, 0 (hold) or +p with p in (0, 1].
std::optional<CommandResult> check_discrete(const std::string& field, double v) {
  if (std::abs(v) <= 1) return std::nullopt;
  return refuse(field, "discrete value must be 0 (hold) or a power level in [-1, +1] (got " +
                           format_number(v) + ")");
}

std::optional<CommandResult> check(const RodCommand& c) {
  if (auto r = check_finite("lateral", c.lateral)) return r;
  if (auto r = check_finite("rotary", c.rotary)) return r;
  if (auto r = check_primitives_finite("lateral_primitives", c.lateral_primitives)) return r;
  if (auto r = check_primitives_finite("rotary_primitives", c.rotary_primitives)) return r;
  switch (c.mode) {
    case Mode::Hold:
      return std::nullopt;
    case Mode::Power:
      if (auto r = check_range("lateral", c.lateral, "power")) return r;
      return check_range("rotary", c.rotary, "power");
    case Mode::Discrete:
      if (auto r = check_discrete("lateral", c.lateral)) return r;
      return check_discrete("rotary", c.rotary);
    case Mode::Target:
      // The angle is absolute and any finite value is reachable the short way round.
      return check_range("lateral", c.lateral, "target (fraction of travel)");
    case Mode::Primitives:
      if (auto r = check_primitives("lateral_primitives", c.lateral_primitives)) return r;
      return check_primitives("rotary_primitives", c.rotary_primitives);
  }
  // A Mode cast from an out-of-range integer off the wire.
  return refuse("mode", "unknown value " + std::to_string(static_cast<int>(c.mode)));
}

}  // namespace

CommandResult validate_command(const RodCommand& command) {
  if (auto refused = check(command)) return *refused;
  return {};
}

const char* mode_name(Mode mode) {
  switch (mode) {
    case Mode::Hold:
      return "hold";
    case Mode::Power:
      return "power";
    case Mode::Discrete:
      return "discrete";
    case Mode::Target:
      return "target";
    case Mode::Primitives:
      return "primitives";
  }
  return "unknown";
}

}  // namespace foos::control

// The one validation of each message kind, run by every reader of it in the bus guard
// (bus/guard.h) as the sample arrives, before any service sees it: the own table (another
// table's sample is foreign, not a fault), then the bytes' values: finite numbers, known enums
// and rods, lengths that agree, values in their physical range. What needs a service's state
// (a tick ahead of the table, a score change the rules do not allow) is the service's check,
// counted in its DropCounter. Limits: docs/spec.md section 4.
#pragma once

#include <foos.h>

#include <functional>
#include <optional>
#include <string>
#include <type_traits>

#include "foos/bus/guard.h"

namespace foos::service {

// Wide bounds that no real table reaches but every forged extreme crosses.
inline constexpr double kMaxPosition_m = 2.0;  // |x|, |y| of the ball; |lateral| of a rod
inline constexpr double kMaxSpeed_mps = 50.0;  // ball and rod speeds
inline constexpr double kMaxAngularSpeed_rad_s = 1000.0;
inline constexpr double kMaxTime_s = 1e9;  // table or camera time
inline constexpr int kMaxFigures = 64;     // figure indices
inline constexpr int kMaxScore = 1000;
inline constexpr size_t kMaxIdLength = 64;  // agent ids

// Reason kinds (bus::Verdict::kind) of the checks.
inline constexpr const char* kNotFinite = "not finite";
inline constexpr const char* kOutOfRange = "out of range";
inline constexpr const char* kUnknownEnum = "unknown value";
inline constexpr const char* kInconsistent = "inconsistent";
inline constexpr const char* kBadCommand = "command not obeyable";

// The side an agent id names by its suffix: ".home" 0, ".away" 1, else none (its
// registrations must then carry that side: validate(SimControl)).
std::optional<int> side_named_by(const std::string& agent_id);

bus::Verdict validate(const msg::TableState& m);
bus::Verdict validate(const msg::RodFeedback& m);
bus::Verdict validate(const msg::BallEstimate& m);
bus::Verdict validate(const msg::CameraFrame& m);
bus::Verdict validate(const msg::RodCommands& m);
bus::Verdict validate(const msg::MotorCommand& m);
bus::Verdict validate(const msg::MatchState& m);
bus::Verdict validate(const msg::SimControl& m);
bus::Verdict validate(const msg::Diagnostics& m);

// The lockstep role of a wire byte by its name (lockstep/roster.h), "unknown" for none.
const char* role_name(uint8_t role);

// Who a message says it comes from, where it says so: an agent's id and role (its
// registrations and acks; rod commands come from players), a process's name (its
// diagnostics). Ids are participant names, which under DDS Security are the writers'
// certificate CNs, and roles their certificates' OUs; the bus refuses a sample whose writer
// authenticated as another (bus::kImpostor; docs/threat-model.md).
template <class T>
std::function<bus::Claim(const T&)> claimed_sender() {
  if constexpr (std::is_same_v<T, msg::SimControl>)
    return [](const T& m) { return bus::Claim{&m.agent_id(), role_name(m.role())}; };
  else if constexpr (std::is_same_v<T, msg::RodCommands>)
    return [](const T& m) { return bus::Claim{&m.agent_id(), "player"}; };
  else if constexpr (std::is_same_v<T, msg::Diagnostics>)
    return [](const T& m) { return bus::Claim{&m.process(), nullptr}; };
  else
    return {};
}

// A reader's check: samples of `table_id` (any table when empty) that validate, from the
// sender they name (claimed_sender).
template <class T>
bus::Check<T> checked(const std::string& table_id) {
  return {table_id,
          [table_id](const T& m) {
            if (!table_id.empty() && m.table_id() != table_id) return bus::Verdict::foreign();
            return validate(m);
          },
          claimed_sender<T>()};
}

}  // namespace foos::service

// The one validation of each message kind, run by every reader of it in the bus guard
// (bus/guard.h) as the sample arrives, before any service sees it: the own table (another
// table's sample is foreign, not a fault), then the bytes' values: finite numbers, known enums
// and rods, lengths that agree, values in their physical range. What needs a service's state
// (a tick ahead of the table, a score change the rules do not allow) is the service's check,
// counted in its DropCounter. Limits: docs/spec.md section 4.
#pragma once

#include <foos.h>

#include <string>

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

bus::Verdict validate(const msg::TableState& m);
bus::Verdict validate(const msg::RodFeedback& m);
bus::Verdict validate(const msg::BallEstimate& m);
bus::Verdict validate(const msg::CameraFrame& m);
bus::Verdict validate(const msg::RodCommands& m);
bus::Verdict validate(const msg::MotorCommand& m);
bus::Verdict validate(const msg::MatchState& m);
bus::Verdict validate(const msg::SimControl& m);
bus::Verdict validate(const msg::Diagnostics& m);

// A reader's check: samples of `table_id` (any table when empty) that validate.
template <class T>
bus::Check<T> checked(const std::string& table_id) {
  return {table_id, [table_id](const T& m) {
            if (!table_id.empty() && m.table_id() != table_id) return bus::Verdict::foreign();
            return validate(m);
          }};
}

}  // namespace foos::service

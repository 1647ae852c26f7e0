// Conversion between the topic types (idl/foos.idl) and the libraries' domain types, for the
// types several services share; each service converts its own types in its own file.
#pragma once

#include <foos.h>
#include <foosPubSubTypes.h>

#include <optional>
#include <string>
#include <vector>

#include "foos/control/players.h"
#include "foos/control/rod_command.h"
#include "foos/control/side_controller.h"
#include "foos/lockstep/roster.h"
#include "foos/service/service.h"
#include "foos/sim2d/step.h"

namespace foos::service {

// Simulator state at (tick, epoch) -> topic, with the events since the last published state.
msg::TableState to_msg(const std::string& table_id, uint64_t tick, uint32_t epoch,
                       const sim2d::TableState& state, const std::vector<sim2d::Event>& events);
msg::RodFeedback feedback_msg(const std::string& table_id, uint64_t tick, uint32_t epoch,
                              const sim2d::TableState& state);
// Topic -> the encoders' reading the controllers take.
control::TableFeedback feedback_of(const msg::RodFeedback& m);
// A side's motor commands (table frame, by role) -> topic, and back: nothing, with the reason
// in *error, for a sample of another side or with a power that is not a finite number in
// [-1, 1].
msg::MotorCommand motor_msg(const std::string& table_id, int side, uint64_t tick, uint32_t epoch,
                            const control::SideMotors& motors);
std::optional<control::SideMotors> decode_motors(const msg::MotorCommand& m, std::string* error);
// Topic -> a side's view (ground truth: the table's own ball), as view_of gives in process.
control::PlayerView view_of(const msg::TableState& m, int side);
// Topic -> a simulator state good for viewing, rendering and the referee's rules (ball, rods,
// score, time); the latency queue and bookkeeping of the real state are not on the topic.
sim2d::TableState from_msg(const sim2d::TableModel& model, const msg::TableState& m);
std::vector<sim2d::Event> events_of(const msg::TableState& m);

// A rod command from the topic (side frame) -> control's type, or the reason it is refused
// (role out of range, unknown mode, non-finite numbers, too many primitives, ...).
struct DecodedRodCommand {
  int role = -1;
  control::RodCommand command;
  std::string error;  // empty when valid
};
DecodedRodCommand decode(const msg::RodCommand& m);
msg::RodCommand encode(int role, const control::RodCommand& c);

// A registration (Kind::Register) of `agent_id` in `role` (lockstep/roster.h says whom the
// simulator and the controls wait for); side 255 = none; it answers every period_ticks-th tick.
msg::SimControl registration(const std::string& table_id, const std::string& agent_id,
                             lockstep::Role role, int side, int period_ticks);
msg::Diagnostics diagnostics(const std::string& table_id, const std::string& process, double time_s,
                             const DropCounter& drops, double rate_hz, uint64_t watchdog_trips = 0);

}  // namespace foos::service

// Conversion between the topic types (idl/foos.idl) and the libraries' domain types, for the
// types several services share; each service converts its own types in its own file.
#pragma once

#include <foos.h>
#include <foosPubSubTypes.h>

#include <optional>
#include <string>
#include <vector>

#include "foos/control/rod_command.h"
#include "foos/service/service.h"
#include "foos/sim2d/step.h"

namespace foos::service {

// Simulator state -> topic, with the events since the last published state.
msg::TableState to_msg(const std::string& table_id, uint64_t tick, const sim2d::TableState& state,
                       const std::vector<sim2d::Event>& events);
msg::RodFeedback feedback_msg(const std::string& table_id, uint64_t tick,
                              const sim2d::TableState& state);
// Topic -> a simulator state good for viewing, rendering and players (ball, rods, score,
// time); the latency queue and bookkeeping of the real state are not on the topic.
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

// Who an agent is to the simulator (SimControl.role): the simulator waits for controls and
// referees and sensors (the vision service) in lockstep, a control for its side's players,
// nobody for observers.
enum AgentRole : uint8_t {
  kControlAgent = 0,
  kPlayerAgent = 1,
  kRefereeAgent = 2,
  kObserverAgent = 3,
  kSensorAgent = 4
};
// A registration (kind 0) of `agent_id`; side 255 = none; it answers every period_ticks-th tick.
msg::SimControl registration(const std::string& table_id, const std::string& agent_id,
                             AgentRole role, int side, int period_ticks);
msg::Diagnostics diagnostics(const std::string& table_id, const std::string& process, double time_s,
                             const DropCounter& drops, double rate_hz, uint64_t watchdog_trips = 0);

// Whether a table_state sample holds only finite numbers (ball position and velocity, every
// rod's positions and velocities, time); else *what names the first part that does not
// ("ball", a rod id, "time_s"). Players drop such samples rather than act on them.
bool finite_state(const msg::TableState& m, std::string* what);

}  // namespace foos::service

// The experiment side of a table reset over DDS (foos-agent's episodes, foos-starkick's trials):
// a sim_control reset (an ack of the tick it answers, action 3, the state to start from), then
// holding until the simulator's Reset event for it (sim2d::EventType::Reset, value = the acked
// tick) comes back in a table state. sim_control and table_state are different topics, so a
// reset may arrive late or, when the simulator's reader has not matched the writer yet, never:
// it is sent again, acking the current tick, every resend_after_s of table time.
#pragma once

#include <foos.h>
#include <foosPubSubTypes.h>

#include <cstdint>
#include <string>

#include "foos/bus/bus.h"
#include "foos/sim2d/table_state.h"

namespace foos::service {

using SimControlWriter = bus::Writer<msg::SimControl, msg::SimControlPubSubType>;

// A reset to `state` (its ball, in play or not, and every rod's position and angle) from the
// agent `registration` names, acking (`tick`, `epoch`).
msg::SimControl reset_message(const msg::SimControl& registration, const sim2d::TableState& state,
                              uint64_t tick, uint32_t epoch);

class TableReset {
 public:
  explicit TableReset(SimControlWriter& writer, double resend_after_s = 0.5)
      : writer_(writer), resend_after_s_(resend_after_s) {}

  // Sends `reset` (reset_message's) at table time `time_s`; from now on pending().
  void send(const msg::SimControl& reset, double time_s);
  bool pending() const { return pending_; }

  // With each table state while pending(): true when it carries the Reset event of the latest
  // reset sent (an earlier one arriving late does not count: the latest would reset the table
  // again), with the event's table time in *reset_time_s; no longer pending() then. Otherwise
  // false, and the reset is sent again, acking m's tick, once resend_after_s of table time
  // passed since the last sending; `what` is set to a line for the log on the first such
  // resending, else cleared.
  bool arrived(const msg::TableState& m, double* reset_time_s, std::string* what);

  uint64_t resends() const { return resends_; }

 private:
  SimControlWriter& writer_;
  double resend_after_s_;
  msg::SimControl last_;
  bool pending_ = false;
  double sent_s_ = 0;
  uint64_t resends_ = 0;
};

}  // namespace foos::service

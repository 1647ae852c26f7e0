// What foos-referee decides, without the bus: the match rules (sim2d::Match) fed one table
// state at a time. It keeps the table's events until a decision tick, decides there (serve,
// re-serve a stuck ball, end the match), says what the simulator must do in its ack and
// whether the match state changed (to be saved and published before the ack). A referee
// restarted from its state file checks it against the table first: a saved state of the same
// table run (epoch) younger than the table's clock, or of a later run than the table's, is
// another run's, and the match starts afresh. A table that resumed from its own state file
// (a new epoch, docs/spec.md 5.2) is followed: the referee's count stands, and goals are the
// rises of the table's score over the last one seen (sim2d::Match). foos-referee binds it
// to foos/table_state, foos/sim_control and foos/match; tests drive it directly.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "foos/sim2d/match.h"

namespace foos::referee {

// What a table state asks of the service.
struct Decision {
  bool decided = false;            // a decision tick of a match that had not ended: ack it
  uint64_t tick = 0;               // ack this tick...
  uint32_t epoch = 0;              // ...of this epoch...
  sim2d::Action action;            // ...with this action
  bool changed = false;            // the match state changed: save and publish it before the ack
  bool ended = false;              // the match ended at this tick
  std::vector<std::string> lines;  // what happened, for the log ("goal home (1:0)")
};

class Referee {
 public:
  // `resumed`: a saved match to continue (checked against the table's clock on the first
  // state). Throws std::invalid_argument for decision_ticks below 1.
  Referee(const sim2d::TableModel& model, const sim2d::MatchRules& rules, int decision_ticks,
          const std::optional<sim2d::MatchSnapshot>& resumed = std::nullopt);

  // One table state of this table at (tick, epoch), with the events since the one before.
  // Decided on decision ticks (tick % decision_ticks == 0) until the match ended; on other
  // ticks the events wait for the next decision tick. The ack is for the same epoch.
  Decision on_state(uint64_t tick, uint32_t epoch, const sim2d::TableState& state,
                    const std::vector<sim2d::Event>& events);

  const sim2d::Match& match() const { return match_; }
  const sim2d::MatchRules& rules() const { return rules_; }
  // "home 2 : 1 away"
  std::string score_text() const;

 private:
  sim2d::TableModel model_;
  sim2d::MatchRules rules_;
  int decision_ticks_;
  sim2d::Match match_;
  bool resumed_;       // restored from a saved state, checked against the first table state
  bool first_ = true;  // no table state yet
  std::vector<sim2d::Event> events_;
};

}  // namespace foos::referee

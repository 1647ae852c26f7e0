#include "foos/referee/referee.h"

#include <stdexcept>

namespace foos::referee {

namespace {

int checked_decision_ticks(int n) {
  if (n < 1)
    throw std::invalid_argument("referee: decision_ticks must be >= 1, got " + std::to_string(n));
  return n;
}

}  // namespace

Referee::Referee(const sim2d::TableModel& model, const sim2d::MatchRules& rules, int decision_ticks,
                 const std::optional<sim2d::MatchSnapshot>& resumed)
    : model_(model),
      rules_(rules),
      decision_ticks_(checked_decision_ticks(decision_ticks)),
      match_(resumed ? sim2d::Match(rules, *resumed) : sim2d::Match(rules)),
      resumed_(resumed.has_value()) {}

Decision Referee::on_state(uint64_t tick, const sim2d::TableState& state,
                           const std::vector<sim2d::Event>& events) {
  Decision d;
  d.tick = tick;
  if (match_.ended()) return d;
  // A saved state younger than the table's clock is another run's (an aborted match whose
  // simulator was restarted too): start afresh.
  if (resumed_ && state.time_s + 1e-9 < match_.snapshot().phase_start_s) {
    d.lines.push_back("the saved state is from another run (table time " +
                      std::to_string(state.time_s) + " s < " +
                      std::to_string(match_.snapshot().phase_start_s) + " s): a new match");
    match_ = sim2d::Match(rules_);
  }
  resumed_ = false;
  events_.insert(events_.end(), events.begin(), events.end());
  if (tick % static_cast<uint64_t>(decision_ticks_) != 0) return d;
  const sim2d::MatchPhase phase = match_.phase();
  d.decided = true;
  d.action = match_.update(model_, state, events_);
  events_.clear();
  // Match::events() holds this update's events only.
  d.changed = !match_.events().empty() || match_.phase() != phase ||
              d.action.kind != sim2d::Action::Kind::None;
  for (const sim2d::MatchEvent& e : match_.events()) d.lines.push_back(sim2d::describe(e));
  d.ended = match_.ended();
  return d;
}

std::string Referee::score_text() const {
  return "home " + std::to_string(match_.score()[0]) + " : " + std::to_string(match_.score()[1]) +
         " away";
}

}  // namespace foos::referee

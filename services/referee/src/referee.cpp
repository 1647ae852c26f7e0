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

Decision Referee::on_state(uint64_t tick, uint32_t epoch, const sim2d::TableState& state,
                           const std::vector<sim2d::Event>& events) {
  Decision d;
  d.tick = tick;
  d.epoch = epoch;
  if (match_.ended()) return d;
  if (first_) {
    first_ = false;
    // A saved state of this table run younger than the table's clock, or of a later run than
    // the table's, is another run's (an aborted match whose simulator started afresh): a new
    // match. A later run of the table than the saved one resumed while this referee was down:
    // taken below as any resume.
    const sim2d::MatchSnapshot& saved = match_.snapshot();
    const bool another_run =
        resumed_ && (epoch < saved.table_epoch ||
                     (epoch == saved.table_epoch && state.time_s + 1e-9 < saved.phase_start_s));
    if (another_run) {
      d.lines.push_back("the saved state is from another run (table epoch " +
                        std::to_string(epoch) + ", time " + std::to_string(state.time_s) +
                        " s; saved: epoch " + std::to_string(saved.table_epoch) + ", " +
                        std::to_string(saved.phase_start_s) + " s): a new match");
      match_ = sim2d::Match(rules_);
    }
    if (!resumed_ || another_run) match_.set_table_epoch(epoch);
  }
  if (epoch != match_.snapshot().table_epoch) {
    d.lines.push_back("the table resumed as epoch " + std::to_string(epoch) + " at tick " +
                      std::to_string(tick) + ", table time " + std::to_string(state.time_s) +
                      " s, its score " + std::to_string(state.score[0]) + ":" +
                      std::to_string(state.score[1]) + "; the match's " + score_text() + " stands");
    match_.set_table_epoch(epoch);
    events_.clear();  // the old run's
    d.changed = true;
  }
  events_.insert(events_.end(), events.begin(), events.end());
  if (tick % static_cast<uint64_t>(decision_ticks_) != 0) return d;
  const sim2d::MatchPhase phase = match_.phase();
  d.decided = true;
  d.action = match_.update(model_, state, events_);
  events_.clear();
  // Match::events() holds this update's events only.
  d.changed = d.changed || !match_.events().empty() || match_.phase() != phase ||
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

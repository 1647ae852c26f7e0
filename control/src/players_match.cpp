#include "foos/control/players_match.h"

#include <cmath>
#include <stdexcept>

#include "foos/control/policy_random.h"

namespace foos::control {

namespace {

LoopRates match_rates(const MatchSetup& setup, const sim2d::TableModel& model) {
  if (setup.control_steps < 1)
    throw std::invalid_argument("MatchSetup.control_steps: must be >= 1, got " +
                                std::to_string(setup.control_steps));
  return {.control_steps = setup.control_steps,
          .decision_steps =
              std::max(1, static_cast<int>(std::lround(kDecisionPeriod_s / model.step_s)))};
}

// A kick that sends the ball toward the other goal faster than this counts as a shot.
constexpr double kShotSpeed_mps = 2.0;

}  // namespace

PlayerTable::PlayerTable(const MatchSetup& setup, Player* home, Player* away)
    : model_(sim2d::build_model(setup.table, setup.table_seed)),
      state_(sim2d::initial_state(model_)),
      players_{home, away},
      loop_(model_, setup.control, match_rates(setup, model_)) {
  if (setup.rules) match_.emplace(*setup.rules);
  for (int side = 0; side < sim2d::kSides; ++side)
    if (players_[side]) players_[side]->reset(derive_seed(setup.player_seed, side));
}

void PlayerTable::step() {
  if (loop_.decision_due(state_)) {
    for (int side = 0; side < sim2d::kSides; ++side) {
      if (!players_[side]) continue;
      const auto commands = players_[side]->decide(view_of(model_, state_, side));
      for (const CommandResult& r : loop_.side(side).command(commands, state_.time_s))
        if (!r.ok) ++stats_.refused_commands;
    }
  }
  events_.clear();
  loop_.step(model_, state_, &events_);
  ++stats_.steps;
  stats_.duration_s = state_.time_s;
  for (const sim2d::Event& e : events_) {
    if (e.type != sim2d::EventType::Touch) continue;
    const int side = sim2d::rod_side(e.rod);
    ++stats_.touches[side];
    if (sim2d::side_sign(side) * state_.ball.vx_mps > kShotSpeed_mps) ++stats_.shots[side];
  }
  if (match_) {
    sim2d::apply(match_->update(model_, state_, events_), state_);
    for (const sim2d::MatchEvent& e : match_->events()) stats_.events.push_back(e);
    const sim2d::MatchSnapshot& s = match_->snapshot();
    stats_.score = s.score;
    stats_.serves = s.serves;
    stats_.stuck_reserves = s.stuck_reserves;
    stats_.end_reason = s.end_reason;
    stats_.winner = s.phase == sim2d::MatchPhase::Ended ? s.winner : -1;
  } else {
    stats_.score = state_.score;
  }
  if (on_step) on_step(*this);
}

void PlayerTable::run(double max_s) {
  const uint64_t steps = static_cast<uint64_t>(std::llround(max_s / model_.step_s));
  for (uint64_t i = 0; i < steps && !ended(); ++i) step();
}

MatchStats play_match(Player& home, Player& away, const MatchSetup& setup) {
  if (!setup.rules) throw std::invalid_argument("play_match: setup.rules must be set");
  if (setup.rules->time_limit_s <= 0 && setup.rules->first_to <= 0)
    throw std::invalid_argument("play_match: the rules never end the match");
  PlayerTable table(setup, &home, &away);
  while (!table.ended()) table.step();
  return table.stats();
}

}  // namespace foos::control

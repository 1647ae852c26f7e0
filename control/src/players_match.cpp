#include "foos/control/players_match.h"

#include <cmath>
#include <stdexcept>

#include "foos/control/policy_random.h"

namespace foos::control {

namespace {

ControllerConfig rod_controller_config(const MatchSetup& setup, const sim2d::TableModel& model,
                                       int rod) {
  ControllerConfig c = setup.control;
  c.limits.travel_m = model.rods[rod].travel_m;
  return c;
}

sim2d::AxisCommand to_motor(const AxisOutput& a) {
  return a.hold ? sim2d::AxisCommand::hold_position() : sim2d::AxisCommand::power(a.u);
}

// A kick that sends the ball toward the other goal faster than this counts as a shot.
constexpr double kShotSpeed_mps = 2.0;

}  // namespace

PlayerTable::PlayerTable(const MatchSetup& setup, Player* home, Player* away)
    : model_(sim2d::build_model(setup.table, setup.table_seed)),
      state_(sim2d::initial_state(model_)),
      players_{home, away},
      motors_(sim2d::hold_all()),
      decision_steps_(
          std::max(1, static_cast<int>(std::lround(kDecisionPeriod_s / model_.step_s)))),
      control_steps_(setup.control_steps) {
  if (control_steps_ < 1)
    throw std::invalid_argument("MatchSetup.control_steps: must be >= 1, got " +
                                std::to_string(control_steps_));
  for (int rod = 0; rod < sim2d::kRods; ++rod)
    controllers_.emplace_back(rod_controller_config(setup, model_, rod));
  if (setup.rules) match_.emplace(*setup.rules);
  for (int side = 0; side < sim2d::kSides; ++side)
    if (players_[side]) players_[side]->reset(derive_seed(setup.player_seed, side));
}

void PlayerTable::step() {
  if (state_.step_count % decision_steps_ == 0) {
    for (int side = 0; side < sim2d::kSides; ++side) {
      if (!players_[side]) continue;
      const auto commands = players_[side]->decide(view_of(model_, state_, side));
      for (int role = 0; role < kRodsPerSide; ++role) {
        const int rod = sim2d::rod_of(side, static_cast<Role>(role));
        const RodCommand table_command = command_to_table_frame(side, commands[role]);
        if (!controllers_[rod].set_command(table_command, state_.time_s).ok)
          ++stats_.refused_commands;
      }
    }
  }
  for (int rod = 0; rod < sim2d::kRods && state_.step_count % control_steps_ == 0; ++rod) {
    const sim2d::RodState& r = state_.rods[rod];
    const RodOutput out =
        controllers_[rod].update({state_.time_s, r.lateral.position, r.rotary.position});
    motors_[rod] = {to_motor(out.lateral), to_motor(out.rotary)};
  }
  events_.clear();
  sim2d::step(model_, state_, motors_, &events_);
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

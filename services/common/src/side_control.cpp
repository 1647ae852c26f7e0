#include "foos/lockstep/side_control.h"

namespace foos::lockstep {

SideControl::SideControl(control::SideController controller, double player_timeout_s)
    : controller_(std::move(controller)),
      player_timeout_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(player_timeout_s))) {}

void SideControl::on_player(const std::string& agent_id, Kind kind, uint32_t period_ticks) {
  if (kind == Kind::Unregister)
    roster_.remove(agent_id);
  else
    roster_.add(agent_id, Role::Player, side(), period_ticks);
}

void SideControl::on_commands(const std::string& agent_id, uint64_t tick,
                              const std::vector<RoleCommand>& commands, uint32_t epoch) {
  if (epoch != epoch_) {
    if (early_.size() == kMaxEarly) {
      early_.erase(early_.begin());
      ++stale_commands_;
    }
    early_.push_back({agent_id, tick, epoch, commands});
    return;
  }
  roster_.answer(agent_id, tick);
  for (const RoleCommand& c : commands) commands_[static_cast<int>(c.role)] = c.command;
}

void SideControl::on_feedback(uint64_t tick, const control::TableFeedback& feedback,
                              Clock::time_point now, uint32_t epoch) {
  // A new epoch, or ticks that went back within one (a simulator started afresh, without a
  // state file): a new table run, whose ticks nothing answered before answers.
  if (epoch != epoch_ || tick < last_tick_) {
    epoch_ = epoch;
    roster_.restart();
    commands_ = {};
    std::vector<Early> early;
    early.swap(early_);
    for (const Early& e : early)
      if (e.epoch == epoch)
        on_commands(e.agent_id, e.tick, e.commands, e.epoch);
      else
        ++stale_commands_;
  }
  last_tick_ = tick;
  pending_ = Pending{tick, feedback, now};
}

std::optional<SideControl::Answer> SideControl::try_answer() {
  if (!pending_ || !roster_.answered(pending_->tick)) return std::nullopt;
  Answer a;
  a.tick = pending_->tick;
  a.epoch = epoch_;
  a.time_s = pending_->feedback.time_s;
  for (int role = 0; role < control::kRodsPerSide; ++role) {
    if (!commands_[role]) continue;
    const control::CommandResult r =
        controller_.command(static_cast<control::Role>(role), *commands_[role], a.time_s);
    if (!r.ok) a.refusals.push_back("rod " + std::to_string(role) + ": " + r.reason);
    commands_[role].reset();
  }
  a.motors = control::to_motors(controller_.update(pending_->feedback));
  pending_.reset();
  return a;
}

std::vector<std::string> SideControl::give_up(Clock::time_point now) {
  if (!pending_ || now - pending_->since <= player_timeout_) return {};
  return roster_.give_up(pending_->tick);
}

}  // namespace foos::lockstep

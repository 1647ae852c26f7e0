#include "foos/lockstep/side_control.h"

#include <algorithm>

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
                              const std::vector<RoleCommand>& commands) {
  roster_.answer(agent_id, tick);
  // The last command for a role before the answer wins.
  for (const RoleCommand& c : commands) {
    bool replaced = false;
    for (auto& [role, command] : commands_)
      if (role == c.role) command = c.command, replaced = true;
    if (!replaced) commands_.emplace_back(c.role, c.command);
  }
}

void SideControl::on_feedback(uint64_t tick, const control::TableFeedback& feedback,
                              Clock::time_point now) {
  pending_ = Pending{tick, feedback, now};
}

std::optional<SideControl::Answer> SideControl::try_answer() {
  if (!pending_ || !roster_.answered(pending_->tick)) return std::nullopt;
  Answer a;
  a.tick = pending_->tick;
  a.time_s = pending_->feedback.time_s;
  // Commands in role order, as they were applied before (a map by role).
  std::sort(commands_.begin(), commands_.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  for (const auto& [role, command] : commands_) {
    const control::CommandResult r = controller_.command(role, command, a.time_s);
    if (!r.ok)
      a.refusals.push_back("rod " + std::to_string(static_cast<int>(role)) + ": " + r.reason);
  }
  commands_.clear();
  a.motors = control::to_motors(controller_.update(pending_->feedback));
  pending_.reset();
  return a;
}

std::vector<std::string> SideControl::give_up(Clock::time_point now) {
  if (!pending_ || now - pending_->since <= player_timeout_) return {};
  return roster_.give_up(pending_->tick);
}

}  // namespace foos::lockstep

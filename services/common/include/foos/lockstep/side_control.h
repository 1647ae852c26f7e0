// One side's control in lockstep, without a transport: what foos-control decides. It holds
// the side's SideController and the roster of the side's players; a tick's encoder reading is
// answered with motor commands once every player that owes a command for that tick has sent
// it (or was given up on after the player timeout). foos-control binds its inputs and output to
// foos/rod_feedback, foos/<side>/rod_command, foos/sim_control and foos/motor_command.
#pragma once

#include <array>
#include <chrono>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "foos/control/side_controller.h"
#include "foos/lockstep/roster.h"

namespace foos::lockstep {

class SideControl {
 public:
  using Clock = std::chrono::steady_clock;

  SideControl(control::SideController controller, double player_timeout_s);

  int side() const { return controller_.side(); }

  // A player of this side registered (any kind but Unregister) or left (Unregister).
  void on_player(const std::string& agent_id, Kind kind, uint32_t period_ticks);

  // One role's side-frame command of a player's decision.
  struct RoleCommand {
    control::Role role;
    control::RodCommand command;
  };
  // `agent_id`'s commands for `tick` (decoded and checked by the caller): they answer its tick
  // and take effect when the pending tick is answered.
  void on_commands(const std::string& agent_id, uint64_t tick,
                   const std::vector<RoleCommand>& commands);

  // The table's encoders at `tick`, read at wall time `now`. A newer tick while one is
  // pending replaces it: the table went on without this side, the newest is answered.
  void on_feedback(uint64_t tick, const control::TableFeedback& feedback, Clock::time_point now);

  struct Answer {
    uint64_t tick = 0;
    double time_s = 0;                  // the answered feedback's table time
    control::SideMotors motors;         // table frame, by role
    std::vector<std::string> refusals;  // commands the controllers refused, with the reason
  };
  // The pending tick's answer, once no player owes a command for it; else nothing.
  std::optional<Answer> try_answer();

  // Players that have owed the pending tick for longer than the player timeout at `now` are
  // marked lost (not waited for until they answer again); their ids.
  std::vector<std::string> give_up(Clock::time_point now);

  const Roster& roster() const { return roster_; }
  const control::SideController& controller() const { return controller_; }
  bool pending() const { return pending_.has_value(); }
  uint64_t pending_tick() const { return pending_ ? pending_->tick : 0; }

 private:
  struct Pending {
    uint64_t tick;
    control::TableFeedback feedback;
    Clock::time_point since;
  };
  control::SideController controller_;
  Clock::duration player_timeout_;
  Roster roster_{{Role::Player}};
  // By role: the last command each role got before the pending tick is answered.
  std::array<std::optional<control::RodCommand>, control::kRodsPerSide> commands_;
  std::optional<Pending> pending_;
};

}  // namespace foos::lockstep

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
  // `agent_id`'s commands for (`tick`, `epoch`) (decoded and checked by the caller): they
  // answer its tick and take effect when the pending tick is answered. Commands of an epoch
  // the table's feedback has not shown yet are kept until it does (a player that heard a
  // resumed simulator's first table state before this side heard its feedback) and are
  // dropped when another epoch's feedback comes (stale_commands()).
  void on_commands(const std::string& agent_id, uint64_t tick,
                   const std::vector<RoleCommand>& commands, uint32_t epoch = 0);

  // The table's encoders at (`tick`, `epoch`), read at wall time `now`. A newer tick while
  // one is pending replaces it: the table went on without this side, the newest is answered.
  // A new epoch (a resumed simulator), or a tick before the last one (a simulator started
  // afresh), restarts the players' answers (Roster::restart): what they answered in the old
  // run does not answer the new one's ticks.
  void on_feedback(uint64_t tick, const control::TableFeedback& feedback, Clock::time_point now,
                   uint32_t epoch = 0);

  struct Answer {
    uint64_t tick = 0;
    uint32_t epoch = 0;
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
  // The epoch of the table's last feedback.
  uint32_t epoch() const { return epoch_; }
  // Commands dropped for their epoch (another than the table's, never shown by its feedback).
  uint64_t stale_commands() const { return stale_commands_; }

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
  uint32_t epoch_ = 0;
  uint64_t last_tick_ = 0;  // the last feedback's
  // Commands of an epoch the feedback has not shown yet, oldest first (at most kMaxEarly).
  struct Early {
    std::string agent_id;
    uint64_t tick;
    uint32_t epoch;
    std::vector<RoleCommand> commands;
  };
  static constexpr size_t kMaxEarly = 16;
  std::vector<Early> early_;
  uint64_t stale_commands_ = 0;
};

}  // namespace foos::lockstep

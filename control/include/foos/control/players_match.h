// Two players on one simulated table, in-process and without rendering: the players decide
// every 20 ms of table time, the table loop runs their sides' controllers every physics step
// (1 kHz; or every MatchSetup::control_steps) and the physics, and the match rules serve and
// count. For tests, evaluation (players_eval) and training.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "foos/control/controller_config.h"
#include "foos/control/players.h"
#include "foos/control/table_loop.h"
#include "foos/sim2d/match.h"

namespace foos::control {

struct MatchSetup {
  sim2d::TableConfig table = sim2d::TableConfig::defaults();
  uint64_t table_seed = 0;  // the model's mechanical-error draws
  // The rules; absent: no referee (nothing is served, nothing ends: for set situations).
  std::optional<sim2d::MatchRules> rules = sim2d::MatchRules{};
  ControllerConfig control;  // every rod's controller; travel_m is set per rod from the table
  uint64_t player_seed = 0;  // home is reset with derive_seed(player_seed, 0), away with 1
  // The controllers run every this many physics steps and their output is held in between:
  // 1 is a 1 kHz controller; 10 is what foos-control does over DDS at the default
  // --tick-steps 10.
  int control_steps = 1;
};

struct MatchStats {
  std::array<int, sim2d::kSides> score{0, 0};
  sim2d::EndReason end_reason = sim2d::EndReason::None;
  int winner = -1;        // -1: a draw or not ended
  double duration_s = 0;  // table time played
  uint64_t steps = 0;
  int serves = 0;
  int stuck_reserves = 0;
  std::array<int, sim2d::kSides> touches{0, 0};  // contacts begun by each side's figures
  // Touches that left the ball faster than 2 m/s toward the other side's goal.
  std::array<int, sim2d::kSides> shots{0, 0};
  uint64_t refused_commands = 0;  // player commands a controller refused (a player bug)
  std::vector<sim2d::MatchEvent> events;
};

class PlayerTable {
 public:
  // A null player leaves its side holding every rod. The players are reset here.
  PlayerTable(const MatchSetup& setup, Player* home, Player* away);

  // One physics step: the players if a decision is due, every controller, the table, the rules.
  void step();
  // Steps until the match ends or max_s of table time has passed.
  void run(double max_s);

  const sim2d::TableModel& model() const { return model_; }
  sim2d::TableState& state() { return state_; }
  const sim2d::TableState& state() const { return state_; }
  const sim2d::Match* match() const { return match_ ? &*match_ : nullptr; }
  bool ended() const { return match_ && match_->ended(); }
  // Events of the last step.
  const std::vector<sim2d::Event>& events() const { return events_; }
  const MatchStats& stats() const { return stats_; }
  // Sees every step's state and events (traces, tests).
  std::function<void(const PlayerTable&)> on_step;

 private:
  sim2d::TableModel model_;
  sim2d::TableState state_;
  std::array<Player*, sim2d::kSides> players_;
  TableLoop loop_;
  std::optional<sim2d::Match> match_;
  std::vector<sim2d::Event> events_;
  MatchStats stats_;
};

// Plays a match to its end (first_to or time limit). setup.rules must be set.
MatchStats play_match(Player& home, Player& away, const MatchSetup& setup);

}  // namespace foos::control

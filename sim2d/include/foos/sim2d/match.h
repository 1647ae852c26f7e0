// The rules of a match as a library: serves, goal pauses, stuck balls, first-to and time
// limits. Used in-process by tests and training, and by the foos-referee service, which feeds it
// the simulator's states and events and sends the serves it asks for back to the simulator.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "foos/config/yaml_config.h"
#include "foos/sim2d/step.h"

namespace foos::sim2d {

// Who gets the ball after a goal (the first serve goes to a side drawn from the seed).
enum class ServeTo { Conceded, Alternate };

// As on a real table the ball comes in through a hole in a side wall at the centre line.
struct ServeRules {
  ServeTo to = ServeTo::Conceded;
  // The ball starts this far from the centre line on the receiver's half, so that the
  // receiver's midfield (0.075 m from the line) has it in reach and the other's has not.
  double x_offset_m = 0.020;
  double min_speed_mps = 0.5;  // inward speed along y, drawn uniformly
  double max_speed_mps = 1.5;
  double max_vx_mps = 0.05;  // |random x component|, drawn uniformly in [-max, max]
  // A serve not seen in play this long after it was asked is asked again (a lost message).
  double retry_s = 0.5;
};

struct MatchRules {
  int first_to = 5;              // goals that win; 0 = no goal limit
  double time_limit_s = 300.0;   // table time from the first update; 0 = no limit
  double kickoff_delay_s = 0.5;  // from the first update to the first serve
  double goal_pause_s = 1.0;     // from a goal to the next serve
  // From the simulator's Stuck event (ball at rest out of reach for physics.stuck_time_s) to
  // the re-serve; the simulator has already waited, so no further wait by default.
  double stuck_reserve_s = 0.0;
  // A ball at rest this long within some figure's reach (nobody plays it, or it lies where
  // a figure touches but cannot move it) is re-served as well; 0 = never.
  double idle_reserve_s = 5.0;
  ServeRules serve;
  uint64_t seed = 0;  // serve side, wall and speeds
};

// Reads the rules' own map (e.g. root.child("match")); absent keys keep the defaults:
//   first_to, time_limit_s, kickoff_delay_s, goal_pause_s, stuck_reserve_s, idle_reserve_s,
//   seed, serve: {to: conceded|alternate, x_offset_m, min_speed_mps, max_speed_mps,
//   max_vx_mps, retry_s}.
// Throws config::ConfigError naming the file and key path.
MatchRules parse_match_rules(const config::Node& match_node);
// A file with the rules under `match:`.
MatchRules load_match_rules(const std::string& file);
// Cross-field checks for rules built in code; throws config::ConfigError naming the member.
void validate(const MatchRules& rules, const std::string& where = "match");

enum class MatchPhase : uint8_t { Waiting = 0, Serving = 1, InPlay = 2, GoalPause = 3, Ended = 4 };
enum class MatchEventType : uint8_t { Kickoff = 0, Goal = 1, StuckReserve = 2, End = 3 };
enum class EndReason : uint8_t { None = 0, FirstTo = 1, TimeLimit = 2 };
const char* to_string(MatchPhase phase);
const char* to_string(MatchEventType type);
const char* to_string(EndReason reason);

struct MatchEvent {
  MatchEventType type;
  double time_s;  // table time
  // Kickoff: the receiver; Goal: the scorer; StuckReserve: the side on whose half the ball
  // lay; End: the winner (-1 for a draw).
  int side = -1;
  std::array<int, kSides> score{0, 0};  // after the event
};
std::string describe(const MatchEvent& event);

// What the referee asks of the table.
struct Action {
  enum class Kind : uint8_t { None = 0, Serve = 1, RemoveBall = 2 };
  Kind kind = Kind::None;
  // Serve: where the ball is placed and its velocity, table frame.
  double x_m = 0, y_m = 0;
  double vx_mps = 0, vy_mps = 0;
  int receiver = -1;  // the side the serve goes to
  bool serve() const { return kind == Kind::Serve; }
};

// The whole state of a Match as plain values, so the referee can publish it and resume from
// it after a restart: Match(rules, snapshot) continues exactly where snapshot() was taken.
struct MatchSnapshot {
  MatchPhase phase = MatchPhase::Waiting;
  std::array<int, kSides> score{0, 0};  // the match's: each goal the table's score rose by
  // The table's score at the last update: a rise over it is a goal, a fall (a reset, or a
  // simulator resumed from an older state) changes nothing of the match's score.
  std::array<int, kSides> table_score{0, 0};
  uint32_t table_epoch = 0;  // the table run table_score was seen in (TableState.epoch)
  double start_s = 0;        // table time of the first update
  double phase_start_s = 0;  // table time the phase began
  double serve_due_s = 0;    // Serving/GoalPause: when the serve is asked
  bool serve_asked = false;  // Serving: asked, not yet seen in play
  double serve_asked_s = 0;
  Action serve;              // the serve asked (or to ask, once due)
  int next_receiver = 0;     // side of the next serve
  int next_wall = 1;         // +1: the next serve comes from the wall at +y (table frame)
  double rest_since_s = -1;  // InPlay: table time the ball came to rest, -1 = moving
  int serves = 0;            // serves asked, retries not counted
  int goals = 0;
  int stuck_reserves = 0;  // Stuck events and idle balls re-served
  EndReason end_reason = EndReason::None;
  int winner = -1;   // Ended: the side that won, -1 = draw
  uint64_t rng = 0;  // the serve generator's state
};
// A one-line text form of a snapshot (key=value;...), numbers exact; decode throws
// std::invalid_argument naming the key for a text it cannot read.
std::string encode(const MatchSnapshot& snapshot);
MatchSnapshot decode_match_snapshot(const std::string& text);
bool operator==(const MatchSnapshot& a, const MatchSnapshot& b);

class Match {
 public:
  // Throws config::ConfigError for invalid rules.
  explicit Match(const MatchRules& rules);
  Match(const MatchRules& rules, const MatchSnapshot& snapshot);

  // Call with every new table state and the simulator's events since the previous call (once
  // per physics step in-process; once per table_state sample over DDS). Reads only the state's
  // time_s, score and ball (position, velocity, in_play): what foos/table_state carries. The
  // score is always the table's: a goal is counted when TableState::score rises, so a lost
  // Goal event cannot lose a goal. Returns what the table should do now.
  Action update(const TableModel& model, const TableState& state,
                const std::vector<Event>& step_events);

  // Events of the last update, in order.
  const std::vector<MatchEvent>& events() const { return events_; }
  MatchPhase phase() const { return s_.phase; }
  const std::array<int, kSides>& score() const { return s_.score; }
  bool ended() const { return s_.phase == MatchPhase::Ended; }
  const MatchRules& rules() const { return rules_; }
  const MatchSnapshot& snapshot() const { return s_; }
  // The table's states come from its run `epoch` from now on (a simulator that resumed from its
  // state file). Its score is judged as ever: a fall (an older saved state) is followed and the
  // match's count stands; a rise over the last score seen (a goal the table saved and was
  // killed before it told) is a goal.
  void set_table_epoch(uint32_t epoch) { s_.table_epoch = epoch; }

 private:
  void enter(MatchPhase phase, double t_s);
  void emit(MatchEventType type, double t_s, int side);
  void end(EndReason reason, double t_s);
  void schedule_serve(double due_s, int receiver, double t_s, MatchPhase phase);
  Action draw_serve(const TableModel& model, int receiver);
  double uniform(double lo, double hi);

  MatchRules rules_;
  MatchSnapshot s_;
  std::vector<MatchEvent> events_;
};

// For in-process use: a serve places the ball (place_ball), RemoveBall takes it out of play.
void apply(const Action& action, TableState& state);

}  // namespace foos::sim2d

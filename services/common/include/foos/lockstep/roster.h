// The lockstep protocol without a transport (docs/spec.md, "Lockstep"): the kinds, actions and
// roles of foos/sim_control as typed values, and the roster of who must answer which tick.
// foos-sim keeps one roster for the agents it waits for (controls, referees, sensors), each
// foos-control one for its side's players; both only bind it to their topics.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace foos::lockstep {

// SimControl.kind.
enum class Kind : uint8_t { Register = 0, Unregister = 1, Ack = 2, Pause = 3, Resume = 4 };
// SimControl.action, carried by an ack: what the table does before the next tick.
enum class Action : uint8_t { None = 0, PlaceBall = 1, RemoveBall = 2, Reset = 3 };
// SimControl.role: who an agent is to the table.
enum class Role : uint8_t { Control = 0, Player = 1, Referee = 2, Observer = 3, Sensor = 4 };
// SimControl.side of an agent that plays no side.
inline constexpr uint8_t kNoSide = 255;

// The typed value of a wire byte, or nothing for a byte no value has.
std::optional<Kind> kind_of(uint8_t wire);
std::optional<Action> action_of(uint8_t wire);
std::optional<Role> role_of(uint8_t wire);
const char* to_string(Kind kind);
const char* to_string(Action action);
const char* to_string(Role role);

// What a role may ask of the table (docs/spec.md 5): a referee serves, removes the ball, pauses
// and resumes; an observer (an operator's display) pauses and resumes; a player (an agent that
// plays episodes, Star-Kick's trials) resets the table; a sensor acks without an action; a
// control answers with motor commands, not acks. Registering and unregistering are everyone's.
bool allowed(Role role, Kind kind);
bool allowed(Role role, Action action);

inline constexpr uint64_t kNever = UINT64_MAX;  // no tick answered yet

struct Agent {
  Role role = Role::Observer;
  int side = kNoSide;
  uint32_t period_ticks = 1;        // answers every period_ticks-th tick
  uint64_t answered_tick = kNever;  // the last tick it answered
  bool lost = false;                // stopped answering: not waited for until it answers again
};

// What an ack did to the roster.
enum class AckResult {
  Counted,   // a new answer
  Repeated,  // this tick (or a later one) was answered already: ignore the ack's action
  Future,    // a tick later than the current one: a previous run's, stale
  Unknown,   // no such agent
};

class Roster {
 public:
  // The roles whose answers a tick waits for; agents of other roles are listed only.
  explicit Roster(std::vector<Role> waits_for);

  // Registers `id` (a period of 0 counts as 1). True for a new agent; registering again keeps
  // the agent's answers.
  bool add(const std::string& id, Role role, int side, uint32_t period_ticks);
  void remove(const std::string& id);
  // The table began a new epoch (a resumed simulator: its ticks start again from the saved
  // one): every agent owes from there, nothing it answered before counts, none is lost.
  void restart();

  // `id` answered `tick` while the current tick is `current_tick`; a counted answer clears lost.
  AckResult ack(const std::string& id, uint64_t tick, uint64_t current_tick);
  // `id` answered `tick`, whatever it answered before (a player's rod commands); false for an
  // unknown agent. Clears lost.
  bool answer(const std::string& id, uint64_t tick);
  // Every agent of `role` on `side` answered `tick` (a side's motor command answers its
  // control); each is no longer lost.
  void answer_all(Role role, int side, uint64_t tick);

  // Whether `a` must still answer `tick`: not lost, of a waited-for role, `tick` is one of its
  // period's, it has not answered it, and for a sensor only while the tick has frames.
  bool owes(const Agent& a, uint64_t tick, bool tick_has_frames = true) const;
  // Whether no agent owes `tick`.
  bool answered(uint64_t tick, bool tick_has_frames = true) const;
  // Marks lost every agent that owes `tick` (a lockstep timeout) and returns their ids.
  std::vector<std::string> give_up(uint64_t tick, bool tick_has_frames = true);

  bool waits_for(Role role) const;
  const Agent* find(const std::string& id) const;
  int count(Role role) const;
  int waited_count() const;  // agents of the waited-for roles
  const std::map<std::string, Agent>& agents() const { return agents_; }

 private:
  std::vector<Role> waits_for_;
  std::map<std::string, Agent> agents_;
};

}  // namespace foos::lockstep

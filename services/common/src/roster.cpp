#include "foos/lockstep/roster.h"

#include <algorithm>

namespace foos::lockstep {

std::optional<Kind> kind_of(uint8_t wire) {
  if (wire > static_cast<uint8_t>(Kind::Resume)) return std::nullopt;
  return static_cast<Kind>(wire);
}

std::optional<Action> action_of(uint8_t wire) {
  if (wire > static_cast<uint8_t>(Action::Reset)) return std::nullopt;
  return static_cast<Action>(wire);
}

std::optional<Role> role_of(uint8_t wire) {
  if (wire > static_cast<uint8_t>(Role::Sensor)) return std::nullopt;
  return static_cast<Role>(wire);
}

const char* to_string(Kind kind) {
  switch (kind) {
    case Kind::Register:
      return "register";
    case Kind::Unregister:
      return "unregister";
    case Kind::Ack:
      return "ack";
    case Kind::Pause:
      return "pause";
    case Kind::Resume:
      return "resume";
  }
  return "?";
}

const char* to_string(Action action) {
  switch (action) {
    case Action::None:
      return "none";
    case Action::PlaceBall:
      return "place ball";
    case Action::RemoveBall:
      return "remove ball";
    case Action::Reset:
      return "reset";
  }
  return "?";
}

const char* to_string(Role role) {
  switch (role) {
    case Role::Control:
      return "control";
    case Role::Player:
      return "player";
    case Role::Referee:
      return "referee";
    case Role::Observer:
      return "observer";
    case Role::Sensor:
      return "sensor";
  }
  return "?";
}

bool allowed(Role role, Kind kind) {
  switch (kind) {
    case Kind::Register:
    case Kind::Unregister:
      return true;
    case Kind::Ack:
      return role == Role::Referee || role == Role::Sensor || role == Role::Player;
    case Kind::Pause:
    case Kind::Resume:
      return role == Role::Referee || role == Role::Observer;
  }
  return false;
}

bool allowed(Role role, Action action) {
  if (!allowed(role, Kind::Ack)) return false;
  switch (action) {
    case Action::None:
      return true;
    case Action::PlaceBall:
    case Action::RemoveBall:
      return role == Role::Referee;
    case Action::Reset:
      return role == Role::Player;
  }
  return false;
}

Roster::Roster(std::vector<Role> waits_for) : waits_for_(std::move(waits_for)) {}

bool Roster::add(const std::string& id, Role role, int side, uint32_t period_ticks) {
  return agents_.try_emplace(id, Agent{role, side, std::max<uint32_t>(1, period_ticks)}).second;
}

void Roster::remove(const std::string& id) {
  agents_.erase(id);
}

void Roster::restart() {
  for (auto& [id, a] : agents_) a.answered_tick = kNever, a.lost = false;
}

AckResult Roster::ack(const std::string& id, uint64_t tick, uint64_t current_tick) {
  auto it = agents_.find(id);
  if (it == agents_.end()) return AckResult::Unknown;
  if (tick > current_tick) return AckResult::Future;
  Agent& a = it->second;
  // An answer at or before the last one is a repeat, unless the last one lies beyond the
  // current tick (a previous run's table counted higher).
  if (a.answered_tick != kNever && tick <= a.answered_tick && a.answered_tick <= current_tick)
    return AckResult::Repeated;
  a.answered_tick = tick;
  a.lost = false;
  return AckResult::Counted;
}

bool Roster::answer(const std::string& id, uint64_t tick) {
  auto it = agents_.find(id);
  if (it == agents_.end()) return false;
  it->second.answered_tick = tick;
  it->second.lost = false;
  return true;
}

void Roster::answer_all(Role role, int side, uint64_t tick) {
  for (auto& [id, a] : agents_)
    if (a.role == role && a.side == side) a.answered_tick = tick, a.lost = false;
}

bool Roster::waits_for(Role role) const {
  return std::find(waits_for_.begin(), waits_for_.end(), role) != waits_for_.end();
}

bool Roster::owes(const Agent& a, uint64_t tick, bool tick_has_frames) const {
  if (a.lost || !waits_for(a.role) || tick % a.period_ticks != 0) return false;
  if (a.role == Role::Sensor && !tick_has_frames) return false;
  return a.answered_tick == kNever || a.answered_tick < tick;
}

bool Roster::answered(uint64_t tick, bool tick_has_frames) const {
  for (const auto& [id, a] : agents_)
    if (owes(a, tick, tick_has_frames)) return false;
  return true;
}

std::vector<std::string> Roster::give_up(uint64_t tick, bool tick_has_frames) {
  std::vector<std::string> lost;
  for (auto& [id, a] : agents_)
    if (owes(a, tick, tick_has_frames)) {
      a.lost = true;
      lost.push_back(id);
    }
  return lost;
}

const Agent* Roster::find(const std::string& id) const {
  auto it = agents_.find(id);
  return it == agents_.end() ? nullptr : &it->second;
}

int Roster::count(Role role) const {
  int n = 0;
  for (const auto& [id, a] : agents_) n += a.role == role;
  return n;
}

int Roster::waited_count() const {
  int n = 0;
  for (const auto& [id, a] : agents_) n += waits_for(a.role);
  return n;
}

}  // namespace foos::lockstep

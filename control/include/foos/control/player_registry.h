// Players by name: every rule-based player (the classic full-table player, paper 001's four
// one-rod opponents, a fixed rod, random play) is registered once here and then made from a
// spec string such as "tracking:max_speed_mps=1.5", "oscillating:min_frequency_radps=1,
// max_frequency_radps=10", "classic:skill=weak,kick_power=0.8" or "policy:results/run/
// policy.pb" (registered by the learning library). foos-opponent, foos-agent, `foos eval` and
// the training files all take such specs, so a new opponent is one registration (add() below,
// or a line in the built-ins of player_registry.cpp) and needs no other change.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "foos/control/players.h"

namespace foos::control {

// A spec's parameters: key=value pairs, read by the factory and checked at the end.
class PlayerParams {
 public:
  PlayerParams(std::string player, std::map<std::string, std::string> values)
      : player_(std::move(player)), values_(std::move(values)) {}
  // A finite number (absent: `fallback`); throws std::invalid_argument naming the player and
  // the key for a value that is not a finite number.
  double number(const std::string& key, double fallback);
  bool flag(const std::string& key, bool fallback);  // true/false/1/0
  std::string text(const std::string& key, const std::string& fallback);
  // Throws std::invalid_argument for a key no read asked for, with the keys that were asked.
  void finish() const;

 private:
  std::string player_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> asked_;
};

// What a player is made for: its table, its side, and for a one-rod opponent its rod.
struct PlayerContext {
  const sim2d::TableModel* model = nullptr;
  int side = 0;
  Role role = Role::Midfield;
};

class PlayerRegistry {
 public:
  using PlayerFactory = std::function<std::unique_ptr<Player>(const PlayerContext&, PlayerParams&)>;
  using RodFactory = std::function<std::unique_ptr<RodPolicy>(const PlayerContext&, PlayerParams&)>;
  // The argument after "name:" is a path, not key=value pairs (policy:PATH).
  using PathFactory =
      std::function<std::unique_ptr<Player>(const PlayerContext&, const std::string& path)>;

  // The built-in players.
  static PlayerRegistry& instance();

  // A full-side player. Throws std::invalid_argument for a name already taken.
  void add(const std::string& name, const std::string& help, PlayerFactory factory);
  // A one-rod policy; as a player it plays context.role (parameter `rod` overrides it), every
  // other rod raised horizontal out of the ball's way.
  void add_rod_policy(const std::string& name, const std::string& help, RodFactory factory);
  void add_path(const std::string& name, const std::string& help, PathFactory factory);

  // Makes a player from a spec; throws std::invalid_argument naming the spec and what is wrong
  // (an unknown name with the known ones, an unknown key with the known ones, a bad value).
  std::unique_ptr<Player> make(const std::string& spec, const PlayerContext& context) const;
  // The one-rod policy of a spec for context.role: a rod policy's, or a full player's command
  // for that rod.
  std::unique_ptr<RodPolicy> make_rod_policy(const std::string& spec,
                                             const PlayerContext& context) const;
  // Checks a spec by making it on the default table; throws as make() does.
  void check(const std::string& spec) const;

  std::vector<std::string> names() const;
  // One line per player: name, what it is, its parameters.
  std::string help() const;
  // The spec's player name: "tracking" of "tracking:max_speed_mps=1.5".
  static std::string name_of(const std::string& spec);

 private:
  struct Entry {
    std::string help;
    PlayerFactory player;
    RodFactory rod;
    PathFactory path;
  };
  void insert(const std::string& name, Entry entry);
  const Entry& find(const std::string& spec) const;
  // A one-rod entry's policy from the spec; *role: the rod it plays (context.role or rod=).
  std::unique_ptr<RodPolicy> rod_policy(const Entry& entry, const std::string& spec,
                                        const PlayerContext& context, Role* role) const;
  std::map<std::string, Entry> entries_;
};

}  // namespace foos::control

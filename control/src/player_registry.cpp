#include "foos/control/player_registry.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "foos/control/players_classic.h"
#include "foos/control/policy_paper.h"

namespace foos::control {

namespace {

constexpr double kRaised_rad = std::numbers::pi / 2;

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

struct ParsedSpec {
  std::string name, rest;
};
ParsedSpec split(const std::string& spec) {
  const size_t colon = spec.find(':');
  if (colon == std::string::npos) return {trim(spec), ""};
  return {trim(spec.substr(0, colon)), spec.substr(colon + 1)};
}

std::map<std::string, std::string> key_values(const std::string& spec, const std::string& rest) {
  std::map<std::string, std::string> out;
  size_t start = 0;
  while (start <= rest.size()) {
    size_t comma = rest.find(',', start);
    if (comma == std::string::npos) comma = rest.size();
    const std::string item = trim(rest.substr(start, comma - start));
    start = comma + 1;
    if (item.empty()) {
      if (comma == rest.size()) break;
      throw std::invalid_argument("player '" + spec + "': an empty parameter");
    }
    const size_t eq = item.find('=');
    if (eq == std::string::npos)
      throw std::invalid_argument("player '" + spec + "': parameter '" + item +
                                  "' is not key=value");
    const std::string key = trim(item.substr(0, eq));
    if (key.empty() || out.count(key))
      throw std::invalid_argument("player '" + spec + "': parameter '" + key +
                                  (key.empty() ? "' has no key" : "' given twice"));
    out[key] = trim(item.substr(eq + 1));
  }
  return out;
}

Role rod_role(PlayerParams& p, Role fallback) {
  const std::string rod = p.text("rod", "");
  if (rod.empty()) return fallback;
  for (int r = 0; r < kRodsPerSide; ++r)
    if (sim2d::rod_id(r) == "home." + rod) return static_cast<Role>(r);
  throw std::invalid_argument("rod '" + rod + "' is not goalie, defense, midfield or attack");
}

// A full player seen through one rod: its command for that rod.
class OneRodOfPlayer : public RodPolicy {
 public:
  OneRodOfPlayer(std::unique_ptr<Player> player, Role role)
      : player_(std::move(player)), role_(role) {}
  void reset(uint64_t seed) override { player_->reset(seed); }
  RodCommand decide(const PlayerView& view) override {
    return player_->decide(view)[static_cast<int>(role_)];
  }
  std::string name() const override { return player_->name(); }

 private:
  std::unique_ptr<Player> player_;
  Role role_;
};

// Every rod draws a ternary discrete action per axis each decision: paper 001's random
// baseline, at power `power`.
class RandomPlayer : public Player {
 public:
  explicit RandomPlayer(double power) : power_(power) {}
  void reset(uint64_t seed) override { rng_.seed(seed); }
  std::array<RodCommand, kRodsPerSide> decide(const PlayerView&) override {
    std::array<RodCommand, kRodsPerSide> out;
    for (RodCommand& c : out) {
      c.mode = Mode::Discrete;
      c.lateral = power_ * static_cast<double>(static_cast<int>(rng_.next() % 3) - 1);
      c.rotary = power_ * static_cast<double>(static_cast<int>(rng_.next() % 3) - 1);
    }
    return out;
  }
  std::string name() const override { return "random"; }

 private:
  double power_;
  PolicyRandom rng_;
};

class HoldPlayer : public Player {
 public:
  void reset(uint64_t) override {}
  std::array<RodCommand, kRodsPerSide> decide(const PlayerView&) override { return {}; }
  std::string name() const override { return "hold"; }
};

ClassicSkill classic_from(PlayerParams& p) {
  ClassicSkill s = classic_skill(p.text("skill", "strong"));
  s.reaction_delay_s = p.number("reaction_delay_s", s.reaction_delay_s);
  s.compensates_delay = p.flag("compensates_delay", s.compensates_delay);
  s.predicts_crossing = p.flag("predicts_crossing", s.predicts_crossing);
  s.aim_noise_rad = p.number("aim_noise_rad", s.aim_noise_rad);
  s.aims_at_gaps = p.flag("aims_at_gaps", s.aims_at_gaps);
  s.kick_power = p.number("kick_power", s.kick_power);
  s.lateral_speed = p.number("lateral_speed", s.lateral_speed);
  s.position_noise_m = p.number("position_noise_m", s.position_noise_m);
  s.max_kick_ball_speed_mps = p.number("max_kick_ball_speed_mps", s.max_kick_ball_speed_mps);
  s.wind_angle_rad = p.number("wind_angle_rad", s.wind_angle_rad);
  return s;
}

OscillatingParams oscillating_from(PlayerParams& p, OscillatingParams o = {}) {
  o.min_frequency_radps = p.number("min_frequency_radps", o.min_frequency_radps);
  o.max_frequency_radps = p.number("max_frequency_radps", o.max_frequency_radps);
  o.amplitude = p.number("amplitude", o.amplitude);
  o.angle_rad = p.number("angle_rad", o.angle_rad);
  if (!(o.min_frequency_radps > 0 && o.min_frequency_radps <= o.max_frequency_radps))
    throw std::invalid_argument("oscillating: need 0 < min_frequency_radps <= max_frequency_radps");
  if (!(o.amplitude > 0 && o.amplitude <= 1))
    throw std::invalid_argument("oscillating: amplitude must be in (0, 1]");
  return o;
}

TrackingParams tracking_from(PlayerParams& p, TrackingParams t = {}) {
  t.max_speed_mps = p.number("max_speed_mps", t.max_speed_mps);
  t.angle_rad = p.number("angle_rad", t.angle_rad);
  if (!(t.max_speed_mps > 0)) throw std::invalid_argument("tracking: max_speed_mps must be > 0");
  return t;
}

PlayerRegistry make_builtins() {
  PlayerRegistry r;
  r.add("classic",
        "the hand-coded full-table player; skill=strong|weak, then any of its skill's fields "
        "(reaction_delay_s, aim_noise_rad, kick_power, lateral_speed, position_noise_m, "
        "max_kick_ball_speed_mps, wind_angle_rad, compensates_delay, predicts_crossing, "
        "aims_at_gaps)",
        [](const PlayerContext& c, PlayerParams& p) -> std::unique_ptr<Player> {
          return std::make_unique<ClassicPlayer>(player_geometry(*c.model, c.side),
                                                 classic_from(p));
        });
  r.add_rod_policy("oscillating",
                   "paper 001: a sine across the travel at a frequency drawn in "
                   "[min_frequency_radps, max_frequency_radps] (2, 8); amplitude, angle_rad",
                   [](const PlayerContext&, PlayerParams& p) -> std::unique_ptr<RodPolicy> {
                     return std::make_unique<OscillatingPolicy>(oscillating_from(p));
                   });
  r.add_rod_policy("tracking",
                   "paper 001: a figure in front of the ball, at most max_speed_mps (1.0); "
                   "angle_rad",
                   [](const PlayerContext& c, PlayerParams& p) -> std::unique_ptr<RodPolicy> {
                     return std::make_unique<TrackingPolicy>(player_geometry(*c.model, c.side),
                                                             c.role, tracking_from(p));
                   });
  r.add_rod_policy(
      "biased_random",
      "paper 001: targets from a mixture of two Gaussians (means in [min_mean, max_mean], "
      "stddevs in [min_stddev, max_stddev]); reached_m, hold_s, angle_rad",
      [](const PlayerContext& c, PlayerParams& p) -> std::unique_ptr<RodPolicy> {
        BiasedRandomParams b;
        b.min_mean = p.number("min_mean", b.min_mean);
        b.max_mean = p.number("max_mean", b.max_mean);
        b.min_stddev = p.number("min_stddev", b.min_stddev);
        b.max_stddev = p.number("max_stddev", b.max_stddev);
        b.reached_m = p.number("reached_m", b.reached_m);
        b.hold_s = p.number("hold_s", b.hold_s);
        b.angle_rad = p.number("angle_rad", b.angle_rad);
        if (!(-1 <= b.min_mean && b.min_mean <= b.max_mean && b.max_mean <= 1))
          throw std::invalid_argument("biased_random: need -1 <= min_mean <= max_mean <= 1");
        if (!(0 < b.min_stddev && b.min_stddev <= b.max_stddev))
          throw std::invalid_argument("biased_random: need 0 < min_stddev <= max_stddev");
        return std::make_unique<BiasedRandomPolicy>(player_geometry(*c.model, c.side), c.role, b);
      });
  r.add_rod_policy(
      "deceptive",
      "paper 001: oscillating until a pass faster than pass_speed_mps (0.5) comes, then "
      "tracking, back after rearm_s (1.0); the oscillating and tracking parameters",
      [](const PlayerContext& c, PlayerParams& p) -> std::unique_ptr<RodPolicy> {
        DeceptiveParams d;
        d.pass_speed_mps = p.number("pass_speed_mps", d.pass_speed_mps);
        d.rearm_s = p.number("rearm_s", d.rearm_s);
        d.oscillating = oscillating_from(p, d.oscillating);
        d.tracking = tracking_from(p, d.tracking);
        return std::make_unique<DeceptivePolicy>(player_geometry(*c.model, c.side), c.role, d);
      });
  r.add_rod_policy("fixed", "a rod held at lateral (fraction of the travel, 0) and angle_rad (0)",
                   [](const PlayerContext&, PlayerParams& p) -> std::unique_ptr<RodPolicy> {
                     const double lateral = p.number("lateral", 0.0);
                     if (std::abs(lateral) > 1)
                       throw std::invalid_argument("fixed: lateral must be in [-1, 1]");
                     return std::make_unique<FixedPolicy>(lateral, p.number("angle_rad", 0.0));
                   });
  r.add("random", "every rod a random ternary action per axis each decision, at power (1)",
        [](const PlayerContext&, PlayerParams& p) -> std::unique_ptr<Player> {
          const double power = p.number("power", 1.0);
          if (!(power > 0 && power <= 1))
            throw std::invalid_argument("random: power must be in (0, 1]");
          return std::make_unique<RandomPlayer>(power);
        });
  r.add("hold", "every rod holds where it is",
        [](const PlayerContext&, PlayerParams&) -> std::unique_ptr<Player> {
          return std::make_unique<HoldPlayer>();
        });
  return r;
}

}  // namespace

double PlayerParams::number(const std::string& key, double fallback) {
  asked_.push_back(key);
  auto it = values_.find(key);
  if (it == values_.end()) return fallback;
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(it->second, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != it->second.size() || !std::isfinite(v))
    throw std::invalid_argument(player_ + ": " + key + " must be a finite number, got '" +
                                it->second + "'");
  return v;
}

bool PlayerParams::flag(const std::string& key, bool fallback) {
  asked_.push_back(key);
  auto it = values_.find(key);
  if (it == values_.end()) return fallback;
  if (it->second == "true" || it->second == "1") return true;
  if (it->second == "false" || it->second == "0") return false;
  throw std::invalid_argument(player_ + ": " + key + " must be true or false, got '" + it->second +
                              "'");
}

std::string PlayerParams::text(const std::string& key, const std::string& fallback) {
  asked_.push_back(key);
  auto it = values_.find(key);
  return it == values_.end() ? fallback : it->second;
}

void PlayerParams::finish() const {
  for (const auto& [key, value] : values_) {
    bool known = false;
    for (const std::string& a : asked_) known = known || a == key;
    if (known) continue;
    std::string list;
    for (const std::string& a : asked_) list += (list.empty() ? "" : ", ") + a;
    throw std::invalid_argument(player_ + ": unknown parameter '" + key + "' (" +
                                (list.empty() ? "it takes none" : "known: " + list) + ")");
  }
}

PlayerRegistry& PlayerRegistry::instance() {
  static PlayerRegistry registry = make_builtins();
  return registry;
}

void PlayerRegistry::insert(const std::string& name, Entry entry) {
  if (name.empty() || name.find_first_of(":,= ") != std::string::npos)
    throw std::invalid_argument("PlayerRegistry: '" + name + "' is not a player name");
  if (!entries_.emplace(name, std::move(entry)).second)
    throw std::invalid_argument("PlayerRegistry: '" + name + "' is registered already");
}

void PlayerRegistry::add(const std::string& name, const std::string& help, PlayerFactory f) {
  insert(name, {help, std::move(f), nullptr, nullptr});
}

void PlayerRegistry::add_rod_policy(const std::string& name, const std::string& help,
                                    RodFactory f) {
  insert(name, {help + "; rod=goalie|defense|midfield|attack", nullptr, std::move(f), nullptr});
}

void PlayerRegistry::add_path(const std::string& name, const std::string& help, PathFactory f) {
  insert(name, {help, nullptr, nullptr, std::move(f)});
}

std::string PlayerRegistry::name_of(const std::string& spec) {
  return split(spec).name;
}

const PlayerRegistry::Entry& PlayerRegistry::find(const std::string& spec) const {
  const std::string name = name_of(spec);
  auto it = entries_.find(name);
  if (it == entries_.end()) {
    std::string known;
    for (const auto& [n, e] : entries_) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown player '" + name + "' in '" + spec + "' (known: " + known +
                                ")");
  }
  return it->second;
}

std::unique_ptr<Player> PlayerRegistry::make(const std::string& spec,
                                             const PlayerContext& context) const {
  const Entry& e = find(spec);
  if (!context.model) throw std::invalid_argument("PlayerRegistry::make: no table model");
  const ParsedSpec s = split(spec);
  if (e.path) {
    if (trim(s.rest).empty())
      throw std::invalid_argument("player '" + spec + "': give a file, " + s.name + ":PATH");
    return e.path(context, trim(s.rest));
  }
  if (e.rod) {
    Role role = context.role;
    std::unique_ptr<RodPolicy> policy = rod_policy(e, spec, context, &role);
    std::array<std::unique_ptr<RodPolicy>, kRodsPerSide> rods;
    for (int i = 0; i < kRodsPerSide; ++i)
      rods[i] = i == static_cast<int>(role) ? std::move(policy)
                                            : std::make_unique<FixedPolicy>(0.0, kRaised_rad);
    return std::make_unique<RodPolicyPlayer>("paper_" + s.name, std::move(rods));
  }
  PlayerParams params(s.name, key_values(spec, s.rest));
  std::unique_ptr<Player> player = e.player(context, params);
  params.finish();
  return player;
}

std::unique_ptr<RodPolicy> PlayerRegistry::rod_policy(const Entry& e, const std::string& spec,
                                                      const PlayerContext& context,
                                                      Role* role) const {
  const ParsedSpec s = split(spec);
  PlayerParams params(s.name, key_values(spec, s.rest));
  PlayerContext c = context;
  c.role = *role = rod_role(params, context.role);
  std::unique_ptr<RodPolicy> policy = e.rod(c, params);
  params.finish();
  return policy;
}

std::unique_ptr<RodPolicy> PlayerRegistry::make_rod_policy(const std::string& spec,
                                                           const PlayerContext& context) const {
  const Entry& e = find(spec);
  if (!e.rod) return std::make_unique<OneRodOfPlayer>(make(spec, context), context.role);
  if (!context.model) throw std::invalid_argument("PlayerRegistry: no table model");
  Role role = context.role;
  return rod_policy(e, spec, context, &role);
}

void PlayerRegistry::check(const std::string& spec) const {
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  make(spec, {&model, 0, Role::Midfield});
}

std::vector<std::string> PlayerRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [n, e] : entries_) out.push_back(n);
  return out;
}

std::string PlayerRegistry::help() const {
  std::string out;
  for (const auto& [n, e] : entries_) out += "  " + n + ": " + e.help + "\n";
  return out;
}

}  // namespace foos::control

#include "foos/sim2d/match.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "foos/sim2d/frames.h"

namespace foos::sim2d {

namespace {

using config::ConfigError;
using config::format_number;
using config::in_range;
using config::Node;
using config::non_negative;
using config::positive;

// Times this close count as reached: due times are sums of a start and a pause, compared with
// the table's clock, a sum of 1 ms steps.
constexpr double kTimeTolerance_s = 1e-9;

// SplitMix64: one 64-bit word of state, so the generator fits in the snapshot.
uint64_t next_random(uint64_t& state) {
  uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

}  // namespace

// --- rules ------------------------------------------------------------------------------------

MatchRules parse_match_rules(const Node& n) {
  MatchRules r;
  r.first_to = n.integer("first_to", r.first_to, non_negative());
  r.time_limit_s = n.number("time_limit_s", r.time_limit_s, non_negative());
  r.kickoff_delay_s = n.number("kickoff_delay_s", r.kickoff_delay_s, non_negative());
  r.goal_pause_s = n.number("goal_pause_s", r.goal_pause_s, non_negative());
  r.stuck_reserve_s = n.number("stuck_reserve_s", r.stuck_reserve_s, non_negative());
  r.idle_reserve_s = n.number("idle_reserve_s", r.idle_reserve_s, non_negative());
  r.seed = static_cast<uint64_t>(n.integer("seed", 0, non_negative()));

  const Node s = n.child("serve");
  r.serve.to = s.choice("to", "conceded", {"conceded", "alternate"}) == "conceded"
                   ? ServeTo::Conceded
                   : ServeTo::Alternate;
  r.serve.x_offset_m = s.number("x_offset_m", r.serve.x_offset_m, in_range(0.0, 0.2));
  r.serve.min_speed_mps = s.number("min_speed_mps", r.serve.min_speed_mps, positive());
  r.serve.max_speed_mps = s.number("max_speed_mps", r.serve.max_speed_mps, positive());
  if (r.serve.max_speed_mps < r.serve.min_speed_mps)
    s.fail("max_speed_mps", "must be >= min_speed_mps (" + format_number(r.serve.min_speed_mps) +
                                "), got " + format_number(r.serve.max_speed_mps));
  r.serve.max_vx_mps = s.number("max_vx_mps", r.serve.max_vx_mps, non_negative());
  r.serve.retry_s = s.number("retry_s", r.serve.retry_s, positive());
  s.finish();
  n.finish();
  return r;
}

MatchRules load_match_rules(const std::string& file) {
  const Node root = Node::load_file(file);
  const Node match = root.child("match");
  root.finish();
  return parse_match_rules(match);
}

void validate(const MatchRules& r, const std::string& where) {
  auto demand = [&](bool ok, const std::string& key, const std::string& reason, double got) {
    if (!ok) throw ConfigError(where + "." + key + ": " + reason + ", got " + format_number(got));
  };
  auto finite_non_negative = [](double v) { return std::isfinite(v) && v >= 0; };
  demand(r.first_to >= 0, "first_to", "must be >= 0", r.first_to);
  demand(finite_non_negative(r.time_limit_s), "time_limit_s", "must be >= 0", r.time_limit_s);
  demand(finite_non_negative(r.kickoff_delay_s), "kickoff_delay_s", "must be >= 0",
         r.kickoff_delay_s);
  demand(finite_non_negative(r.goal_pause_s), "goal_pause_s", "must be >= 0", r.goal_pause_s);
  demand(finite_non_negative(r.stuck_reserve_s), "stuck_reserve_s", "must be >= 0",
         r.stuck_reserve_s);
  demand(finite_non_negative(r.idle_reserve_s), "idle_reserve_s", "must be >= 0", r.idle_reserve_s);
  const ServeRules& s = r.serve;
  demand(finite_non_negative(s.x_offset_m) && s.x_offset_m <= 0.2, "serve.x_offset_m",
         "must be in [0, 0.2]", s.x_offset_m);
  demand(std::isfinite(s.min_speed_mps) && s.min_speed_mps > 0, "serve.min_speed_mps",
         "must be > 0", s.min_speed_mps);
  demand(std::isfinite(s.max_speed_mps) && s.max_speed_mps >= s.min_speed_mps,
         "serve.max_speed_mps", "must be >= serve.min_speed_mps", s.max_speed_mps);
  demand(finite_non_negative(s.max_vx_mps), "serve.max_vx_mps", "must be >= 0", s.max_vx_mps);
  demand(std::isfinite(s.retry_s) && s.retry_s > 0, "serve.retry_s", "must be > 0", s.retry_s);
}

// --- names ------------------------------------------------------------------------------------

const char* to_string(MatchPhase phase) {
  switch (phase) {
    case MatchPhase::Waiting:
      return "waiting";
    case MatchPhase::Serving:
      return "serving";
    case MatchPhase::InPlay:
      return "in_play";
    case MatchPhase::GoalPause:
      return "goal_pause";
    case MatchPhase::Ended:
      return "ended";
  }
  return "unknown";
}

const char* to_string(MatchEventType type) {
  switch (type) {
    case MatchEventType::Kickoff:
      return "kickoff";
    case MatchEventType::Goal:
      return "goal";
    case MatchEventType::StuckReserve:
      return "stuck_reserve";
    case MatchEventType::End:
      return "end";
  }
  return "unknown";
}

const char* to_string(EndReason reason) {
  switch (reason) {
    case EndReason::None:
      return "none";
    case EndReason::FirstTo:
      return "first_to";
    case EndReason::TimeLimit:
      return "time_limit";
  }
  return "unknown";
}

std::string describe(const MatchEvent& e) {
  static constexpr const char* kSide[] = {"home", "away"};
  const char* side = e.side >= 0 && e.side < kSides ? kSide[e.side] : "none";
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.3f s %s %s (%d:%d)", e.time_s, to_string(e.type), side,
                e.score[0], e.score[1]);
  return buf;
}

// --- snapshot text ------------------------------------------------------------------------------

namespace {

// The snapshot's fields in one table, so encode and decode cannot disagree.
template <class Fn>
void for_each_field(MatchSnapshot& s, Fn&& fn) {
  int phase = static_cast<int>(s.phase), end_reason = static_cast<int>(s.end_reason);
  int kind = static_cast<int>(s.serve.kind), serve_asked = s.serve_asked;
  fn("phase", phase);
  fn("score0", s.score[0]);
  fn("score1", s.score[1]);
  fn("table_score0", s.table_score[0]);
  fn("table_score1", s.table_score[1]);
  fn("table_epoch", s.table_epoch);
  fn("start_s", s.start_s);
  fn("phase_start_s", s.phase_start_s);
  fn("serve_due_s", s.serve_due_s);
  fn("serve_asked", serve_asked);
  fn("serve_asked_s", s.serve_asked_s);
  fn("serve_kind", kind);
  fn("serve_x_m", s.serve.x_m);
  fn("serve_y_m", s.serve.y_m);
  fn("serve_vx_mps", s.serve.vx_mps);
  fn("serve_vy_mps", s.serve.vy_mps);
  fn("serve_receiver", s.serve.receiver);
  fn("next_receiver", s.next_receiver);
  fn("next_wall", s.next_wall);
  fn("rest_since_s", s.rest_since_s);
  fn("serves", s.serves);
  fn("goals", s.goals);
  fn("stuck_reserves", s.stuck_reserves);
  fn("end_reason", end_reason);
  fn("winner", s.winner);
  fn("rng", s.rng);
  s.phase = static_cast<MatchPhase>(phase);
  s.end_reason = static_cast<EndReason>(end_reason);
  s.serve.kind = static_cast<Action::Kind>(kind);
  s.serve_asked = serve_asked != 0;
}

std::string format_value(double v) {
  return format_number(v);
}
template <class Int>
std::string format_value(Int v) {
  return std::to_string(v);
}

}  // namespace

std::string encode(const MatchSnapshot& snapshot) {
  MatchSnapshot s = snapshot;
  std::string out;
  for_each_field(s, [&](const char* key, const auto& v) {
    if (!out.empty()) out += ';';
    out += key;
    out += '=';
    out += format_value(v);
  });
  return out;
}

MatchSnapshot decode_match_snapshot(const std::string& text) {
  std::map<std::string, std::string> values;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find(';', pos);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(pos, end - pos);
    const size_t eq = item.find('=');
    if (eq == std::string::npos)
      throw std::invalid_argument("match snapshot: '" + item + "' is not key=value");
    values[item.substr(0, eq)] = item.substr(eq + 1);
    pos = end + 1;
  }
  MatchSnapshot s;
  for_each_field(s, [&](const char* key, auto& v) {
    const auto it = values.find(key);
    if (it == values.end())
      throw std::invalid_argument(std::string("match snapshot: ") + key + ": missing");
    const std::string& str = it->second;
    const auto res = std::from_chars(str.data(), str.data() + str.size(), v);
    if (res.ec != std::errc() || res.ptr != str.data() + str.size())
      throw std::invalid_argument(std::string("match snapshot: ") + key + ": cannot read '" + str +
                                  "'");
    values.erase(it);
  });
  if (!values.empty())
    throw std::invalid_argument("match snapshot: " + values.begin()->first + ": unknown key");
  return s;
}

bool operator==(const MatchSnapshot& a, const MatchSnapshot& b) {
  return encode(a) == encode(b);
}

// --- the state machine --------------------------------------------------------------------------

Match::Match(const MatchRules& rules) : rules_(rules) {
  validate(rules_);
  s_.rng = rules_.seed;
}

Match::Match(const MatchRules& rules, const MatchSnapshot& snapshot) : rules_(rules), s_(snapshot) {
  validate(rules_);
}

double Match::uniform(double lo, double hi) {
  const double unit = static_cast<double>(next_random(s_.rng) >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * unit;
}

void Match::enter(MatchPhase phase, double t_s) {
  s_.phase = phase;
  s_.phase_start_s = t_s;
}

void Match::emit(MatchEventType type, double t_s, int side) {
  events_.push_back({type, t_s, side, s_.score});
}

void Match::end(EndReason reason, double t_s) {
  s_.end_reason = reason;
  s_.winner = s_.score[0] == s_.score[1] ? -1 : (s_.score[0] > s_.score[1] ? 0 : 1);
  s_.serve_asked = false;
  enter(MatchPhase::Ended, t_s);
  emit(MatchEventType::End, t_s, s_.winner);
}

void Match::schedule_serve(double due_s, int receiver, double t_s, MatchPhase phase) {
  s_.next_receiver = receiver;
  s_.serve_due_s = due_s;
  s_.serve_asked = false;
  s_.rest_since_s = -1;
  enter(phase, t_s);
}

Action Match::draw_serve(const TableModel& model, int receiver) {
  const ServeRules& sr = rules_.serve;
  Action a;
  a.kind = Action::Kind::Serve;
  a.receiver = receiver;
  const int wall = s_.next_wall >= 0 ? 1 : -1;
  s_.next_wall = -wall;
  // On the receiver's half: home defends -x.
  a.x_m = -side_sign(receiver) * sr.x_offset_m;
  a.y_m = wall * (model.half_width_m - model.ball_radius_m);
  a.vy_mps = -wall * uniform(sr.min_speed_mps, sr.max_speed_mps);
  a.vx_mps = uniform(-sr.max_vx_mps, sr.max_vx_mps);
  return a;
}

Action Match::update(const TableModel& model, const TableState& state,
                     const std::vector<Event>& step_events) {
  events_.clear();
  const double t = state.time_s;
  if (s_.phase == MatchPhase::Ended) return {};

  if (s_.phase == MatchPhase::Waiting) {
    s_.start_s = t;
    const int receiver = static_cast<int>(next_random(s_.rng) & 1);
    s_.next_wall = (next_random(s_.rng) & 1) ? 1 : -1;
    schedule_serve(t + rules_.kickoff_delay_s, receiver, t, MatchPhase::Serving);
  }

  // A goal is whatever raised the table's score; a table whose score fell (a reset, a
  // simulator resumed from an older state) is followed without touching the match's count.
  int scorer = -1;
  for (int side = 0; side < kSides; ++side) {
    for (; state.score[side] > s_.table_score[side]; ++s_.table_score[side]) {
      ++s_.score[side];
      ++s_.goals;
      scorer = side;
      emit(MatchEventType::Goal, t, side);
    }
    s_.table_score[side] = state.score[side];
  }
  if (scorer >= 0) {
    if (rules_.first_to > 0 && std::max(s_.score[0], s_.score[1]) >= rules_.first_to) {
      end(EndReason::FirstTo, t);
      return {Action::Kind::RemoveBall};
    }
    const int receiver = rules_.serve.to == ServeTo::Conceded
                             ? 1 - scorer
                             : (s_.serves > 0 ? 1 - s_.serve.receiver : 1 - scorer);
    schedule_serve(t + rules_.goal_pause_s, receiver, t, MatchPhase::GoalPause);
  }

  if (rules_.time_limit_s > 0 && t - s_.start_s >= rules_.time_limit_s - kTimeTolerance_s) {
    end(EndReason::TimeLimit, t);
    return {Action::Kind::RemoveBall};
  }

  const BallState& ball = state.ball;
  Action act;
  switch (s_.phase) {
    case MatchPhase::InPlay: {
      bool stuck = false;
      for (const Event& e : step_events) stuck |= e.type == EventType::Stuck;
      const bool at_rest =
          std::hypot(ball.vx_mps, ball.vy_mps) < model.config.physics.rest_speed_mps;
      if (!ball.in_play) {
        // Taken out of play without a goal (a reset): serve again as after a goal.
        ++s_.stuck_reserves;
        emit(MatchEventType::StuckReserve, t, -1);
        schedule_serve(t + rules_.goal_pause_s, 1 - s_.serve.receiver, t, MatchPhase::GoalPause);
        break;
      }
      if (!at_rest)
        s_.rest_since_s = -1;
      else if (s_.rest_since_s < 0)
        s_.rest_since_s = t;
      const bool idle = rules_.idle_reserve_s > 0 && s_.rest_since_s >= 0 &&
                        t - s_.rest_since_s >= rules_.idle_reserve_s - kTimeTolerance_s;
      if (stuck || idle) {
        // The ball goes to the side on whose half it lay, as a dead ball does.
        const int receiver = ball.x_m < 0 ? 0 : 1;
        ++s_.stuck_reserves;
        emit(MatchEventType::StuckReserve, t, receiver);
        schedule_serve(t + rules_.stuck_reserve_s, receiver, t, MatchPhase::Serving);
      }
      break;
    }
    default:
      break;
  }

  if (s_.phase == MatchPhase::Serving || s_.phase == MatchPhase::GoalPause) {
    if (!s_.serve_asked) {
      if (t >= s_.serve_due_s - kTimeTolerance_s) {
        s_.serve = draw_serve(model, s_.next_receiver);
        s_.serve_asked = true;
        s_.serve_asked_s = t;
        ++s_.serves;
        enter(MatchPhase::Serving, t);
        emit(MatchEventType::Kickoff, t, s_.serve.receiver);
        act = s_.serve;
      }
    } else {
      // In play near where it was served (a stuck ball elsewhere is not the new one).
      const double since_s = t - s_.serve_asked_s;
      const double moved_m = std::hypot(ball.x_m - s_.serve.x_m, ball.y_m - s_.serve.y_m);
      if (ball.in_play && moved_m <= 0.05 + rules_.serve.max_speed_mps * since_s) {
        s_.serve_asked = false;
        s_.rest_since_s = -1;
        enter(MatchPhase::InPlay, t);
      } else if (since_s >= rules_.serve.retry_s - kTimeTolerance_s) {
        s_.serve_asked_s = t;
        act = s_.serve;
      }
    }
  }
  return act;
}

void apply(const Action& action, TableState& state) {
  switch (action.kind) {
    case Action::Kind::None:
      break;
    case Action::Kind::Serve:
      place_ball(state, action.x_m, action.y_m, action.vx_mps, action.vy_mps);
      break;
    case Action::Kind::RemoveBall:
      state.ball.in_play = false;
      state.ball.pinned_by = -1;
      state.ball.vx_mps = state.ball.vy_mps = 0;
      break;
  }
}

}  // namespace foos::sim2d

#include "foos/sim2d/table_state.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

namespace foos::sim2d {

TableState initial_state(const TableModel& /*model*/) {
  TableState s;
  for (auto& slots : s.pending.slots) slots.fill(LatencyQueue::kHoldCode);
  return s;
}

void place_ball(TableState& state, double x_m, double y_m, double vx_mps, double vy_mps) {
  BallState& b = state.ball;
  b.x_m = x_m;
  b.y_m = y_m;
  b.vx_mps = vx_mps;
  b.vy_mps = vy_mps;
  b.in_play = true;
  b.pinned_by = -1;
  b.pin_dy_m = 0;
  b.pin_press_s = 0;
  b.squeezed_by = -1;
  state.rest_time_s = 0;
  state.stuck_reported = false;
  state.touching_mask = 0;
}

void place_rod(const TableModel& model, TableState& state, int rod, double lateral_m,
               double angle_rad) {
  const double travel = model.rods[rod].travel_m;
  RodState& r = state.rods[rod];
  r.lateral = AxisState{std::clamp(lateral_m, -travel, travel), 0, 0, true};
  r.rotary = AxisState{angle_rad, 0, 0, true};
  state.pending.slots[2 * rod].fill(LatencyQueue::kHoldCode);
  state.pending.slots[2 * rod + 1].fill(LatencyQueue::kHoldCode);
}

double figure_y(const TableModel& model, const TableState& state, int figure) {
  const FigureModel& f = model.figures[figure];
  return state.rods[f.rod].lateral.position + f.y_on_rod_m;
}

double figure_angle(const TableModel& model, const TableState& state, int figure) {
  const FigureModel& f = model.figures[figure];
  return state.rods[f.rod].rotary.position + f.angle_offset_rad;
}

double figure_cut_x(const TableModel& model, const TableState& state, int figure) {
  const FigureModel& f = model.figures[figure];
  return model.rods[f.rod].x_m + f.x_offset_m +
         model.contact_depth_m * std::tan(figure_angle(model, state, figure));
}

bool figure_blocks(const TableModel& model, double angle_rad) {
  // cos(theta) >= (h - r) / L, for unwrapped angles too.
  return model.foot_length_m * std::cos(angle_rad) >= model.contact_depth_m;
}

// --- the state as text ----------------------------------------------------------------------

namespace {

// Every field of a TableState by name, in one table, so that encode and decode cannot disagree
// (a field added to the struct and not here fails the round-trip test).
template <class State, class Fn>
void for_each_field(State& s, Fn&& fn) {
  fn("time_s", s.time_s);
  fn("step_count", s.step_count);
  fn("ball.x_m", s.ball.x_m);
  fn("ball.y_m", s.ball.y_m);
  fn("ball.vx_mps", s.ball.vx_mps);
  fn("ball.vy_mps", s.ball.vy_mps);
  fn("ball.in_play", s.ball.in_play);
  fn("ball.pinned_by", s.ball.pinned_by);
  fn("ball.pin_dy_m", s.ball.pin_dy_m);
  fn("ball.pin_press_s", s.ball.pin_press_s);
  fn("ball.squeezed_by", s.ball.squeezed_by);
  for (int r = 0; r < kRods; ++r) {
    const std::string rod = "rod" + std::to_string(r) + ".";
    for (int a = 0; a < 2; ++a) {
      auto& axis = a == 0 ? s.rods[r].lateral : s.rods[r].rotary;
      const std::string p = rod + (a == 0 ? "lateral." : "rotary.");
      fn((p + "position").c_str(), axis.position);
      fn((p + "velocity").c_str(), axis.velocity);
      fn((p + "drive").c_str(), axis.drive);
      fn((p + "holding").c_str(), axis.holding);
    }
  }
  for (size_t q = 0; q < s.pending.slots.size(); ++q)
    fn(("pending" + std::to_string(q)).c_str(), s.pending.slots[q]);
  fn("pending.head", s.pending.head);
  fn("score0", s.score[0]);
  fn("score1", s.score[1]);
  fn("rest_time_s", s.rest_time_s);
  fn("stuck_reported", s.stuck_reported);
  fn("touching_mask", s.touching_mask);
  fn("contact_steps", s.contact_steps);
}

// Shortest text that reads back to the same bits.
template <class T>
void append(std::string& out, T v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}
void append(std::string& out, bool v) {
  out += v ? '1' : '0';
}
template <class T, size_t N>
void append(std::string& out, const std::array<T, N>& values) {
  for (size_t i = 0; i < N; ++i) {
    if (i) out += ',';
    append(out, values[i]);
  }
}

template <class T>
bool parse(std::string_view text, T& v) {
  const auto res = std::from_chars(text.data(), text.data() + text.size(), v);
  return res.ec == std::errc() && res.ptr == text.data() + text.size();
}
bool parse(std::string_view text, bool& v) {
  if (text != "0" && text != "1") return false;
  v = text == "1";
  return true;
}
template <class T, size_t N>
bool parse(std::string_view text, std::array<T, N>& values) {
  for (size_t i = 0; i < N; ++i) {
    const size_t comma = i + 1 < N ? text.find(',') : text.size();
    if (comma == std::string_view::npos || !parse(text.substr(0, comma), values[i])) return false;
    text.remove_prefix(std::min(text.size(), comma + 1));
  }
  return true;
}

}  // namespace

std::string encode(const TableState& state) {
  std::string out;
  for_each_field(state, [&](const char* key, const auto& v) {
    out += key;
    out += ' ';
    append(out, v);
    out += '\n';
  });
  return out;
}

TableState decode_table_state(std::string_view text) {
  std::map<std::string, std::string_view, std::less<>> values;
  for (size_t line = 1; !text.empty(); ++line) {
    const size_t end = std::min(text.find('\n'), text.size());
    const std::string_view item = text.substr(0, end);
    text.remove_prefix(std::min(text.size(), end + 1));
    const size_t space = item.find(' ');
    if (space == std::string_view::npos)
      throw std::invalid_argument("table state: line " + std::to_string(line) + ": '" +
                                  std::string(item.substr(0, 40)) + "' is not 'key value'");
    if (!values.emplace(std::string(item.substr(0, space)), item.substr(space + 1)).second)
      throw std::invalid_argument("table state: " + std::string(item.substr(0, space)) +
                                  ": given twice");
  }
  TableState s;
  for_each_field(s, [&](const char* key, auto& v) {
    const auto it = values.find(std::string_view(key));
    if (it == values.end())
      throw std::invalid_argument(std::string("table state: ") + key + ": missing");
    if (!parse(it->second, v))
      throw std::invalid_argument(std::string("table state: ") + key + ": cannot read '" +
                                  std::string(it->second.substr(0, 40)) + "'");
    values.erase(it);
  });
  if (!values.empty())
    throw std::invalid_argument("table state: " + values.begin()->first + ": unknown key");
  if (s.pending.head < 0 || s.pending.head >= kMaxLatencySteps)
    throw std::invalid_argument("table state: pending.head: must be in 0.." +
                                std::to_string(kMaxLatencySteps - 1) + ", got " +
                                std::to_string(s.pending.head));
  return s;
}

}  // namespace foos::sim2d

#include "foos/control/scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "foos/control/table_loop.h"

namespace foos::control {

using namespace foos::sim2d;

using config::all_of;
using config::format_number;
using config::in_range;
using config::Node;
using config::non_negative;
using config::NumberCheck;
using config::positive;

namespace {

// A command given for t_s acts from the physics step whose time is t_s; sums of step_s miss
// the exact value by rounding.
constexpr double kTimeTolerance_s = 1e-9;

// Box2D moves a body at most 2 units (b2_maxTranslation; 2 cm, physics_world.h) per step and
// silently slows a faster one.
constexpr double kBox2dMaxTranslation_m = 0.02;

constexpr EventType kEventTypes[] = {EventType::Touch,    EventType::Goal,  EventType::Pinned,
                                     EventType::Released, EventType::Stuck, EventType::Bumper};

struct RawValue {
  YAML::Node value;  // undefined when the key was absent
  Node rest;         // the map without the key
};

// The strict reader has no accessor for a list of strings or of pairs: take `key`'s raw value
// and go on with a copy of the map without it, so that finish() still checks every other key.
// Call it before reading anything else from `node`.
RawValue take_raw(const Node& node, const std::string& key) {
  YAML::Node copy = YAML::Clone(node.raw());
  YAML::Node value;
  const YAML::Node& view = copy;
  if (copy.IsMap() && view[key]) {
    value = YAML::Clone(view[key]);
    copy.remove(key);
  }
  return {value, Node(copy, node.path(), std::make_shared<const std::string>(node.file()))};
}

bool present(const YAML::Node& value) {
  return value.IsDefined() && !value.IsNull();
}

// control's reasons start with the field they refuse ("lateral: ..."): that field becomes the
// last part of the key path.
[[noreturn]] void refuse_command(const Node& command, const std::string& reason) {
  const size_t colon = reason.find(": ");
  if (colon == std::string::npos) command.fail_here(reason);
  command.fail(reason.substr(0, colon), reason.substr(colon + 2));
}

std::optional<std::string> video_problem(const VideoSettings& v, double step_s) {
  if (!(v.fps > 0 && v.fps <= 1000)) return "fps must be in (0, 1000], got " + format_number(v.fps);
  if (!(v.slowdown > 0)) return "slowdown must be > 0, got " + format_number(v.slowdown);
  // Frames are taken from physics steps, so no more than one per step.
  if (v.fps * v.slowdown * step_s > 1 + 1e-9)
    return "fps x slowdown must be <= " + format_number(1 / step_s) +
           " (one frame per physics step), got " + format_number(v.fps * v.slowdown);
  return std::nullopt;
}

TableConfig read_table(const Node& root) {
  const YAML::Node& raw = root.raw();
  if (!raw["table"] || !raw["table"].IsScalar()) return parse_table_config(root.child("table"));
  const std::filesystem::path named(root.string("table", ""));
  const std::filesystem::path dir(root.file_dir());
  const std::filesystem::path file = named.is_absolute() || dir.empty() ? named : dir / named;
  if (!std::filesystem::is_regular_file(file))
    root.fail("table",
              "no table file '" + file.string() + "' (a path is relative to the scenario file)");
  return load_table_config(file.string());
}

std::optional<BallStart> read_ball(const Node& root, const TableModel& m) {
  const bool given = root.has("ball");
  const Node b = root.child("ball");
  if (!given) {
    b.finish();
    return std::nullopt;
  }
  BallStart ball;
  const double x_max = m.half_length_m - m.ball_radius_m;
  const double y_max = m.half_width_m - m.ball_radius_m;
  ball.x_m = b.require_number("x_m", in_range(-x_max, x_max));
  ball.y_m = b.require_number("y_m", in_range(-y_max, y_max));
  ball.vx_mps = b.number("vx_mps", 0);
  ball.vy_mps = b.number("vy_mps", 0);
  const double max_speed = kBox2dMaxTranslation_m / m.step_s;
  if (std::hypot(ball.vx_mps, ball.vy_mps) >= max_speed)
    b.fail_here("speed must be < " + format_number(max_speed) +
                " m/s (2 cm per physics step, the most the physics engine moves a body), got " +
                format_number(std::hypot(ball.vx_mps, ball.vy_mps)));
  b.finish();
  return ball;
}

std::array<RodPlacement, kRods> read_rods(const Node& root, const TableModel& m) {
  const Node all = root.child("all_rods");
  const double angle_rad = all.number("angle_rad", 0);
  all.finish();
  std::array<RodPlacement, kRods> rods;
  for (RodPlacement& r : rods) r.angle_rad = angle_rad;
  std::array<bool, kRods> listed{};
  for (const Node& r : root.items("rods")) {
    const std::string id = r.require_string("id");
    const int rod = rod_index(id);
    if (rod < 0)
      r.fail("id", "'" + id + "' is not a rod id (home|away).(goalie|defense|midfield|attack)");
    if (listed[rod]) r.fail("id", "rod '" + id + "' is listed twice");
    listed[rod] = true;
    const double travel = m.rods[rod].travel_m;
    rods[rod].lateral_m = r.number("lateral_m", 0, in_range(-travel, travel));
    rods[rod].angle_rad = r.number("angle_rad", angle_rad);
    r.finish();
  }
  return rods;
}

// Steps as [start_s, u] pairs or {start_s, u} maps; end_s is required once there is a step.
control::AxisPrimitives read_primitives(const Node& node) {
  const auto [steps, p] = take_raw(node, "steps");
  control::AxisPrimitives a;
  if (present(steps)) {
    if (!steps.IsSequence()) p.fail("steps", "must be a list of [start_s, u] pairs");
    for (size_t i = 0; i < steps.size(); ++i) {
      const std::string key = "steps[" + std::to_string(i) + "]";
      YAML::Node entry = steps[i];
      if (entry.IsSequence()) {
        if (entry.size() != 2) p.fail(key, "must be a [start_s, u] pair");
        YAML::Node map(YAML::NodeType::Map);
        map["start_s"] = entry[0];
        map["u"] = entry[1];
        entry = map;
      } else if (!entry.IsMap()) {
        p.fail(key, "must be a [start_s, u] pair");
      }
      const Node step(entry, p.path() + "." + key, std::make_shared<const std::string>(p.file()));
      a.steps.push_back({step.require_number("start_s"), step.require_number("u")});
      step.finish();
    }
  }
  a.end_s = a.steps.empty() ? p.number("end_s", 0) : p.require_number("end_s");
  p.finish();
  return a;
}

ScenarioCommand read_command(const Node& c, double duration_s) {
  ScenarioCommand sc;
  sc.key = c.path();
  const NumberCheck within_run = [duration_s](double t) -> std::optional<std::string> {
    if (t <= duration_s) return std::nullopt;
    return "must be <= duration_s (" + format_number(duration_s) + ")";
  };
  sc.t_s = c.require_number("t_s", all_of({non_negative(), within_run}));
  const std::string id = c.require_string("rod");
  sc.rod = rod_index(id);
  if (sc.rod < 0)
    c.fail("rod", "'" + id + "' is not a rod id (home|away).(goalie|defense|midfield|attack)");
  if (!c.has("mode")) c.fail("mode", "is required: hold, power, discrete, target or primitives");
  const std::string mode =
      c.choice("mode", "", {"hold", "power", "discrete", "target", "primitives"});

  // A key the mode does not use is a mistake in the file, not something to ignore.
  const bool values = mode == "power" || mode == "discrete" || mode == "target";
  for (const char* key : {"lateral", "rotary"})
    if (!values && c.has(key)) c.fail(key, "not used in mode " + mode);
  for (const char* key : {"lateral_primitives", "rotary_primitives"})
    if (mode != "primitives" && c.has(key))
      c.fail(key, "only used in mode primitives, not " + mode);

  control::RodCommand& cmd = sc.command;
  if (mode == "hold") {
    cmd.mode = control::Mode::Hold;
  } else if (mode == "power" || mode == "discrete") {
    cmd.mode = mode == "power" ? control::Mode::Power : control::Mode::Discrete;
    cmd.lateral = c.number("lateral", 0);
    cmd.rotary = c.number("rotary", 0);
  } else if (mode == "target") {
    // No defaults: 0 is a position (centre, hanging down), not "leave it".
    cmd.mode = control::Mode::Target;
    cmd.lateral = c.require_number("lateral");
    cmd.rotary = c.require_number("rotary");
  } else {
    cmd.mode = control::Mode::Primitives;
    cmd.lateral_primitives = read_primitives(c.child("lateral_primitives"));
    cmd.rotary_primitives = read_primitives(c.child("rotary_primitives"));
  }
  c.finish();
  const control::CommandResult checked = control::validate_command(cmd);
  if (!checked.ok) refuse_command(c, checked.reason);
  return sc;
}

std::vector<EventType> read_stop_on(const Node& root, const YAML::Node& value) {
  std::vector<EventType> types;
  if (!present(value)) return types;
  std::string names;
  for (EventType t : kEventTypes) names += (names.empty() ? "" : ", ") + std::string(to_string(t));
  auto read_one = [&](const YAML::Node& v, const std::string& key) {
    if (v.IsScalar())
      for (EventType t : kEventTypes)
        if (v.Scalar() == to_string(t)) return types.push_back(t);
    root.fail(key, "must be an event type (" + names + ")" +
                       (v.IsScalar() ? ", got '" + v.Scalar() + "'" : ""));
  };
  if (value.IsSequence()) {
    for (size_t i = 0; i < value.size(); ++i)
      read_one(value[i], "stop_on[" + std::to_string(i) + "]");
  } else {
    read_one(value, "stop_on");
  }
  return types;
}

void append(std::string& row, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, ",%.6f", v);
  row += buf;
}

}  // namespace

Scenario parse_scenario(const Node& root_node) {
  const auto [stop_on, root] = take_raw(root_node, "stop_on");
  Scenario s;
  s.file = root.file();
  s.description = root.string("description", "");
  const TableConfig table = read_table(root);
  const int seed = root.integer("seed", 0, non_negative());
  s.model = build_model(table, static_cast<uint64_t>(seed));

  s.control = control::load_controller_config(root.child("control"));
  for (int rod = 0; rod < kRods; ++rod) {
    try {
      rod_controller_config(s.model, rod, s.control);
    } catch (const std::invalid_argument& e) {
      root.fail("control", e.what());
    }
  }

  s.ball = read_ball(root, s.model);
  s.rods = read_rods(root, s.model);
  s.duration_s = root.require_number("duration_s",
                                     all_of({positive(), config::at_most(kMaxScenarioDuration_s)}));

  for (const Node& c : root.items("commands")) {
    ScenarioCommand sc = read_command(c, s.duration_s);
    for (const ScenarioCommand& earlier : s.commands)
      if (earlier.rod == sc.rod && earlier.t_s == sc.t_s)
        c.fail("t_s", rod_id(sc.rod) + " already has a command at " + format_number(sc.t_s) +
                          " s (" + earlier.key + ")");
    s.commands.push_back(std::move(sc));
  }
  std::stable_sort(
      s.commands.begin(), s.commands.end(),
      [](const ScenarioCommand& a, const ScenarioCommand& b) { return a.t_s < b.t_s; });

  s.stop_on = read_stop_on(root, stop_on);

  const Node video = root.child("video");
  s.video.fps = video.number("fps", s.video.fps, in_range(1, 1000));
  s.video.slowdown = video.number("slowdown", s.video.slowdown, positive());
  if (auto problem = video_problem(s.video, s.model.step_s)) video.fail("slowdown", *problem);
  video.finish();

  root.finish();
  return s;
}

Scenario load_scenario(const std::string& file) {
  return parse_scenario(Node::load_file(file));
}

std::string csv_header() {
  std::string h = "t_s,ball_x_m,ball_y_m,ball_vx_mps,ball_vy_mps,in_play,pinned";
  for (int rod = 0; rod < kRods; ++rod)
    h += "," + rod_id(rod) + ".lateral_m," + rod_id(rod) + ".angle_rad";
  return h;
}

ScenarioResult run_scenario(const Scenario& sc, const ScenarioOutputs& out) {
  ScenarioResult r;
  r.model = sc.model;
  const TableModel& m = r.model;
  if (!(sc.duration_s > 0 && sc.duration_s <= kMaxScenarioDuration_s))
    throw std::invalid_argument("duration_s: must be in (0, 600], got " +
                                format_number(sc.duration_s));
  VideoSettings video = sc.video;
  if (out.video_slowdown) video.slowdown = *out.video_slowdown;
  if (auto problem = video_problem(video, m.step_s))
    throw std::invalid_argument("video: " + *problem);

  TableLoop loop(m, sc.control);

  TableState& s = r.final_state;
  s = initial_state(m);
  for (int rod = 0; rod < kRods; ++rod)
    place_rod(m, s, rod, sc.rods[rod].lateral_m, sc.rods[rod].angle_rad);
  if (sc.ball) place_ball(s, sc.ball->x_m, sc.ball->y_m, sc.ball->vx_mps, sc.ball->vy_mps);

  std::ofstream csv;
  if (!out.csv_path.empty()) {
    csv.open(out.csv_path);
    if (!csv) throw std::runtime_error(out.csv_path + ": cannot write the CSV file");
    csv << csv_header() << '\n';
  }
  std::optional<VideoRecorder> recorder;
  const double frame_interval_s = 1.0 / (video.fps * video.slowdown);
  uint64_t next_frame = 1;
  if (!out.video_path.empty()) {
    recorder.emplace(out.video_path, m, video.fps, out.render);
    recorder->add(s);
  }

  auto send = [&](const ScenarioCommand& c, double now_s) {
    const control::CommandResult res = loop.rod(c.rod).set_command(c.command, now_s);
    if (!res.ok) throw std::invalid_argument(c.key + "." + res.reason);
  };

  const auto steps = static_cast<uint64_t>(std::llround(sc.duration_s / m.step_s));
  std::array<const ScenarioCommand*, kRods> in_force{};
  size_t next_command = 0;
  std::vector<Event> step_events;
  std::string row;
  for (uint64_t k = 0; k < steps && !r.stop_event; ++k) {
    const double now_s = s.time_s;
    std::array<bool, kRods> sent{};
    while (next_command < sc.commands.size() &&
           sc.commands[next_command].t_s <= now_s + kTimeTolerance_s) {
      const ScenarioCommand& c = sc.commands[next_command++];
      send(c, now_s);
      in_force[c.rod] = &c;
      sent[c.rod] = true;
    }
    for (int rod = 0; rod < kRods; ++rod)
      if (in_force[rod] && !sent[rod] && in_force[rod]->command.mode != control::Mode::Primitives)
        send(*in_force[rod], now_s);

    step_events.clear();
    loop.step(m, s, &step_events);
    ++r.steps;
    r.events.insert(r.events.end(), step_events.begin(), step_events.end());

    if (csv.is_open()) {
      char head[32];
      std::snprintf(head, sizeof head, "%.6f", s.time_s);
      row = head;
      for (double v : {s.ball.x_m, s.ball.y_m, s.ball.vx_mps, s.ball.vy_mps}) append(row, v);
      row += s.ball.in_play ? ",1" : ",0";
      row += s.ball.pinned_by >= 0 ? ",1" : ",0";
      for (const RodState& rs : s.rods) {
        append(row, rs.lateral.position);
        append(row, rs.rotary.position);
      }
      row += '\n';
      csv << row;
    }
    if (recorder && s.time_s + kTimeTolerance_s >= next_frame * frame_interval_s) {
      recorder->add(s);
      ++next_frame;
    }
    if (out.on_step) out.on_step(s, step_events);
    for (const Event& e : step_events)
      if (std::find(sc.stop_on.begin(), sc.stop_on.end(), e.type) != sc.stop_on.end()) {
        r.stop_event = e;
        break;
      }
  }

  if (csv.is_open()) {
    csv.close();
    if (!csv) throw std::runtime_error(out.csv_path + ": writing the CSV file failed");
  }
  if (recorder) {
    recorder->close();
    r.video_frames = recorder->frames();
  }
  if (!out.png_path.empty()) write_png(m, s, out.png_path, out.render);
  return r;
}

std::string summary(const ScenarioResult& r) {
  const TableState& s = r.final_state;
  const BallState& b = s.ball;
  char buf[256];
  std::string line;
  std::snprintf(buf, sizeof buf, "end at %.3f s (%llu steps", s.time_s,
                static_cast<unsigned long long>(r.steps));
  line = buf;
  if (r.stop_event) line += std::string(", stopped on ") + to_string(r.stop_event->type);
  std::snprintf(buf, sizeof buf, "): score home %d - away %d, ", s.score[0], s.score[1]);
  line += buf;
  if (!b.in_play) {
    if (std::abs(b.x_m) > r.model.half_length_m)
      line += b.x_m > 0 ? "ball in the away goal" : "ball in the home goal";
    else
      line += "no ball in play";
    return line;
  }
  std::snprintf(buf, sizeof buf, "ball at (%.3f, %.3f) m, %.2f m/s", b.x_m, b.y_m,
                std::hypot(b.vx_mps, b.vy_mps));
  line += buf;
  if (b.pinned_by >= 0) {
    const FigureModel& f = r.model.figures[b.pinned_by];
    line += ", pinned by " + rod_id(f.rod) + " figure " + std::to_string(f.index_on_rod);
  }
  return line;
}

}  // namespace foos::control

// Scenario files: one situation on the table (a table, a ball, rod placements and timed rod
// commands played through the control library) run for a fixed time, with CSV, video and PNG
// outputs. Read by `foos scenario` and by tests; sim2d/README.md describes the file format.
// It lives in control/, above the simulator and the controllers it runs through TableLoop.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "foos/config/yaml_config.h"
#include "foos/control/controller_config.h"
#include "foos/control/rod_command.h"
#include "foos/sim2d/render.h"
#include "foos/sim2d/step.h"

namespace foos::control {

// The longest run a scenario may ask for: a scenario is a situation, not a match.
inline constexpr double kMaxScenarioDuration_s = 600.0;

// Where place_rod puts a rod before the first step (table frame).
struct RodPlacement {
  double lateral_m = 0;  // 0 = centred
  double angle_rad = 0;  // 0 = hanging down
};

struct BallStart {
  double x_m = 0, y_m = 0;  // table frame
  double vx_mps = 0, vy_mps = 0;
};

// One timed command of the file. It reaches the rod's controller at the first physics step at
// or after t_s and stays in force until the next command for that rod: the runner re-sends it
// every step, as an agent would, so the controller's watchdog never cuts it short. A
// primitives command is sent once, since re-sending would restart it; it ends at its end_s.
struct ScenarioCommand {
  double t_s = 0;      // simulated time, s
  int rod = -1;        // rod index (rod_index)
  RodCommand command;  // table frame, as control/rod_command.h defines it
  std::string key;     // where it came from ("commands[2]"), for messages
};

struct VideoSettings {
  double fps = 50.0;      // frames per second of the file
  double slowdown = 1.0;  // 4: one second of simulated time plays for four seconds
};

struct Scenario {
  std::string file;           // the scenario file, "" when built in code
  std::string description;    // one line from the file, for people
  sim2d::TableModel model{};  // table and seed, built at load
  // One controller per rod with these settings; run_scenario sets limits.travel_m per rod from
  // the model's rod travel.
  ControllerConfig control;
  std::optional<BallStart> ball;                // absent: no ball in play
  std::array<RodPlacement, sim2d::kRods> rods;  // every rod, listed or not
  std::vector<ScenarioCommand> commands;        // by t_s; equal times keep the file's order
  double duration_s = 0;                        // s, in (0, kMaxScenarioDuration_s]
  std::vector<sim2d::EventType> stop_on;  // the run ends after the step with the first of these
  VideoSettings video;
};

// Reads and checks a scenario file; every refusal is a config::ConfigError naming the file, the
// key path and the reason ("commands[2].lateral: discrete value must be 0 (hold) or a power level
// in [-1, +1] (got 2)"). Commands are checked with the control library's own validation, so a file
// that loads never has a command refused while it runs.
Scenario load_scenario(const std::string& file);
// The same from a parsed root map (Node::load_string for scenarios written in code); a table
// path in it is resolved against root.file_dir().
Scenario parse_scenario(const config::Node& root);

struct ScenarioOutputs {
  std::string csv_path;                  // one row per physics step; "" = none
  std::string video_path;                // MP4 (VideoRecorder); "" = none
  std::string png_path;                  // the final state; "" = none
  std::optional<double> video_slowdown;  // overrides the scenario's video.slowdown
  sim2d::RenderOptions render;
  // Sees the state after every step and that step's events (tests, live printing).
  std::function<void(const sim2d::TableState& state, const std::vector<sim2d::Event>& step_events)>
      on_step;
};

struct ScenarioResult {
  sim2d::TableModel model;  // what ran (VideoRecorder and write_png drew with it)
  sim2d::TableState final_state;
  std::vector<sim2d::Event> events;        // every event of the run, in order
  uint64_t steps = 0;                      // physics steps run
  std::optional<sim2d::Event> stop_event;  // the stop_on event that ended the run early, if any
  int video_frames = 0;                    // frames written to video_path
};

// Runs a scenario. Throws std::invalid_argument for a scenario built in code that a file would
// have been refused for (a command the controller refuses, a video setting out of range), and
// std::runtime_error naming the path when an output file cannot be written.
ScenarioResult run_scenario(const Scenario& scenario, const ScenarioOutputs& outputs = {});

// The CSV header: t_s, the ball, in_play, pinned, then <rod id>.lateral_m,<rod id>.angle_rad
// for every rod in index order.
std::string csv_header();
// One line on how the run ended: time, steps, score and where the ball is.
std::string summary(const ScenarioResult& result);

}  // namespace foos::control

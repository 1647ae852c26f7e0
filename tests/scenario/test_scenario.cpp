// Scenario files: every example in sim2d/scenarios runs and shows what it is named after, the
// outputs have the promised shape, and a malformed file is refused with its key path.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/videoio.hpp>

#include "foos/control/scenario.h"
#include "temp_file.h"

namespace foos::control {

using namespace foos::sim2d;
namespace {

std::string example(const std::string& name) {
  return std::string(FOOS_SCENARIO_DIR) + "/" + name;
}

std::string write_file(const std::string& name, const std::string& text) {
  return testing::write_temp_file(name, text);
}

// The message a scenario file is refused with, or "" when it loads.
std::string refusal(const std::string& text) {
  try {
    load_scenario(write_file("scenario.yaml", text));
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

int count(const ScenarioResult& r, EventType type) {
  return static_cast<int>(std::count_if(r.events.begin(), r.events.end(),
                                        [&](const Event& e) { return e.type == type; }));
}

const Event* first(const ScenarioResult& r, EventType type) {
  for (const Event& e : r.events)
    if (e.type == type) return &e;
  return nullptr;
}

TEST(ExampleScenarios, EveryFileLoadsAndRuns) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(FOOS_SCENARIO_DIR)) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const Scenario s = load_scenario(entry.path().string());
    const ScenarioResult r = run_scenario(s);
    EXPECT_GT(r.steps, 0u);
    ++files;
  }
  EXPECT_GE(files, 7);
}

TEST(ExampleScenarios, StraightShotScoresForHomeWithoutATouch) {
  const ScenarioResult r = run_scenario(load_scenario(example("straight_shot.yaml")));
  ASSERT_EQ(count(r, EventType::Goal), 1);
  EXPECT_EQ(first(r, EventType::Goal)->side, 0);
  EXPECT_EQ(count(r, EventType::Touch), 0);
  EXPECT_EQ(r.final_state.score[0], 1);
}

TEST(ExampleScenarios, StopOnGoalEndsTheRunAtTheGoal) {
  const Scenario s = load_scenario(example("straight_shot.yaml"));
  const ScenarioResult r = run_scenario(s);
  ASSERT_TRUE(r.stop_event.has_value());
  EXPECT_EQ(r.stop_event->type, EventType::Goal);
  // 0.6 m + r_ball at ~3 m/s: ~0.21 s of the 0.5 s asked for, to the step.
  EXPECT_EQ(r.steps, r.final_state.step_count);
  EXPECT_NEAR(r.final_state.time_s, r.stop_event->time_s, 1e-9);
  EXPECT_LT(r.steps, std::llround(s.duration_s / r.model.step_s));
}

TEST(ExampleScenarios, BlockSendsTheBallBackAtRestitutionTimesItsSpeed) {
  const Scenario s = load_scenario(example("block.yaml"));
  const ScenarioResult r = run_scenario(s);
  const Event* touch = first(r, EventType::Touch);
  ASSERT_NE(touch, nullptr);
  EXPECT_EQ(rod_id(touch->rod), "home.attack");
  // Coming in at 3 m/s less ~0.2 m of rolling loss, back at 0.5 x that, within 5 %.
  const double in_mps = std::sqrt(9.0 - 2 * 0.15 * (0.45 - 0.225));
  EXPECT_NEAR(touch->value, 0.5 * in_mps, 0.05 * 0.5 * in_mps);
  EXPECT_GT(r.final_state.ball.vx_mps, 0.0);
}

TEST(ExampleScenarios, RollUnderPassesTheRaisedRodWithoutATouch) {
  const ScenarioResult r = run_scenario(load_scenario(example("roll_under.yaml")));
  EXPECT_EQ(count(r, EventType::Touch), 0);
  // Well past home.attack (x = 0.225) and its reach (~0.06 m).
  EXPECT_GT(r.final_state.ball.x_m, 0.225 + 0.1);
  EXPECT_NEAR(r.final_state.ball.y_m, 0.0, 1e-9);
}

TEST(ExampleScenarios, LockPinsTheBallDragsItSidewaysAndReleasesIt) {
  const Scenario s = load_scenario(example("lock.yaml"));
  const int attack = rod_index("home.attack");
  double ball_y_pinned = NAN, rod_y_pinned = NAN, ball_y_released = NAN, rod_y_released = NAN;
  ScenarioOutputs out;
  out.on_step = [&](const TableState& state, const std::vector<Event>& events) {
    for (const Event& e : events) {
      if (e.type == EventType::Pinned)
        ball_y_pinned = state.ball.y_m, rod_y_pinned = state.rods[attack].lateral.position;
      if (e.type == EventType::Released)
        ball_y_released = state.ball.y_m, rod_y_released = state.rods[attack].lateral.position;
    }
  };
  const ScenarioResult r = run_scenario(s, out);
  ASSERT_EQ(count(r, EventType::Pinned), 1);
  ASSERT_EQ(count(r, EventType::Released), 1);
  EXPECT_LT(first(r, EventType::Pinned)->time_s, first(r, EventType::Released)->time_s);
  EXPECT_EQ(rod_id(first(r, EventType::Pinned)->rod), "home.attack");
  EXPECT_EQ(first(r, EventType::Released)->value, 0.0);  // lifted, not slipped
  // Dragged at least 20 mm, and by what the rod moved to within 1 mm.
  EXPECT_GE(ball_y_released - ball_y_pinned, 0.020);
  EXPECT_NEAR(ball_y_released - ball_y_pinned, rod_y_released - rod_y_pinned, 0.001);
  EXPECT_LT(r.final_state.ball.pinned_by, 0);
}

TEST(ExampleScenarios, KickAtFullSpeedSendsTheBallAtAbout7mpsIntoTheAwayGoal) {
  const ScenarioResult r = run_scenario(load_scenario(example("kick.yaml")));
  const Event* touch = first(r, EventType::Touch);
  ASSERT_NE(touch, nullptr);
  // (1 + e) * (h - r) * omega = 1.5 * 0.0605 m * 80 rad/s = 7.26 m/s, within 10 %.
  EXPECT_NEAR(touch->value, 7.26, 0.726);
  ASSERT_EQ(count(r, EventType::Goal), 1);
  EXPECT_EQ(first(r, EventType::Goal)->side, 0);
}

TEST(ExampleScenarios, PrimitivesSlideToTheBallsLaneAndKickIt) {
  const ScenarioResult r = run_scenario(load_scenario(example("primitives.yaml")));
  const Event* touch = first(r, EventType::Touch);
  ASSERT_NE(touch, nullptr);
  EXPECT_EQ(rod_id(touch->rod), "home.attack");
  EXPECT_NEAR(touch->value, 7.26, 0.726);  // a full-speed kick, within 10 %
  EXPECT_EQ(count(r, EventType::Goal), 1);
  // The slide ended where the ball's lane is (y = 0.06) within the foot's half width.
  EXPECT_NEAR(r.final_state.rods[rod_index("home.attack")].lateral.position, 0.06, 0.011);
}

TEST(ExampleScenarios, TargetMovesTheGoalieInTimeToBlock) {
  const ScenarioResult r = run_scenario(load_scenario(example("target.yaml")));
  const Event* touch = first(r, EventType::Touch);
  ASSERT_NE(touch, nullptr);
  EXPECT_EQ(rod_id(touch->rod), "home.goalie");
  EXPECT_EQ(count(r, EventType::Goal), 0);
  // Target 0.5 of 0.12 m travel, within 1 mm.
  EXPECT_NEAR(r.final_state.rods[rod_index("home.goalie")].lateral.position, 0.06, 0.001);
}

TEST(ScenarioRun, APowerCommandStaysInForceLongerThanTheWatchdog) {
  // 0.35 m/s for 0.25 s is 87 mm; the 0.1 s watchdog alone would stop the rod after ~35 mm.
  const Scenario s = parse_scenario(config::Node::load_string(R"(
commands: [{t_s: 0, rod: home.goalie, mode: power, lateral: 0.1}]
duration_s: 0.25
)",
                                                              "inline.yaml"));
  const ScenarioResult r = run_scenario(s);
  EXPECT_GT(r.final_state.rods[rod_index("home.goalie")].lateral.position, 0.07);
}

TEST(ScenarioRun, CsvHasOneRowPerStepAndAColumnPerValue) {
  const std::string csv = ::testing::TempDir() + "straight_shot.csv";
  ScenarioOutputs out;
  out.csv_path = csv;
  const ScenarioResult r = run_scenario(load_scenario(example("straight_shot.yaml")), out);
  std::ifstream in(csv);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, csv_header());
  const auto columns = [](const std::string& l) { return std::count(l.begin(), l.end(), ',') + 1; };
  EXPECT_EQ(columns(line), 7 + 2 * kRods);
  EXPECT_NE(line.find("home.attack.lateral_m,home.attack.angle_rad"), std::string::npos);
  uint64_t rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    ASSERT_EQ(columns(line), 7 + 2 * kRods) << "row " << rows;
  }
  EXPECT_EQ(rows, r.steps);
}

TEST(ScenarioRun, VideoAndPngAreWritten) {
  const std::string video = ::testing::TempDir() + "kick.mp4";
  const std::string png = ::testing::TempDir() + "kick.png";
  std::filesystem::remove(video);
  std::filesystem::remove(png);
  ScenarioOutputs out;
  out.video_path = video;
  out.png_path = png;
  out.video_slowdown = 1;             // the file asks for slow motion
  out.render.pixels_per_metre = 200;  // small frames: the test is about the file, not the look
  const ScenarioResult r = run_scenario(load_scenario(example("kick.yaml")), out);
  // 50 fps of simulated time over ~0.09 s: the first frame and one per 20 ms.
  EXPECT_EQ(r.video_frames, 1 + static_cast<int>(r.final_state.time_s / 0.02 + 1e-9));
  cv::VideoCapture capture(video);
  ASSERT_TRUE(capture.isOpened());
  EXPECT_GT(capture.get(cv::CAP_PROP_FRAME_COUNT), 0);
  EXPECT_GT(std::filesystem::file_size(png), 0u);
}

TEST(ScenarioRun, SlowdownTakesFramesMoreOften) {
  const std::string video = ::testing::TempDir() + "kick_slow.mp4";
  ScenarioOutputs out;
  out.video_path = video;
  out.video_slowdown = 4;
  out.render.pixels_per_metre = 200;
  const ScenarioResult r = run_scenario(load_scenario(example("kick.yaml")), out);
  EXPECT_EQ(r.video_frames, 1 + static_cast<int>(r.final_state.time_s / 0.005 + 1e-9));
}

TEST(ScenarioRun, CommandRefusedByTheControllerThrowsNamingIt) {
  Scenario s = parse_scenario(config::Node::load_string("duration_s: 0.1\n", "inline.yaml"));
  ScenarioCommand c;
  c.rod = 0;
  c.key = "commands[0]";
  c.command.mode = control::Mode::Discrete;
  c.command.lateral = 2;
  s.commands.push_back(c);
  try {
    run_scenario(s);
    FAIL() << "not refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("commands[0].lateral: discrete value"), std::string::npos);
  }
}

TEST(ScenarioFile, TablePathIsRelativeToTheScenarioFile) {
  write_file("small_ball_table.yaml", "table:\n  ball: {diameter_m: 0.034}\n");
  const Scenario s = load_scenario(
      write_file("with_table.yaml", "table: small_ball_table.yaml\nseed: 7\nduration_s: 0.1\n"));
  EXPECT_DOUBLE_EQ(s.model.ball_radius_m, 0.017);
  EXPECT_EQ(s.model.seed, 7u);
}

TEST(ScenarioFile, InlineTableAndPlacements) {
  const Scenario s = parse_scenario(config::Node::load_string(R"(
table: {ball: {mass_kg: 0.025}}
all_rods: {angle_rad: 1.5}
rods: [{id: away.goalie, lateral_m: -0.05}]
ball: {x_m: 0.1, y_m: -0.2, vx_mps: 1}
duration_s: 1
stop_on: goal
)",
                                                              "inline.yaml"));
  EXPECT_DOUBLE_EQ(s.model.ball_mass_kg, 0.025);
  const int goalie = rod_index("away.goalie");
  EXPECT_EQ(s.rods[goalie].lateral_m, -0.05);
  EXPECT_EQ(s.rods[goalie].angle_rad, 1.5);
  EXPECT_EQ(s.rods[0].angle_rad, 1.5);
  ASSERT_TRUE(s.ball.has_value());
  EXPECT_EQ(s.ball->vx_mps, 1.0);
  EXPECT_EQ(s.stop_on, std::vector<EventType>{EventType::Goal});
}

TEST(ScenarioFile, CommandsAreSortedByTime) {
  const Scenario s = parse_scenario(config::Node::load_string(R"(
commands:
  - {t_s: 0.5, rod: home.attack, mode: hold}
  - {t_s: 0.1, rod: home.attack, mode: power, rotary: 1}
duration_s: 1
)",
                                                              "inline.yaml"));
  ASSERT_EQ(s.commands.size(), 2u);
  EXPECT_EQ(s.commands[0].key, "commands[1]");
  EXPECT_EQ(s.commands[1].key, "commands[0]");
}

// Each refusal names the file and the key path; the tolerance is the exact text.
TEST(ScenarioFile, UnknownKeyIsRefusedWithASuggestion) {
  EXPECT_NE(refusal("duraton_s: 1\nduration_s: 1\n")
                .find("scenario.yaml: duraton_s: unknown key (did you mean 'duration_s'?)"),
            std::string::npos);
  EXPECT_NE(refusal("duration_s: 1\nball: {x_m: 0, y_m: 0, vx_mp: 1}\n")
                .find("ball.vx_mp: unknown key (did you mean 'vx_mps'?)"),
            std::string::npos);
  EXPECT_NE(refusal("duration_s: 1\ncommands: [{t_s: 0, rod: home.goalie, mode: hold, "
                    "rotory: 1}]\n")
                .find("commands[0].rotory: unknown key"),
            std::string::npos);
}

TEST(ScenarioFile, WrongTypeIsRefused) {
  EXPECT_NE(refusal("duration_s: 1\nball: {x_m: left, y_m: 0}\n")
                .find("ball.x_m: must be a number, got 'left'"),
            std::string::npos);
  EXPECT_NE(refusal("duration_s: 1\nrods: {id: home.goalie}\n").find("rods: must be a list"),
            std::string::npos);
  EXPECT_NE(
      refusal("duration_s: 1\nstop_on: [goal, gaol]\n").find("stop_on[1]: must be an event type"),
      std::string::npos);
  EXPECT_NE(refusal("duration_s: 1\ncommands: [{t_s: 0, rod: home.goalie, mode: primitives, "
                    "rotary_primitives: {steps: [[0, 1, 2]], end_s: 1}}]\n")
                .find("commands[0].rotary_primitives.steps[0]: must be a [start_s, u] pair"),
            std::string::npos);
}

TEST(ScenarioFile, NanIsRefused) {
  EXPECT_NE(refusal("duration_s: 1\nball: {x_m: .nan, y_m: 0}\n")
                .find("ball.x_m: must be a finite number"),
            std::string::npos);
}

TEST(ScenarioFile, CommandTheControllerWouldRefuseIsRefusedAtLoad) {
  EXPECT_NE(refusal(R"(
commands:
  - {t_s: 0, rod: home.attack, mode: power, rotary: 0.5}
  - {t_s: 0, rod: home.goalie, mode: hold}
  - {t_s: 0.1, rod: home.attack, mode: discrete, lateral: 2}
duration_s: 1
)")
                .find("commands[2].lateral: discrete value must be 0 (hold) or a power level in "
                      "[-1, +1] (got 2)"),
            std::string::npos);
  EXPECT_NE(refusal("duration_s: 1\ncommands: [{t_s: 0, rod: home.goalie, mode: primitives, "
                    "lateral_primitives: {steps: [[0, 0.5], [0.1, 1.5]], end_s: 0.2}}]\n")
                .find("commands[0].lateral_primitives.steps[1].u: must be in [-1, 1]"),
            std::string::npos);
  EXPECT_NE(refusal("duration_s: 1\ncommands: [{t_s: 0, rod: home.goalie, mode: power, "
                    "lateral_primitives: {}}]\n")
                .find("commands[0].lateral_primitives: only used in mode primitives"),
            std::string::npos);
  EXPECT_NE(refusal("duration_s: 1\ncommands: [{t_s: 2, rod: home.goalie, mode: hold}]\n")
                .find("commands[0].t_s: must be <= duration_s (1)"),
            std::string::npos);
  EXPECT_NE(refusal("duration_s: 1\ncommands: [{t_s: 0, rod: home.goalie, mode: hold}, "
                    "{t_s: 0, rod: home.goalie, mode: hold}]\n")
                .find("commands[1].t_s: home.goalie already has a command at 0 s (commands[0])"),
            std::string::npos);
}

TEST(ScenarioFile, UnknownRodIdIsRefused) {
  EXPECT_NE(refusal("duration_s: 1\ncommands: [{t_s: 0, rod: home.striker, mode: hold}]\n")
                .find("commands[0].rod: 'home.striker' is not a rod id"),
            std::string::npos);
  EXPECT_NE(refusal("duration_s: 1\nrods: [{id: away.keeper}]\n")
                .find("rods[0].id: 'away.keeper' is not a rod id"),
            std::string::npos);
}

TEST(ScenarioFile, DurationIsRequiredAndBounded) {
  EXPECT_NE(refusal("ball: {x_m: 0, y_m: 0}\n").find("scenario.yaml: duration_s: is required"),
            std::string::npos);
  EXPECT_NE(refusal("duration_s: 0\n").find("duration_s: must be > 0"), std::string::npos);
  EXPECT_NE(refusal("duration_s: 601\n").find("duration_s: must be <= 600"), std::string::npos);
}

TEST(ScenarioFile, OutOfRangePlacementsAndOutputsAreRefused) {
  EXPECT_NE(refusal("duration_s: 1\nball: {x_m: 0.7, y_m: 0}\n").find("ball.x_m: must be in"),
            std::string::npos);
  EXPECT_NE(refusal("duration_s: 1\nrods: [{id: home.attack, lateral_m: 0.2}]\n")
                .find("rods[0].lateral_m: must be in [-0.118, 0.118], got 0.2"),
            std::string::npos);
  EXPECT_NE(refusal("duration_s: 1\nvideo: {fps: 50, slowdown: 40}\n")
                .find("video.slowdown: fps x slowdown must be <= 1000"),
            std::string::npos);
  EXPECT_NE(refusal("duration_s: 1\ntable: missing_table.yaml\n").find("table: no table file"),
            std::string::npos);
  EXPECT_NE(refusal("duration_s: 1\ncontrol: {watchdog: 1}\n")
                .find("control.watchdog: unknown key (did you mean 'watchdog_s'?)"),
            std::string::npos);
}

}  // namespace
}  // namespace foos::control

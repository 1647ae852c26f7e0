// `foos demo record` and `foos teleop`: a demonstration built from rod samples (trimmed to the
// motion, normalised to start at zero), recorded from a simulated table's rod_feedback while a
// command moves the rod (real foos-sim and foos-control processes), the teleop's key and gamepad
// mapping to rod commands, and the teleop refusing to start without a display.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <thread>

#include "child_process.h"
#include "demo_command.h"
#include "foos/bus/bus.h"
#include "foos/service/convert.h"
#include "foos/starkick/files.h"
#include "teleop_command.h"

namespace foos {
namespace {

using namespace std::chrono_literals;
using cli::RodSample;
using testing::bin;
using testing::ChildProcess;
using testing::eventually;

// Rest at (10 mm, 0.5 rad) for 0.5 s, a 60 mm slide and a 2 rad turn over 0.3 s, rest 0.5 s.
std::vector<RodSample> slide_and_turn() {
  std::vector<RodSample> s;
  for (int i = 0; i <= 260; ++i) {
    const double t = 10.0 + i * 0.005;  // a table clock that did not start at zero
    const double u = std::clamp((t - 10.5) / 0.3, 0.0, 1.0);
    s.push_back({t, 0.010 + 0.060 * u, 0.5 + 2.0 * u * u});
  }
  return s;
}

TEST(DemoFromSamples, TrimsToTheMotionAndStartsAtZero) {
  const starkick::Demonstration d =
      cli::demonstration_from_samples(slide_and_turn(), "home.attack", "a test");
  EXPECT_EQ(d.rod, "home.attack");
  EXPECT_EQ(d.description, "a test");
  ASSERT_GT(d.t_s.size(), 50u);
  EXPECT_EQ(d.t_s.front(), 0.0);
  EXPECT_EQ(d.lateral_m.front(), 0.0);
  EXPECT_EQ(d.angle_rad.front(), 0.0);
  // The 0.3 s of motion and at most the margins and a sample either side.
  EXPECT_GT(d.t_s.back(), 0.29);
  EXPECT_LT(d.t_s.back(), 0.36);
  EXPECT_NEAR(d.lateral_m.back(), 0.060, 1e-9);
  EXPECT_NEAR(d.angle_rad.back(), 2.0, 1e-9);
  EXPECT_EQ(starkick::check_demonstration(d), "");
  // The rest before the motion is at most the margin.
  size_t still = 0;
  while (still < d.t_s.size() && d.lateral_m[still] == 0 && d.angle_rad[still] == 0) ++still;
  EXPECT_LE(d.t_s[still], 0.02 + 0.005 + 1e-9);
}

TEST(DemoFromSamples, SkipsRepeatedTimesAndRefusesNoMotion) {
  std::vector<RodSample> s = slide_and_turn();
  const size_t n = s.size();
  std::vector<RodSample> doubled;
  for (const RodSample& x : s) doubled.push_back(x), doubled.push_back(x);
  EXPECT_EQ(cli::demonstration_from_samples(doubled, "home.attack", "").t_s,
            cli::demonstration_from_samples(s, "home.attack", "").t_s);
  std::vector<RodSample> still(n, {0, 0.01, 0.5});
  for (size_t i = 0; i < n; ++i) still[i].t_s = i * 0.005;
  EXPECT_THROW(cli::demonstration_from_samples(still, "home.attack", ""), std::invalid_argument);
  EXPECT_THROW(cli::demonstration_from_samples({{0, 0, 0}}, "home.attack", ""),
               std::invalid_argument);
  EXPECT_THROW(cli::demonstration_from_samples({}, "home.attack", ""), std::invalid_argument);
}

TEST(DemoFromSamples, RodIds) {
  EXPECT_EQ(cli::demo_rod_id("home", "attack"), "home.attack");
  EXPECT_EQ(cli::demo_rod_id("away", "goalie"), "away.goalie");
  EXPECT_THROW(cli::demo_rod_id("left", "attack"), std::invalid_argument);
  EXPECT_THROW(cli::demo_rod_id("home", "striker"), std::invalid_argument);
}

TEST(Teleop, KeysDriveTheirAxisForAWhileThenHold) {
  cli::Teleop t({0.3, 0.15, 0.1});
  EXPECT_EQ(t.command(0).mode, control::Mode::Hold);
  EXPECT_EQ(t.press(-1, 0), cli::TeleopKey::None);
  EXPECT_EQ(t.press('d', 1.0), cli::TeleopKey::Moved);
  control::RodCommand c = t.command(1.1);
  EXPECT_EQ(c.mode, control::Mode::Power);
  EXPECT_DOUBLE_EQ(c.lateral, 0.3);
  EXPECT_DOUBLE_EQ(c.rotary, 0.0);
  EXPECT_EQ(control::validate_command(c).ok, true);
  EXPECT_EQ(t.command(1.2).mode, control::Mode::Hold);  // the press's 0.15 s are over
  // GTK's arrow codes and Qt's, and WASD in either case, drive the same axes.
  for (int left : std::initializer_list<int>{0xFF51, 0x1000012, 'a', 'A'}) {
    t.press(left, 2.0);
    EXPECT_DOUBLE_EQ(t.command(2.0).lateral, -0.3) << left;
  }
  for (int up : std::initializer_list<int>{0xFF52, 0x1000013, 'w', 'W'}) {
    t.press(up, 3.0);
    EXPECT_DOUBLE_EQ(t.command(3.0).rotary, 0.3) << up;
  }
  for (int down : std::initializer_list<int>{0xFF54, 0x1000015, 's'}) {
    t.press(down, 4.0);
    EXPECT_DOUBLE_EQ(t.command(4.0).rotary, -0.3) << down;
  }
  t.press(0xFF53, 4.0);  // right, while the turn goes on: both axes
  c = t.command(4.05);
  EXPECT_DOUBLE_EQ(c.lateral, 0.3);
  EXPECT_DOUBLE_EQ(c.rotary, -0.3);
  EXPECT_EQ(t.press(' ', 4.06), cli::TeleopKey::Stopped);
  EXPECT_EQ(t.command(4.07).mode, control::Mode::Hold);
  EXPECT_EQ(t.press('7', 5.0), cli::TeleopKey::PowerSet);
  EXPECT_DOUBLE_EQ(t.power(), 0.7);
  t.press('d', 5.0);
  EXPECT_DOUBLE_EQ(t.command(5.0).lateral, 0.7);
  EXPECT_EQ(t.press('x', 5.0), cli::TeleopKey::Unknown);
  EXPECT_EQ(t.press('q', 5.0), cli::TeleopKey::Quit);
  EXPECT_EQ(t.press(27, 5.0), cli::TeleopKey::Quit);
}

TEST(Teleop, GamepadAxesDriveUntilTheyChange) {
  EXPECT_DOUBLE_EQ(cli::joystick_axis(0, 0.1), 0.0);
  EXPECT_DOUBLE_EQ(cli::joystick_axis(32767, 0.1), 1.0);
  EXPECT_DOUBLE_EQ(cli::joystick_axis(-32767, 0.1), -1.0);
  EXPECT_DOUBLE_EQ(cli::joystick_axis(-32768, 0.1), -1.0);
  EXPECT_DOUBLE_EQ(cli::joystick_axis(3000, 0.1), 0.0);  // within the deadzone
  EXPECT_NEAR(cli::joystick_axis(static_cast<int16_t>(32767 * 0.55), 0.1), 0.5, 1e-4);
  cli::Teleop t;
  t.set_gamepad(0.5, -0.25);
  for (double now : {0.0, 10.0}) {
    const control::RodCommand c = t.command(now);
    EXPECT_EQ(c.mode, control::Mode::Power);
    EXPECT_DOUBLE_EQ(c.lateral, 0.5);
    EXPECT_DOUBLE_EQ(c.rotary, -0.25);
  }
  t.press('d', 11.0);  // a key wins over the pad on its axis while it drives
  EXPECT_DOUBLE_EQ(t.command(11.0).lateral, 0.3);
  EXPECT_DOUBLE_EQ(t.command(11.0).rotary, -0.25);
  t.set_gamepad(0, 0);
  EXPECT_EQ(t.command(12.0).mode, control::Mode::Hold);
}

TEST(Teleop, WithoutADisplayItSaysSoAndEnds) {
  const std::string dir = testing::fresh_test_folder("foos-teleop");
  unsetenv("DISPLAY");
  unsetenv("WAYLAND_DISPLAY");
  EXPECT_EQ(cli::no_display_reason(), "no display: set DISPLAY or use foos demo record");
  ChildProcess teleop({bin("foos"), "teleop", "--table-id", "tt", "--rod", "attack"},
                      dir + "/teleop.log");
  EXPECT_EQ(teleop.wait(20s), 1) << teleop.output();
  EXPECT_NE(teleop.output().find("no display: set DISPLAY or use foos demo record"),
            std::string::npos)
      << teleop.output();
  setenv("DISPLAY", ":99", 1);
  EXPECT_EQ(cli::no_display_reason(), "");
  unsetenv("DISPLAY");
}

// A simulated table (realtime clock) whose home.attack a command slides and turns while
// `foos demo record` records its rod_feedback. The 8 s window leaves room for a slow start of
// the simulator on a loaded machine (3 s was too short in CI: nothing arrived in time).
TEST(DemoRecord, RecordsTheRodFromRodFeedbackWhileACommandMovesIt) {
  const std::string dir = testing::fresh_test_folder("foos-demo");
  auto log = [&](const std::string& n) { return dir + "/" + n + ".log"; };
  ChildProcess sim({bin("foos-sim"), "--table-id", "td", "--clock", "realtime"}, log("sim"));
  ChildProcess control({bin("foos-control"), "--table-id", "td", "--side", "home"}, log("control"));
  const std::string out = dir + "/demo.pb";
  ChildProcess record({bin("foos"), "demo", "record", out, "--table-id", "td", "--side", "home",
                       "--rod", "attack", "--seconds", "60", "--description", "test slide"},
                      log("record"));
  bus::Participant p("test");
  bus::Writer<msg::RodCommands, msg::RodCommandsPubSubType> commands(p, bus::rod_command_topic(0));
  // The home attack's lateral position as the table reports it.
  std::mutex mutex;
  double lateral_m = std::nan("");
  bus::Reader<msg::TableState, msg::TableStatePubSubType> states(
      p, bus::kTableStateTopic, [&](msg::TableState&& s) {
        std::lock_guard l(mutex);
        if (s.table_id() == "td") lateral_m = s.rods()[3].lateral().position();
      });
  auto lateral = [&] {
    std::lock_guard l(mutex);
    return lateral_m;
  };
  ASSERT_TRUE(commands.wait_for_readers(1, 10s));
  // The recorder receives the rod at rest first (its discovery of the simulator took over 3 s
  // at times: it then recorded only the motion's end, "the rod never moved"), and the control
  // and the simulator have matched (commands before that moved nothing on a loaded machine).
  ASSERT_TRUE(eventually(
      [&] { return record.output().find("receiving rod_feedback of td") != std::string::npos; },
      20s))
      << record.output();
  std::this_thread::sleep_for(1s);
  const double rest_m = lateral();
  ASSERT_TRUE(std::isfinite(rest_m)) << "no table_state from the simulator";
  // As teleop drives it: power on both axes, sent every 20 ms for 0.15 s, then hold.
  control::RodCommand c;
  c.mode = control::Mode::Power;
  c.lateral = 0.1;
  c.rotary = 0.2;
  msg::RodCommands m;
  m.table_id("td");
  m.agent_id("test");
  m.rods().push_back(service::encode(3, c));
  for (int i = 0; i < 8; ++i) {
    commands.write(m);
    std::this_thread::sleep_for(20ms);
  }
  m.rods()[0] = service::encode(3, control::RodCommand{});
  commands.write(m);
  // The table shows the slide; then the recording is ended as a user ends it, with Ctrl-C.
  EXPECT_TRUE(eventually([&] { return std::abs(lateral() - rest_m) > 0.02; }, 5s))
      << "the table's rod stayed at " << lateral() << " m";
  std::this_thread::sleep_for(500ms);
  record.kill(SIGINT);
  EXPECT_EQ(record.wait(20s), 0) << record.output();
  sim.kill(SIGINT);
  control.kill(SIGINT);
  EXPECT_EQ(sim.wait(), 0);
  EXPECT_EQ(control.wait(), 0);
  EXPECT_NE(record.output().find(out + ":"), std::string::npos) << record.output();
  const starkick::Demonstration d = starkick::load_demonstration(out);
  EXPECT_EQ(d.rod, "home.attack");
  EXPECT_EQ(d.description, "test slide");
  ASSERT_GT(d.t_s.size(), 5u);
  EXPECT_EQ(d.t_s.front(), 0.0);
  EXPECT_EQ(d.lateral_m.front(), 0.0);
  EXPECT_EQ(d.angle_rad.front(), 0.0);
  // 0.16 s of motion (and the stop), not the 3 s recorded: trimmed.
  EXPECT_LT(d.t_s.back(), 0.6);
  // 0.1 of 3.5 m/s and 0.2 of 80 rad/s for 0.16 s, less the drives' acceleration.
  EXPECT_GT(d.lateral_m.back(), 0.02);
  EXPECT_GT(d.angle_rad.back(), 0.5);
}

TEST(DemoRecord, NothingArrivesNothingIsWritten) {
  const std::string dir = testing::fresh_test_folder("foos-demo");
  const std::string out = dir + "/none.pb";
  ChildProcess record(
      {bin("foos"), "demo", "record", out, "--table-id", "nobody", "--seconds", "0.5"},
      dir + "/record.log");
  EXPECT_EQ(record.wait(20s), 1) << record.output();
  EXPECT_NE(record.output().find("no rod_feedback"), std::string::npos) << record.output();
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace foos

// Topic <-> domain conversions without processes: a player's view straight from a table_state
// sample equals the in-process view of the same state, on both sides; motor commands survive
// the topic and bad powers are refused naming the value.
#include <gtest/gtest.h>

#include <cmath>

#include "foos/service/convert.h"

namespace foos::service {
namespace {

TEST(Convert, AViewFromTheTopicEqualsTheInProcessView) {
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  sim2d::TableState s = sim2d::initial_state(model);
  s.time_s = 12.34;
  for (int r = 0; r < sim2d::kRods; ++r)
    sim2d::place_rod(model, s, r, 0.01 * (r - 3), 0.3 * r - 1.0);
  for (const bool in_play : {true, false}) {
    if (in_play)
      sim2d::place_ball(s, 0.21, -0.13, 1.5, -0.7);
    else
      s.ball.in_play = false;
    const msg::TableState m = to_msg("t", 7, 3, s, {});
    for (int side : {0, 1}) {
      const control::PlayerView a = view_of(m, side), b = control::view_of(model, s, side);
      EXPECT_EQ(a.time_s, b.time_s);
      EXPECT_EQ(a.ball.visible, b.ball.visible);
      EXPECT_EQ(a.ball.x_m, b.ball.x_m);
      EXPECT_EQ(a.ball.y_m, b.ball.y_m);
      EXPECT_EQ(a.ball.vx_mps, b.ball.vx_mps);
      EXPECT_EQ(a.ball.vy_mps, b.ball.vy_mps);
      for (int r = 0; r < 4; ++r) {
        EXPECT_EQ(a.own[r].lateral_m, b.own[r].lateral_m) << side << " " << r;
        EXPECT_EQ(a.own[r].angle_rad, b.own[r].angle_rad) << side << " " << r;
        EXPECT_EQ(a.opponent[r].lateral_m, b.opponent[r].lateral_m) << side << " " << r;
        EXPECT_EQ(a.opponent[r].angle_rad, b.opponent[r].angle_rad) << side << " " << r;
      }
    }
  }
}

TEST(Convert, MotorCommandsSurviveTheTopicAndBadPowersAreRefused) {
  control::SideMotors motors;
  motors.fill({sim2d::AxisCommand::hold_position(), sim2d::AxisCommand::power(-0.25)});
  motors[2].lateral = sim2d::AxisCommand::power(0.75);
  msg::MotorCommand m = motor_msg("t", 1, 9, 0, motors);
  std::string error;
  const auto back = decode_motors(m, &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ((*back)[2].lateral.u, 0.75f);
  EXPECT_FALSE((*back)[2].lateral.hold);
  EXPECT_TRUE((*back)[0].lateral.hold);
  EXPECT_EQ((*back)[3].rotary.u, -0.25f);
  m.rods()[1].rotary().u(std::nanf(""));
  EXPECT_FALSE(decode_motors(m, &error));
  EXPECT_EQ(error, "motor_command power nan is not in [-1, 1]");
  m = motor_msg("t", 1, 9, 0, motors);
  m.rods()[0].lateral().hold(false);
  m.rods()[0].lateral().u(1.5f);
  EXPECT_FALSE(decode_motors(m, &error));
  m.side(2);
  EXPECT_FALSE(decode_motors(m, &error));
  EXPECT_EQ(error, "motor_command side 2 (0 home, 1 away)");
}

}  // namespace
}  // namespace foos::service

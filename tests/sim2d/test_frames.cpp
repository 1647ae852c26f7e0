// Side frames: one policy plays either side. A mirrored situation on the away side gives the
// mirrored motion, so the away side's frame really is the table turned 180 degrees.
#include <gtest/gtest.h>

#include "foos/sim2d/frames.h"
#include "table_fixture.h"

namespace foos::sim2d {
namespace {

using testing::Table;

TEST(SideFrame, MapsAreInverseAndRotate180) {
  for (int side : {0, 1}) {
    const Vec2 p{0.3, -0.1};
    const Vec2 q = to_table_frame(side, to_side_frame(side, p));
    EXPECT_EQ(q.x, p.x);
    EXPECT_EQ(q.y, p.y);
  }
  EXPECT_EQ(to_side_frame(1, {0.3, -0.1}).x, -0.3);
  EXPECT_EQ(to_side_frame(1, {0.3, -0.1}).y, 0.1);
  EXPECT_EQ(rod_of(1, Role::Attack), rod_index("away.attack"));
  EXPECT_EQ(rod_side(rod_index("away.goalie")), 1);
}

TEST_F(Table, AwayKickInItsOwnFrameMirrorsTheHomeKick) {
  // The same kick by each side's attack, given in each side's own frame.
  TableState home = state, away = state;
  auto setup = [&](TableState& s, int side) {
    for (int r = 0; r < kRods; ++r) place_rod(model, s, r, 0.0, M_PI / 2);
    const int rod = rod_of(side, Role::Attack);
    place_rod(model, s, rod, rod_value_to_table_frame(side, 0.02),
              rod_value_to_table_frame(side, -1.2));
    const Vec2 ball = to_table_frame(side, {0.225 + 0.035, 0.02});
    place_ball(s, ball.x, ball.y);
  };
  setup(home, 0);
  setup(away, 1);
  MotorCommands ch = hold_all(), ca = hold_all();
  ch[rod_of(0, Role::Attack)].rotary = AxisCommand::power(rod_value_to_table_frame(0, 0.8));
  ca[rod_of(1, Role::Attack)].rotary = AxisCommand::power(rod_value_to_table_frame(1, 0.8));
  for (int i = 0; i < 60; ++i) {
    step(model, home, ch);
    step(model, away, ca);
  }
  const Vec2 h = to_side_frame(0, {home.ball.x_m, home.ball.y_m});
  const Vec2 a = to_side_frame(1, {away.ball.x_m, away.ball.y_m});
  // The same trajectory in each side's frame, within a micrometre (Box2D's world is in float).
  EXPECT_GT(h.x, 0.3);
  EXPECT_NEAR(a.x, h.x, 1e-6);
  EXPECT_NEAR(a.y, h.y, 1e-6);
}

}  // namespace
}  // namespace foos::sim2d

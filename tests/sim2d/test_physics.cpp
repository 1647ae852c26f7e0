// Physical quantities of the table model against their expected values, each with its stated
// tolerance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "table_fixture.h"

namespace foos::sim2d {
namespace {

using testing::Table;
constexpr int kHomeAttack = 3;  // x = +0.225, figures at y = -0.185, 0, +0.185

TEST_F(Table, BallDeceleratesAtTheRollingResistanceOnTheOpenField) {
  raise_all_rods();
  place_ball(state, -0.45, 0.0, 2.0, 0.0);
  const double x0 = state.ball.x_m;
  run(0.4);
  const double a = model.config.ball.rolling_deceleration_mps2;
  // Constant deceleration: v = v0 - a t within 1 % of a t, x = v0 t - a t^2 / 2 within 1 mm.
  EXPECT_NEAR(2.0 - state.ball.vx_mps, a * 0.4, 0.01 * a * 0.4);
  EXPECT_NEAR(state.ball.x_m - x0, 2.0 * 0.4 - a * 0.4 * 0.4 / 2, 1e-3);
  EXPECT_EQ(count(EventType::Touch), 0) << "the raised figures must let the ball roll under";
}

TEST_F(Table, LinearDampingAddsSpeedProportionalLoss) {
  TableConfig c = TableConfig::defaults();
  c.ball.rolling_deceleration_mps2 = 0;
  c.ball.linear_damping_per_s = 0.5;
  use(c);
  raise_all_rods();
  place_ball(state, -0.45, 0.0, 2.0, 0.0);
  run(0.4);
  // v = v0 exp(-c t), within 0.5 %.
  EXPECT_NEAR(state.ball.vx_mps, 2.0 * std::exp(-0.5 * 0.4), 0.005 * 2.0);
}

TEST_F(Table, WallReboundKeepsTheRestitutionRatio) {
  raise_all_rods();
  place_ball(state, 0.0, 0.1, 0.0, 2.0);
  double before = 0, after = 0;
  run(0.3, [&] {
    if (state.ball.vy_mps > 0)
      before = state.ball.vy_mps;
    else if (after == 0)
      after = -state.ball.vy_mps;
  });
  ASSERT_GT(after, 0) << "no rebound";
  // Speed ratio across the bounce = wall restitution, within 0.02.
  EXPECT_NEAR(after / before, model.config.ball.wall_restitution, 0.02);
  EXPECT_LE(state.ball.y_m, model.half_width_m - model.ball_radius_m + 1e-3);
}

TEST_F(Table, GoalCountedOnlyInsideTheMouth) {
  raise_all_rods();
  // Centre of the mouth: a goal for home (the away goal is at +x).
  place_ball(state, 0.3, 0.0, 3.0, 0.0);
  run(0.5);
  ASSERT_EQ(count(EventType::Goal), 1);
  EXPECT_EQ(state.score[0], 1);
  EXPECT_FALSE(state.ball.in_play);
  // Just inside the post: the ball fits through (0.08 + r < 0.1025).
  events.clear();
  place_ball(state, -0.3, 0.08, -3.0, 0.0);
  run(0.5);
  EXPECT_EQ(count(EventType::Goal), 1);
  EXPECT_EQ(state.score[1], 1);
  // Beside the mouth: the ball cannot fit (0.125 - r > 0.1025) and comes back off the end wall.
  events.clear();
  place_ball(state, 0.3, 0.125, 3.0, 0.0);
  run(0.5);
  EXPECT_EQ(count(EventType::Goal), 0);
  EXPECT_TRUE(state.ball.in_play);
  EXPECT_LT(state.ball.vx_mps, 0);
  EXPECT_EQ(state.score[0], 1);
}

TEST_F(Table, UprightFigureBlocksA3mpsBall) {
  raise_all_rods();
  place_rod(model, state, kHomeAttack, 0.0, 0.0);
  place_ball(state, 0.40, 0.0, -3.0, 0.0);
  run(0.1);
  // It comes back at restitution times its speed (3 m/s less 0.1 s of rolling), within 5 %.
  const double e = model.config.ball.figure_restitution;
  EXPECT_NEAR(state.ball.vx_mps, e * 3.0, 0.05 * e * 3.0);
  EXPECT_GT(state.ball.x_m, 0.225 + model.foot_half_thickness_m + model.ball_radius_m - 1e-3);
  ASSERT_GE(count(EventType::Touch), 1);
  EXPECT_EQ(events.front().rod, kHomeAttack);
  EXPECT_EQ(events.front().figure, 1);
}

TEST_F(Table, BallRollsUnderAFigureAt90Degrees) {
  raise_all_rods();
  place_ball(state, 0.40, 0.0, -3.0, 0.0);
  run(0.1);
  // Past the rod with only the rolling loss, within 1 mm/s.
  EXPECT_LT(state.ball.x_m, 0.225 - 0.05);
  EXPECT_NEAR(state.ball.vx_mps, -(3.0 - model.config.ball.rolling_deceleration_mps2 * 0.1), 1e-3);
  EXPECT_EQ(count(EventType::Touch), 0);
}

class Kick : public Table {
 protected:
  // Ball at rest 35 mm in front of the rod; the figure starts raised behind (-1.2 rad) and
  // swings forward at power u. Returns ball speed / ((h - r) * omega at the touch).
  double kick(double u, double* speed_out = nullptr) {
    state = initial_state(model);
    events.clear();
    raise_all_rods();
    place_rod(model, state, kHomeAttack, 0.0, -1.2);
    place_ball(state, 0.225 + 0.035, 0.0);
    commands[kHomeAttack].rotary = AxisCommand::power(u);
    double omega_before = 0, omega = 0, speed = 0;
    int since_touch = -1;
    run(0.1, [&] {
      // The rod's speed on the step before the touch (the touch's reaction slows it), and the
      // ball's speed a few steps after, clear of the foot.
      if (since_touch < 0 && state.touching_mask) omega = omega_before, since_touch = 0;
      if (since_touch >= 0 && ++since_touch == 5) speed = ball_speed();
      omega_before = state.rods[kHomeAttack].rotary.velocity;
      if (state.rods[kHomeAttack].rotary.position > 1.0)
        commands[kHomeAttack].rotary = AxisCommand::hold_position();
    });
    if (speed_out) *speed_out = speed;
    return speed / (model.contact_depth_m * omega);
  }
};

TEST_F(Kick, SpeedRisesWithOmegaAtTheRestitutionRatio) {
  const double e = model.config.ball.figure_restitution;
  double last = 0;
  for (double u : {0.25, 0.5, 1.0}) {
    double speed = 0;
    const double ratio = kick(u, &speed);
    // A kinematic foot hitting a ball at rest gives it (1 + e) times its speed, within 5 %.
    EXPECT_NEAR(ratio, 1 + e, 0.05 * (1 + e)) << "u = " << u;
    EXPECT_GT(speed, last * 1.5) << "u = " << u;
    last = speed;
  }
  // At full power the foot moves at 80 rad/s * 60.5 mm = 4.84 m/s: a 7.3 m/s shot (5 %).
  EXPECT_NEAR(last, (1 + e) * model.contact_depth_m * 80.0, 0.05 * 7.26);
}

TEST_F(Table, NoTunnellingThroughAFigureAt15mps) {
  raise_all_rods();
  place_rod(model, state, kHomeAttack, 0.0, 0.0);
  place_ball(state, 0.55, 0.0, -15.0, 0.0);
  double min_x = 1;
  run(0.05, [&] { min_x = std::min(min_x, state.ball.x_m); });
  // The ball never gets past the foot's front face (by more than 1 mm) and comes back.
  EXPECT_GT(min_x, 0.225 + model.foot_half_thickness_m + model.ball_radius_m - 1e-3);
  EXPECT_GT(state.ball.vx_mps, 0);
}

TEST_F(Table, NoTunnellingThroughASideFaceAt15mps) {
  raise_all_rods();
  place_rod(model, state, kHomeAttack, 0.0, 0.0);
  place_ball(state, 0.225, 0.09, 0.0, -15.0);
  double min_y = 1;
  run(0.02, [&] { min_y = std::min(min_y, state.ball.y_m); });
  EXPECT_GT(min_y, model.foot_half_width_m + model.ball_radius_m - 1e-3);
  EXPECT_GT(state.ball.vy_mps, 0);
}

TEST_F(Table, NoTunnellingThroughWallsAt15mps) {
  raise_all_rods();
  for (auto [vx, vy] : {std::pair{0.0, 15.0}, {0.0, -15.0}, {-15.0, 4.0}, {10.6, 10.6}}) {
    place_ball(state, 0.0, 0.2 * (vy > 0 ? -1 : 1), vx, vy);
    const double y_wall = model.half_width_m - model.ball_radius_m + 1e-3;
    double worst = 0;
    run(0.2, [&] {
      if (!state.ball.in_play) return;
      worst = std::max(worst, std::abs(state.ball.y_m) - y_wall);
      if (std::abs(state.ball.y_m) > model.goal_half_width_m)
        worst = std::max(
            worst, std::abs(state.ball.x_m) - (model.half_length_m - model.ball_radius_m + 1e-3));
    });
    EXPECT_LE(worst, 0) << "vx " << vx << " vy " << vy;
  }
}

class Pin : public Table {
 protected:
  // The attack's middle figure tilted forward (0.9 rad: toe 50 mm ahead, 32 mm up), a slow ball
  // passed from behind rolling under the rod into the foot's underside: Star-Kick's lock.
  void pin_a_rolling_ball() {
    raise_all_rods();
    place_rod(model, state, kHomeAttack, 0.0, 0.9);
    place_ball(state, 0.10, 0.0, 0.5, 0.0);
    run(0.5);
  }
};

TEST_F(Pin, TiltedFigureHoldsTheBallStill) {
  pin_a_rolling_ball();
  ASSERT_EQ(count(EventType::Pinned), 1);
  EXPECT_EQ(state.ball.pinned_by, model.rods[kHomeAttack].first_figure + 1);
  const double x = state.ball.x_m, y = state.ball.y_m;
  run(0.5);
  // Held: no motion at all while the rod holds.
  EXPECT_EQ(state.ball.x_m, x);
  EXPECT_EQ(state.ball.y_m, y);
  EXPECT_EQ(ball_speed(), 0.0);
  // Under the foot, in front of the rod axis, where the paper's x_w lies (29-61 mm).
  EXPECT_GT(x - 0.225, 0.029);
  EXPECT_LT(x - 0.225, 0.061);
}

// The thick foot: a slow ball under a tilted figure is pinned while the toe's tip, 7 mm half
// thickness included, reaches below the ball's top: |theta| <= acos((h - 2r - t/2) / L) =
// 60.89 deg on the default table, not the thin foot's acos((h - 2r) / L) = 54.47 deg. The
// model's roll_under_angle_rad is that angle; the physics agrees to 0.1 deg.
TEST_F(Pin, TheBallRollsUnderAboveTheThickFootsRollUnderAngle) {
  const double h = model.axis_height_m, r = model.ball_radius_m, L = model.foot_length_m;
  const double t = 2 * model.foot_half_thickness_m;
  EXPECT_NEAR(model.roll_under_angle_rad, std::acos((h - 2 * r - t / 2) / L), 1e-12);
  EXPECT_NEAR(model.roll_under_angle_rad * 180 / M_PI, 60.89, 0.01);
  for (const double d_deg : {-0.1, 0.1}) {
    state = initial_state(model);
    events.clear();
    raise_all_rods();
    place_rod(model, state, kHomeAttack, 0.0, model.roll_under_angle_rad + d_deg * M_PI / 180);
    place_ball(state, 0.10, 0.0, 0.5, 0.0);
    run(0.5);
    EXPECT_EQ(count(EventType::Pinned), d_deg < 0 ? 1 : 0) << d_deg << " deg";
    EXPECT_EQ(count(EventType::Touch), d_deg < 0 ? 1 : 0) << d_deg << " deg";
  }
}

TEST_F(Pin, PinnedBallIsDraggedWithTheRod) {
  pin_a_rolling_ball();
  ASSERT_GE(state.ball.pinned_by, 0);
  const double x = state.ball.x_m;
  const double dy0 = state.ball.y_m - figure_y(model, state, state.ball.pinned_by);
  // Full speed: 100 m/s^2 to 3.5 m/s, under the friction limit of 150 m/s^2.
  commands[kHomeAttack].lateral = AxisCommand::power(1.0);
  double worst_dy = 0;
  run(0.04, [&] {
    worst_dy = std::max(
        worst_dy, std::abs(state.ball.y_m - figure_y(model, state, state.ball.pinned_by) - dy0));
  });
  // It moved with the rod (within a micrometre) and kept its x.
  EXPECT_GT(state.rods[kHomeAttack].lateral.position, 0.03);
  EXPECT_LT(worst_dy, 1e-6);
  EXPECT_EQ(state.ball.x_m, x);
  EXPECT_NEAR(state.ball.vy_mps, state.rods[kHomeAttack].lateral.velocity, 1e-9);
  EXPECT_EQ(count(EventType::Released), 0);
}

TEST_F(Pin, RodFasterThanFrictionSlipsOffTheBall) {
  TableConfig c = TableConfig::defaults();
  c.pin.max_drag_accel_mps2 = 20;  // a slippery foot
  use(c);
  pin_a_rolling_ball();
  ASSERT_GE(state.ball.pinned_by, 0);
  commands[kHomeAttack].lateral = AxisCommand::power(1.0);
  run(0.05);
  EXPECT_EQ(state.ball.pinned_by, -1);
  ASSERT_EQ(count(EventType::Released), 1);
  const Event& released = *std::find_if(
      events.begin(), events.end(), [](const Event& e) { return e.type == EventType::Released; });
  EXPECT_EQ(released.value, 1) << "slipped";
  // It kept the speed friction gave it: below the rod's.
  EXPECT_GT(state.ball.vy_mps, 0.1);
  EXPECT_LT(state.ball.vy_mps, state.rods[kHomeAttack].lateral.velocity);
}

TEST_F(Pin, LiftingTheFigureReleasesTheBall) {
  pin_a_rolling_ball();
  ASSERT_GE(state.ball.pinned_by, 0);
  commands[kHomeAttack].rotary = AxisCommand::power(0.3);  // tilt further up, off the ball
  run(0.05);
  EXPECT_EQ(state.ball.pinned_by, -1);
  ASSERT_EQ(count(EventType::Released), 1);
}

TEST_F(Pin, PressingDownStallsTheRotationThenSqueezesTheBallOut) {
  pin_a_rolling_ball();
  ASSERT_GE(state.ball.pinned_by, 0);
  const double angle = state.rods[kHomeAttack].rotary.position;
  commands[kHomeAttack].rotary = AxisCommand::power(-0.5);  // push down into the ball
  run(0.1);
  // The ball stops the foot: it rests where it touched (within 1 mrad), the ball stays pinned.
  EXPECT_GE(state.ball.pinned_by, 0);
  EXPECT_NEAR(state.rods[kHomeAttack].rotary.position, angle, 1e-3);
  EXPECT_EQ(ball_speed(), 0.0);
  // Pressed on for squeeze_time_s (0.25 s, counted from when the press reached the motor), the
  // ball squirts out from under the foot, back toward the rod, at squeeze_speed_mps (0.5 m/s).
  run(0.2);
  ASSERT_EQ(count(EventType::Released), 1);
  const Event released = *std::find_if(
      events.begin(), events.end(), [](const Event& e) { return e.type == EventType::Released; });
  EXPECT_EQ(released.value, 2) << "squeezed out";
  EXPECT_NEAR(released.time_s, 0.5 + 0.010 + 0.25, 0.01);
  // Leaving, it is not caught again by the foot that pressed it out.
  EXPECT_EQ(count(EventType::Pinned), 1);
  EXPECT_LT(state.ball.vx_mps, 0);
}

TEST_F(Pin, FastBallBouncesOffTheFoot) {
  raise_all_rods();
  place_rod(model, state, kHomeAttack, 0.0, 0.9);
  place_ball(state, 0.10, 0.0, 3.0, 0.0);
  run(0.1);
  // "Too fast" in the Star-Kick paper: no pin, the ball comes back.
  EXPECT_EQ(count(EventType::Pinned), 0);
  EXPECT_GE(count(EventType::Touch), 1);
  EXPECT_LT(state.ball.vx_mps, 0);
}

// The capture speed is a sharp limit: a ball arriving 10 % under it is held by the lock, 10 %
// over it bounces off (the forward pass's receiver can hold no pass faster than this with a
// figure held still: `catch_map`).
TEST_F(Pin, TheCaptureSpeedSeparatesHeldFromBouncedBalls) {
  const double capture = model.config.pin.capture_speed_mps;
  for (double factor : {0.9, 1.1}) {
    state = initial_state(model);
    events.clear();
    raise_all_rods();
    place_rod(model, state, kHomeAttack, 0.0, 0.9);
    place_ball(state, 0.10, 0.0, factor * capture, 0.0);
    run(0.3);
    EXPECT_EQ(count(EventType::Pinned), factor < 1 ? 1 : 0) << factor;
    if (factor > 1) {
      EXPECT_LT(state.ball.vx_mps, 0) << "bounced back";
    }
  }
}

// Above the capture speed a foot held still cannot keep the ball, but one turning along with it
// can: the capture speed is relative to the foot (omega * depth, up to 4.84 m/s at 80 rad/s).
// The receiver of a forward pass decides every 20 ms, so it starts the turn when the ball is
// somewhere within one decision's travel of where it should: what it can count on is the
// fraction of trigger distances in that window that are caught. At 2.4 m/s (the half-power
// straight kick) a full-power turn from -0.4 rad catches nearly all of them; at 4.7 m/s (the
// angled pass of docs/results.md, Fig. 8) no start angle's window catches more than a few.
TEST_F(Pin, AFootTurningAlongWithAFastBallTakesItOnlyWithinANarrowTiming) {
  const double rod_x = model.rods[kHomeAttack].x_m;
  // Whether a ball rolled at `speed` from 0.35 m is pinned 0.3 s after it would reach the rod
  // at that speed, the rod turning at full power from when the ball is within `d` of it until
  // it pins (d < 0: held still).
  const auto held = [&](double speed, double angle, double d) {
    state = initial_state(model);
    events.clear();
    raise_all_rods();
    place_rod(model, state, kHomeAttack, 0.0, angle);
    place_ball(state, rod_x - 0.35, 0.0, speed, 0.0);
    commands = hold_all();
    run(0.35 / speed + 0.3, [&] {
      const bool turn = state.ball.pinned_by < 0 && state.ball.x_m > rod_x - d;
      commands[kHomeAttack].rotary = turn ? AxisCommand::power(1.0) : AxisCommand::hold_position();
    });
    return state.ball.pinned_by >= 0;
  };
  // Held still, at any angle: never at 2.4 m/s.
  for (double angle = -1.0; angle <= 1.0 + 1e-9; angle += 0.2) {
    EXPECT_FALSE(held(2.4, angle, -1.0)) << angle;
  }
  // The best window of one decision's travel (48 mm at 2.4 m/s, 94 mm at 4.7), trigger
  // distances every 4 mm.
  const auto best_window = [&](double speed, double angle) {
    std::vector<int> caught;
    for (double d = 0.004; d <= 0.3; d += 0.004) caught.push_back(held(speed, angle, d));
    const int w = static_cast<int>(std::lround(speed * 0.02 / 0.004));
    double best = 0;
    for (size_t k = 0; k + w <= caught.size(); ++k)
      best = std::max(best, std::accumulate(caught.begin() + k, caught.begin() + k + w, 0.0) / w);
    return best;
  };
  EXPECT_GE(best_window(2.4, -0.4), 0.9);
  for (double angle : {-1.0, -0.6, -0.2, 0.2}) EXPECT_LE(best_window(4.7, angle), 0.25) << angle;
}

TEST_F(Pin, BallRunningIntoTheToeFromInFrontIsNotPinned) {
  // The toe meets the ball's upper front: a contact outside the friction cone pushes it back.
  raise_all_rods();
  place_rod(model, state, kHomeAttack, 0.0, 0.9);
  place_ball(state, 0.40, 0.0, -0.5, 0.0);
  run(0.5);
  EXPECT_EQ(count(EventType::Pinned), 0);
  EXPECT_GE(count(EventType::Touch), 1);
  EXPECT_GT(state.ball.vx_mps, 0);
}

TEST_F(Pin, TurningTheFigureDownOntoTheBallLocksIt) {
  // Star-Kick's lock: wait raised (toe above the ball), turn down when the ball arrives.
  raise_all_rods();
  place_rod(model, state, kHomeAttack, 0.0, 1.3);
  place_ball(state, 0.10, 0.0, 0.8, 0.0);
  bool turned = false;
  run(0.4, [&] {
    // A gentle turn (8 rad/s) once the ball is 30 mm past the axis; a faster or earlier turn
    // slams the ball away ("too fast"), a later one misses it ("untouched").
    if (!turned && state.ball.x_m > 0.225 + 0.030) {
      commands[kHomeAttack].rotary = AxisCommand::power(-0.1);
      turned = true;
    }
  });
  ASSERT_EQ(count(EventType::Pinned), 1);
  EXPECT_GE(state.ball.pinned_by, 0);
  EXPECT_EQ(ball_speed(), 0.0);
  // The rotation stalls on the ball with the foot pressing it from above.
  const double phi = state.rods[kHomeAttack].rotary.position;
  EXPECT_GT(phi, model.block_angle_rad);
  EXPECT_LT(phi, 1.3);
  EXPECT_EQ(state.rods[kHomeAttack].rotary.velocity, 0.0);
}

// Motors: a config with no lag and no latency isolates the acceleration limit.
TableConfig instant_drives() {
  TableConfig c = TableConfig::defaults();
  for (RodConfig& r : c.rods)
    r.lateral.lag_s = r.lateral.latency_s = r.rotary.lag_s = r.rotary.latency_s = 0;
  return c;
}

TEST_F(Table, MotorReachesItsSpeedLimitInTheTimeTheAccelerationLimitImplies) {
  use(instant_drives());
  commands[kHomeAttack].rotary = AxisCommand::power(1.0);
  commands[0].lateral = AxisCommand::power(1.0);  // goalie: 0.12 m of travel, enough for 35 ms
  int rot_steps = -1, lat_steps = -1;
  int n = 0;
  run(0.05, [&] {
    ++n;
    if (rot_steps < 0 && state.rods[kHomeAttack].rotary.velocity >= 80.0 - 1e-9) rot_steps = n;
    if (lat_steps < 0 && state.rods[0].lateral.velocity >= 3.5 - 1e-9) lat_steps = n;
  });
  // 80 rad/s / 4000 rad/s^2 = 20 ms; 3.5 m/s / 100 m/s^2 = 35 ms; within one 1 ms step.
  EXPECT_NEAR(rot_steps, 20, 1);
  EXPECT_NEAR(lat_steps, 35, 1);
  EXPECT_LE(state.rods[kHomeAttack].rotary.velocity, 80.0);
}

TEST_F(Table, MotorLagIsFirstOrder) {
  TableConfig c = instant_drives();
  c.rods[kHomeAttack].rotary.lag_s = 0.010;
  c.rods[kHomeAttack].rotary.max_accel = 1e7;  // let the lag alone shape the response
  use(c);
  commands[kHomeAttack].rotary = AxisCommand::power(1.0);
  run(0.010);
  // After one time constant: 1 - 1/e = 63.2 % of the speed, within 3 % (discretisation).
  EXPECT_NEAR(state.rods[kHomeAttack].rotary.velocity / 80.0, 1 - std::exp(-1.0), 0.03);
}

TEST_F(Table, LatencyDelaysTheResponseByTheConfiguredTime) {
  TableConfig delayed = instant_drives();
  delayed.rods[kHomeAttack].rotary.latency_s = 0.010;
  use(instant_drives());
  std::vector<double> prompt;
  commands[kHomeAttack].rotary = AxisCommand::power(1.0);
  run(0.04, [&] { prompt.push_back(state.rods[kHomeAttack].rotary.velocity); });
  use(delayed);
  std::vector<double> late;
  run(0.04, [&] { late.push_back(state.rods[kHomeAttack].rotary.velocity); });
  // The same response, exactly 10 steps (10 ms) later; nothing before.
  for (int i = 0; i < 10; ++i) EXPECT_EQ(late[i], 0.0) << i;
  for (size_t i = 10; i < late.size(); ++i) EXPECT_EQ(late[i], prompt[i - 10]) << i;
}

TEST_F(Table, HoldBrakesToRestAtFullDeceleration) {
  use(instant_drives());
  commands[kHomeAttack].rotary = AxisCommand::power(1.0);
  run(0.03);
  commands[kHomeAttack].rotary = AxisCommand::hold_position();
  run(0.019);
  EXPECT_GT(state.rods[kHomeAttack].rotary.velocity, 0);
  run(0.002);
  // 80 rad/s at 4000 rad/s^2: at rest after 20 ms (one step), then locked.
  EXPECT_EQ(state.rods[kHomeAttack].rotary.velocity, 0);
  const double angle = state.rods[kHomeAttack].rotary.position;
  run(0.1);
  EXPECT_EQ(state.rods[kHomeAttack].rotary.position, angle);
}

TEST_F(Table, HoldResistsAnImpactThatTurnsAnUnheldRod) {
  raise_all_rods();
  place_rod(model, state, kHomeAttack, 0.0, 0.0);
  place_ball(state, 0.40, 0.0, -4.0, 0.0);
  run(0.1);
  // Held: not a nanoradian of motion.
  EXPECT_EQ(state.rods[kHomeAttack].rotary.position, 0.0);
  ASSERT_GE(count(EventType::Touch), 1);

  state = initial_state(model);
  raise_all_rods();
  place_rod(model, state, kHomeAttack, 0.0, 0.0);
  place_ball(state, 0.40, 0.0, -4.0, 0.0);
  commands[kHomeAttack].rotary = AxisCommand::power(0.0);  // driven to zero speed, no hold
  run(0.1);
  // Unheld, the impact (~0.1 N s at 60 mm on 2.6e-4 kg m^2) turns it back by > 0.02 rad.
  EXPECT_LT(state.rods[kHomeAttack].rotary.position, -0.02);
}

TEST_F(Table, BumperReflectsTheRodAtTheTravelLimit) {
  use(instant_drives());
  commands[kHomeAttack].lateral = AxisCommand::power(1.0);
  double max_pos = 0, rebound = 0;
  run(0.2, [&] {
    max_pos = std::max(max_pos, state.rods[kHomeAttack].lateral.position);
    if (rebound == 0 && count(EventType::Bumper) == 1)
      rebound = state.rods[kHomeAttack].lateral.velocity;
  });
  EXPECT_LE(max_pos, model.rods[kHomeAttack].travel_m);
  ASSERT_GE(count(EventType::Bumper), 1);
  const double impact = events.front().value;
  EXPECT_GT(impact, 1.0);
  // Elastic bumper: it comes back at restitution times the impact speed (exactly, one step).
  EXPECT_NEAR(rebound, -model.rods[kHomeAttack].bumper_restitution * impact, 1e-12);
}

TEST_F(Table, SideFacesPushTheBallSideways) {
  // Tick-tack: the rod slides and the foot's side face hits a ball beside it.
  use(instant_drives());
  raise_all_rods();
  place_rod(model, state, kHomeAttack, 0.0, 0.0);
  place_ball(state, 0.225, 0.04, 0.0, 0.0);
  commands[kHomeAttack].lateral = AxisCommand::power(0.3);  // 1.05 m/s toward +y
  run(0.05);
  EXPECT_GE(count(EventType::Touch), 1);
  // The ball leaves along +y faster than the foot (restitution), and barely along x.
  EXPECT_GT(state.ball.vy_mps, 1.05);
  EXPECT_LT(std::abs(state.ball.vx_mps), 0.1);
}

TEST_F(Table, FigureCannotPushTheBallThroughTheEndWall) {
  // The home goalie swings backward at full speed into a ball lying against the end wall beside
  // the goal mouth: the wall holds, no goal.
  use(instant_drives());
  raise_all_rods();
  const int goalie = 0;  // x = -0.525, figures at -0.205, 0, +0.205
  for (double y : {0.15, 0.2, 0.28, -0.2}) {
    state = initial_state(model);
    events.clear();
    raise_all_rods();
    place_rod(model, state, goalie, y - 0.205 * (y > 0 ? 1 : -1), 1.0);
    place_ball(state, -model.half_length_m + model.ball_radius_m + 0.001, y);
    commands[goalie].rotary = AxisCommand::power(-1.0);
    double min_x = 0;
    run(0.1, [&] { min_x = std::min(min_x, state.ball.x_m); });
    EXPECT_EQ(count(EventType::Goal), 0) << "y = " << y;
    EXPECT_GE(min_x, -model.half_length_m + model.ball_radius_m - 1e-3) << "y = " << y;
    commands[goalie].rotary = AxisCommand::hold_position();
  }
}

TEST_F(Table, StuckBallIsReportedWhenAtRestOutOfReach) {
  // Between the two midfield rods (x = 0 is 75 mm from each, beyond reach_x).
  EXPECT_FALSE(ball_reachable(model, 0.0, 0.0));
  EXPECT_TRUE(ball_reachable(model, 0.225 + 0.03, 0.0));
  place_ball(state, 0.0, 0.0);
  run(model.config.physics.stuck_time_s + 0.01);
  EXPECT_EQ(count(EventType::Stuck), 1);
  events.clear();
  place_ball(state, 0.225 + 0.03, 0.0);
  run(model.config.physics.stuck_time_s + 0.01);
  EXPECT_EQ(count(EventType::Stuck), 0);
}

}  // namespace
}  // namespace foos::sim2d

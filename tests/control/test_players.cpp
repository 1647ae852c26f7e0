// Rule-based players: the side frame they live in, the defining motion of each paper-001
// opponent, the classic player's blocking and kicking, and strong beating weak in matches on
// the simulated table.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "foos/control/players_classic.h"
#include "foos/control/players_match.h"
#include "foos/control/policy_paper.h"

namespace foos::control {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kMid = static_cast<int>(Role::Midfield);

sim2d::TableModel default_model() {
  return sim2d::build_model(sim2d::TableConfig::defaults());
}

// A view at time t with the ball at (x, y) moving at (vx, vy), every rod centred and upright.
PlayerView view_at(double t_s, double x = 0, double y = 0, double vx = 0, double vy = 0) {
  PlayerView v;
  v.time_s = t_s;
  v.ball = {true, x, y, vx, vy};
  return v;
}

// Every rod raised out of the way: a side that does not play.
std::unique_ptr<RodPolicyPlayer> raised_side() {
  std::array<std::unique_ptr<RodPolicy>, kRodsPerSide> rods;
  for (auto& r : rods) r = std::make_unique<FixedPolicy>(0.0, kPi / 2);
  return std::make_unique<RodPolicyPlayer>("raised", std::move(rods));
}

// Puts every rod where a side of raised rods holds them: horizontal, in its own frame (for the
// away side that is -pi/2 in the table frame; placed at +pi/2 its rods would swing down
// through the field to get there).
void raise_rods(PlayerTable& t, int side, int except_rod = -1) {
  for (int role = 0; role < kRodsPerSide; ++role) {
    const int rod = sim2d::rod_of(side, static_cast<Role>(role));
    if (rod != except_rod)
      sim2d::place_rod(t.model(), t.state(), rod, 0.0,
                       sim2d::rod_value_to_table_frame(side, kPi / 2));
  }
}

// One paper policy on the home midfield, every other rod raised, on a table with no referee.
struct PolicyOnTable {
  explicit PolicyOnTable(std::unique_ptr<RodPolicy> policy) {
    std::array<std::unique_ptr<RodPolicy>, kRodsPerSide> rods;
    for (int i = 0; i < kRodsPerSide; ++i)
      rods[i] = i == kMid ? std::move(policy) : std::make_unique<FixedPolicy>(0.0, kPi / 2);
    home = std::make_unique<RodPolicyPlayer>("test", std::move(rods));
    away = raised_side();
    MatchSetup setup;
    setup.rules.reset();
    table = std::make_unique<PlayerTable>(setup, home.get(), away.get());
    raise_rods(*table, 0, kMid);
    raise_rods(*table, 1);
  }
  RodPolicy& policy() { return home->rod(Role::Midfield); }
  double lateral() const { return table->state().rods[kMid].lateral.position; }
  std::unique_ptr<RodPolicyPlayer> home, away;
  std::unique_ptr<PlayerTable> table;
};

// --- side frame -------------------------------------------------------------------------------

TEST(PlayerFrames, AwayViewIsTheTableTurnedRound) {
  const sim2d::TableModel model = default_model();
  sim2d::TableState s = sim2d::initial_state(model);
  sim2d::place_ball(s, 0.2, 0.1, 1.0, -0.5);
  sim2d::place_rod(model, s, sim2d::rod_of(0, Role::Attack), 0.05, 0.3);
  sim2d::place_rod(model, s, sim2d::rod_of(1, Role::Defense), -0.07, -1.0);
  const PlayerView home = view_of(model, s, 0), away = view_of(model, s, 1);
  EXPECT_EQ(home.ball.x_m, 0.2);
  EXPECT_EQ(away.ball.x_m, -0.2);
  EXPECT_EQ(away.ball.y_m, -0.1);
  EXPECT_EQ(away.ball.vx_mps, -1.0);
  EXPECT_EQ(away.ball.vy_mps, 0.5);
  EXPECT_EQ(home.own[3].lateral_m, 0.05);
  EXPECT_EQ(away.opponent[3].lateral_m, -0.05);
  EXPECT_EQ(away.opponent[3].angle_rad, -0.3);
  EXPECT_EQ(away.own[1].lateral_m, 0.07);
  EXPECT_EQ(away.own[1].angle_rad, 1.0);
  EXPECT_EQ(home.opponent[1].angle_rad, -1.0);
  s.ball.in_play = false;
  EXPECT_FALSE(view_of(model, s, 1).ball.visible);
}

TEST(PlayerFrames, GeometryComesFromTheModelInEachSidesFrame) {
  const sim2d::TableModel model = default_model();
  for (int side : {0, 1}) {
    const PlayerGeometry g = player_geometry(model, side);
    // Own rods from the own goal outward, the opponent's from the far end: docs/spec.md's layout.
    EXPECT_DOUBLE_EQ(g.own[0].x_m, -0.525);
    EXPECT_DOUBLE_EQ(g.own[3].x_m, 0.225);
    EXPECT_DOUBLE_EQ(g.opponent[0].x_m, 0.525);
    EXPECT_DOUBLE_EQ(g.opponent[3].x_m, -0.225);
    EXPECT_EQ(g.own[kMid].figures, 5);
    EXPECT_DOUBLE_EQ(g.own[kMid].figure_y_m[0], -0.240);
    EXPECT_DOUBLE_EQ(g.own[kMid].figure_y_m[4], 0.240);
    EXPECT_DOUBLE_EQ(g.own[kMid].travel_m, 0.060);
  }
}

TEST(PlayerFrames, CommandsChangeSignForTheAwaySideOnly) {
  RodCommand c = target_command(0.4, 1.2);
  EXPECT_EQ(command_to_table_frame(0, c).lateral, 0.4);
  EXPECT_EQ(command_to_table_frame(1, c).lateral, -0.4);
  EXPECT_EQ(command_to_table_frame(1, c).rotary, -1.2);
  c.mode = Mode::Primitives;
  c.rotary_primitives = {{{0.0, 0.5}, {0.02, -1.0}}, 0.05};
  const RodCommand t = command_to_table_frame(1, c);
  EXPECT_EQ(t.rotary_primitives.steps[0].u, -0.5);
  EXPECT_EQ(t.rotary_primitives.steps[1].u, 1.0);
  EXPECT_EQ(t.rotary_primitives.steps[1].start_s, 0.02);
  EXPECT_EQ(t.rotary_primitives.end_s, 0.05);
  // Its own inverse.
  EXPECT_EQ(command_to_table_frame(1, t).rotary_primitives.steps[0].u, 0.5);
  c = {};
  c.mode = Mode::Discrete;
  c.lateral = 1;
  EXPECT_EQ(command_to_table_frame(1, c).lateral, -1);
  EXPECT_TRUE(validate_command(command_to_table_frame(1, c)).ok);
}

TEST(PlayerFrames, LateralToCoverPicksTheFigureWithTheShortestMove) {
  const PlayerGeometry g = player_geometry(default_model(), 0);
  const RodGeometry& mid = g.own[kMid];  // figures every 0.12 m, travel ±0.06
  EXPECT_NEAR(lateral_to_cover(mid, 0.13, 0.0), 0.01, 1e-12);   // figure at +0.12
  EXPECT_NEAR(lateral_to_cover(mid, 0.17, 0.0), 0.05, 1e-12);   // the +0.12 figure
  EXPECT_NEAR(lateral_to_cover(mid, 0.19, 0.0), -0.05, 1e-12);  // the +0.24 figure
  // Past every figure's reach: as close as the travel (less the margin) allows.
  EXPECT_NEAR(lateral_to_cover(mid, 0.33, 0.0), 0.055, 1e-12);
}

// --- paper 001 policies -----------------------------------------------------------------------

TEST(PaperPolicies, OscillatingTargetIsASineOfTheDrawnFrequencyAcrossTheTravel) {
  double lowest = 1e9, highest = 0;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    OscillatingPolicy p;
    p.reset(seed);
    lowest = std::min(lowest, p.frequency_radps());
    highest = std::max(highest, p.frequency_radps());
    ASSERT_GE(p.frequency_radps(), 2.0);
    ASSERT_LE(p.frequency_radps(), 8.0);
  }
  // 200 uniform draws in [2, 8] rad/s come within 0.15 of both ends.
  EXPECT_LT(lowest, 2.15);
  EXPECT_GT(highest, 7.85);

  OscillatingPolicy p;
  p.reset(7);
  const double w = p.frequency_radps(), phase = p.phase_rad();
  for (int i = 0; i < 500; ++i) {
    const double t = 3.0 + i * kDecisionPeriod_s;
    const RodCommand c = p.decide(view_at(t));
    ASSERT_EQ(c.mode, Mode::Target);
    ASSERT_NEAR(c.lateral, std::sin(w * (t - 3.0) + phase), 1e-12);
    ASSERT_EQ(c.rotary, 0.0);
  }
  EXPECT_NEAR(p.start_lateral(), std::sin(phase), 1e-12);
}

TEST(PaperPolicies, OscillatingRodSweepsTheMidfieldTravelOnTheTable) {
  PolicyOnTable t(std::make_unique<OscillatingPolicy>());
  auto& osc = static_cast<OscillatingPolicy&>(t.policy());
  osc.reset(3);
  const double period_s = 2 * kPi / osc.frequency_radps();
  double lo = 0, hi = 0;
  t.table->on_step = [&](const PlayerTable& pt) {
    const double x = pt.state().rods[kMid].lateral.position;
    if (pt.state().time_s > 0.3) lo = std::min(lo, x), hi = std::max(hi, x);
  };
  t.table->run(0.3 + 1.5 * period_s);
  // Target ±0.060 m; the controller keeps 5 mm off the bumpers, so ±0.055 m is all there is.
  // Within 3 mm of that on both sides.
  EXPECT_LT(lo, -0.052);
  EXPECT_GT(hi, 0.052);
  EXPECT_EQ(t.table->stats().refused_commands, 0u);
}

TEST(PaperPolicies, TrackingFigureFollowsASlowBall) {
  PolicyOnTable t(
      std::make_unique<TrackingPolicy>(player_geometry(default_model(), 0), Role::Midfield));
  // A slow ball rolling across the table in front of the midfield, out of its figures' reach
  // (0.13 m in front: block reach is 0.068 m), bouncing off the side walls.
  sim2d::place_ball(t.table->state(), 0.055, -0.3, 0.0, 0.3);
  const RodGeometry mid = player_geometry(t.table->model(), 0).own[kMid];
  std::vector<double> misses_m;
  t.table->on_step = [&](const PlayerTable& pt) {
    const sim2d::TableState& s = pt.state();
    if (s.time_s < 0.5) return;  // from a random start position to the ball
    // Only where some figure can reach the ball's y (the outer figures stop 0.055 m short).
    if (std::abs(s.ball.y_m) > 0.24 + 0.055) return;
    double miss = 1e9;
    for (int k = 0; k < mid.figures; ++k)
      miss =
          std::min(miss, std::abs(s.rods[kMid].lateral.position + mid.figure_y_m[k] - s.ball.y_m));
    misses_m.push_back(miss);
  };
  t.table->run(4.0);
  std::sort(misses_m.begin(), misses_m.end());
  // 0.3 m/s behind 10 ms latency, the PID's lag and 20 ms decisions: measured median 2 mm, 90 %
  // of the time within 10 mm, well inside the 28.5 mm (half foot plus ball) that blocks. The
  // rest is the hand-over from one figure to the next, 0.11 m of travel at the 1 m/s limit.
  EXPECT_LT(misses_m[misses_m.size() / 2], 0.004);
  EXPECT_LT(misses_m[misses_m.size() * 9 / 10], 0.012);
}

TEST(PaperPolicies, TrackingTargetMovesNoFasterThanItsLimit) {
  const PlayerGeometry g = player_geometry(default_model(), 0);
  TrackingPolicy p(g, Role::Defense);  // 0.18 m travel: room to move
  p.reset(1);
  double last = p.decide(view_at(0.0, 0.0, 0.0)).lateral * g.own[1].travel_m;
  double fastest = 0;
  for (int i = 1; i < 100; ++i) {
    // A ball flicking across the table: the target chases it at the limit.
    const double y = (i / 10) % 2 == 0 ? 0.3 : -0.3;
    const double now = p.decide(view_at(i * kDecisionPeriod_s, 0.0, y)).lateral * g.own[1].travel_m;
    fastest = std::max(fastest, std::abs(now - last) / kDecisionPeriod_s);
    last = now;
  }
  EXPECT_NEAR(fastest, TrackingParams{}.max_speed_mps, 1e-9);
}

TEST(PaperPolicies, BiasedRandomTargetsFollowTheBimodalMixture) {
  const PlayerGeometry g = player_geometry(default_model(), 0);
  BiasedRandomPolicy p(g, Role::Midfield);
  p.reset(11);
  const GaussianMixture mix = p.mixture();
  for (int k = 0; k < 2; ++k) {
    EXPECT_GE(mix.mean[k], -1.0);
    EXPECT_LE(mix.mean[k], 1.0);
    EXPECT_GE(mix.stddev[k], 0.1);
    EXPECT_LE(mix.stddev[k], 0.4);
  }
  // The rod reports itself at the target every time: each decision draws the next one.
  std::vector<double> targets;
  double t = 0;
  PlayerView v = view_at(t);
  for (int i = 0; i < 4000; ++i) {
    const double reachable = std::clamp(p.target(), -0.9, 0.9);  // the controller's margin
    v.time_s = t += kDecisionPeriod_s;
    v.own[kMid].lateral_m = reachable * g.own[kMid].travel_m;
    targets.push_back(p.decide(v).lateral);
  }
  std::sort(targets.begin(), targets.end());
  double ks = 0;  // Kolmogorov-Smirnov distance to the truncated mixture
  for (size_t i = 0; i < targets.size(); ++i) {
    const double f = mix.truncated_cdf(targets[i]);
    ks = std::max({ks, std::abs(f - double(i) / targets.size()),
                   std::abs(f - double(i + 1) / targets.size())});
  }
  // 4000 samples: the 1 % critical value is 1.63 / sqrt(4000) = 0.026.
  EXPECT_LT(ks, 0.026);
}

TEST(PaperPolicies, BiasedRandomDrawsAgainAfterTheHoldTime) {
  const PlayerGeometry g = player_geometry(default_model(), 0);
  BiasedRandomPolicy p(g, Role::Midfield);
  p.reset(2);
  PlayerView v = view_at(0.0);
  v.own[kMid].lateral_m = 10.0;  // never there
  p.decide(v);
  const int drawn = p.targets_drawn();
  for (int i = 1; i < 50; ++i) {
    v.time_s = i * kDecisionPeriod_s;
    p.decide(v);
  }
  EXPECT_EQ(p.targets_drawn(), drawn);  // 0.98 s: still the same target
  v.time_s = 50 * kDecisionPeriod_s;
  p.decide(v);
  EXPECT_EQ(p.targets_drawn(), drawn + 1);  // hold_s = 1 s
}

TEST(PaperPolicies, DeceptiveOscillatesUntilAPassThenTracks) {
  const PlayerGeometry g = player_geometry(default_model(), 1);
  DeceptivePolicy p(g, Role::Midfield);
  p.reset(5);
  OscillatingPolicy disguise;
  disguise.reset(derive_seed(5, 0));  // what the deceptive rod's disguise draws
  double t = 0;
  // The ball at rest in front: oscillating, command for command.
  for (int i = 0; i < 100; ++i, t += kDecisionPeriod_s) {
    const PlayerView v = view_at(t, 0.1, 0.05);
    ASSERT_EQ(p.decide(v).lateral, disguise.decide(v).lateral);
  }
  EXPECT_FALSE(p.tracking());
  // A pass: the ball 0.15 m in front of the rod coming at it at 2 m/s.
  PlayerView pass = view_at(t, g.own[kMid].x_m + 0.15, 0.2, -2.0, 0.3);
  p.decide(pass);
  EXPECT_TRUE(p.tracking());
  EXPECT_EQ(p.passes_seen(), 1);
  // From then on the target heads for the ball's y at the tracking speed limit.
  double last = 0;
  for (int i = 0; i < 10; ++i) {
    pass.time_s = t += kDecisionPeriod_s;
    last = p.decide(pass).lateral * g.own[kMid].travel_m;
  }
  EXPECT_NEAR(last, lateral_to_cover(g.own[kMid], 0.2, 0.0), 0.02 + 1e-9);
  // No pass for rearm_s (1 s): the disguise again.
  for (int i = 0; i < 51; ++i, t += kDecisionPeriod_s) p.decide(view_at(t, 0.1, 0.05));
  EXPECT_FALSE(p.tracking());
}

// --- the classic player -----------------------------------------------------------------------

TEST(ClassicPlayer, KickOffsetGrowsWithTheAngle) {
  const PlayerGeometry g = player_geometry(default_model(), 0);
  EXPECT_EQ(kick_offset_for_angle(g, 0.005), 0.0);
  double last = 0;
  for (double a = 0.02; a <= 0.6; a += 0.02) {
    const double d = kick_offset_for_angle(g, a);
    EXPECT_GT(d, last);
    EXPECT_EQ(kick_offset_for_angle(g, -a), -d);
    last = d;
  }
  // Never past the foot's edge plus the ball: the ball would miss the foot.
  EXPECT_LT(last, g.foot_half_width_m + g.ball_radius_m);
}

TEST(ClassicPlayer, PredictionFoldsTheBallOffTheSideWalls) {
  const PlayerGeometry g = player_geometry(default_model(), 0);
  const BallEstimate b{true, 0.0, 0.3, 0.0, 1.0};
  const BallEstimate p = predict_ball(g, b, 0.1);
  const double wall = g.half_width_m - g.ball_radius_m;
  const double s = 0.1 - 0.5 * g.rolling_deceleration_mps2 * 0.01;  // path length
  EXPECT_NEAR(p.y_m, wall - (0.3 + s - wall), 1e-12);
  EXPECT_LT(p.vy_mps, 0);
  EXPECT_NEAR(crossing_y(g, {true, 0.3, 0.0, -1.0, 0.5}, -0.2), 0.25, 0.01);
}

// Shots at 1.0-1.5 m/s into the home goal mouth from in front of its defense, so only the
// goalie and defense stand between; straight along x, or diagonal from y in ±0.25 m. Returns
// the fraction blocked (no goal within 1.5 s).
double block_rate(const ClassicSkill& skill, bool diagonal, int shots) {
  const sim2d::TableModel model = default_model();
  int blocked = 0;
  PolicyRandom random(99);
  for (int i = 0; i < shots; ++i) {
    ClassicPlayer home(player_geometry(model, 0), skill);
    auto away = raised_side();
    MatchSetup setup;
    setup.rules.reset();
    setup.player_seed = static_cast<uint64_t>(i);
    PlayerTable t(setup, &home, away.get());
    raise_rods(t, 1);
    const double goal_y = random.uniform(-0.8, 0.8) * model.goal_half_width_m;
    const double start_y = diagonal ? random.uniform(-0.25, 0.25) : goal_y;
    const double speed = random.uniform(1.0, 1.5);
    const double start_x = -0.2;
    const double dx = -model.half_length_m - start_x, dy = goal_y - start_y;
    const double length = std::hypot(dx, dy);
    sim2d::place_ball(t.state(), start_x, start_y, speed * dx / length, speed * dy / length);
    t.run(1.5);
    blocked += t.state().score[1] == 0;
  }
  return double(blocked) / shots;
}

TEST(ClassicPlayer, BlocksSlowStraightShotsAtItsGoal) {
  // Measured over 40 shots: strong 40/40, weak 40/40.
  const double strong = block_rate(classic_strong(), false, 40);
  const double weak = block_rate(classic_weak(), false, 40);
  RecordProperty("strong_blocked", std::to_string(strong));
  RecordProperty("weak_blocked", std::to_string(weak));
  EXPECT_GE(strong, 0.95);
  EXPECT_GE(weak, 0.85);
}

TEST(ClassicPlayer, StrongBlocksDiagonalShotsThatBeatTheWeak) {
  // Where the ball will cross, against where it is now (100 ms ago for the weak preset).
  // Measured over 40 shots: strong 40/40, weak 17/40.
  const double strong = block_rate(classic_strong(), true, 40);
  const double weak = block_rate(classic_weak(), true, 40);
  RecordProperty("strong_blocked", std::to_string(strong));
  RecordProperty("weak_blocked", std::to_string(weak));
  EXPECT_GE(strong, 0.95);
  EXPECT_LE(weak, 0.75);
}

TEST(ClassicPlayer, KicksABallAtRestInFrontOfItsAttackIntoTheGoal) {
  const sim2d::TableModel model = default_model();
  int goals = 0;
  for (int i = 0; i < 10; ++i) {
    ClassicPlayer home(player_geometry(model, 0), classic_strong());
    auto away = raised_side();
    MatchSetup setup;
    setup.rules.reset();
    setup.player_seed = static_cast<uint64_t>(i);
    PlayerTable t(setup, &home, away.get());
    raise_rods(t, 1);
    sim2d::place_ball(t.state(), 0.225 + 0.045, -0.06 + 0.012 * i);
    t.run(1.0);
    goals += t.state().score[0];
  }
  // An empty goal 0.33 m away: every kick goes in. Measured 10/10.
  RecordProperty("goals", goals);
  EXPECT_GE(goals, 9);
}

TEST(ClassicPlayer, PlaysEitherSideTheSame) {
  // The same situation mirrored: strong home vs weak away, and weak home vs strong away with
  // the ball turned round. One player, two sides: the runs are mirror images.
  const sim2d::TableModel model = default_model();
  ClassicPlayer s1(player_geometry(model, 0), classic_strong());
  ClassicPlayer w1(player_geometry(model, 1), classic_weak());
  ClassicPlayer s2(player_geometry(model, 1), classic_strong());
  ClassicPlayer w2(player_geometry(model, 0), classic_weak());
  MatchSetup setup;
  setup.rules.reset();
  PlayerTable a(setup, &s1, &w1), b(setup, &w2, &s2);
  s1.reset(5), w1.reset(6), s2.reset(5), w2.reset(6);
  sim2d::place_ball(a.state(), 0.2, 0.05, -0.5, 0.3);
  sim2d::place_ball(b.state(), -0.2, -0.05, 0.5, -0.3);
  double worst_m = 0;
  for (int i = 0; i < 3000; ++i) {
    a.step(), b.step();
    worst_m = std::max(worst_m, std::hypot(a.state().ball.x_m + b.state().ball.x_m,
                                           a.state().ball.y_m + b.state().ball.y_m));
  }
  // Box2D runs in float; a micrometre is the mirror test's own bound (test_frames.cpp).
  EXPECT_LT(worst_m, 1e-6);
  EXPECT_GT(s1.kicks() + w1.kicks(), 0);
}

// --- matches ----------------------------------------------------------------------------------

struct Tally {
  int strong = 0, weak = 0, scoreless = 0;
  uint64_t refused = 0;
};

Tally strong_vs_weak(int seeds, double seconds) {
  Tally t;
  for (int seed = 0; seed < seeds; ++seed) {
    MatchSetup setup;
    setup.table_seed = setup.player_seed = setup.rules->seed = static_cast<uint64_t>(seed);
    setup.rules->first_to = 0;
    setup.rules->time_limit_s = seconds;
    const sim2d::TableModel model = sim2d::build_model(setup.table, setup.table_seed);
    const int strong_side = seed % 2;  // each preset plays both sides
    ClassicPlayer strong(player_geometry(model, strong_side), classic_strong());
    ClassicPlayer weak(player_geometry(model, 1 - strong_side), classic_weak());
    const MatchStats m =
        strong_side == 0 ? play_match(strong, weak, setup) : play_match(weak, strong, setup);
    t.strong += m.score[strong_side];
    t.weak += m.score[1 - strong_side];
    t.scoreless += m.score[0] + m.score[1] == 0;
    t.refused += m.refused_commands;
  }
  return t;
}

TEST(ClassicMatch, StrongOutscoresWeakAndGoalsHappen) {
  // Six 60 s matches, the strong preset home in three and away in three.
  const Tally t = strong_vs_weak(6, 60.0);
  RecordProperty("strong_goals", t.strong);
  RecordProperty("weak_goals", t.weak);
  RecordProperty("scoreless", t.scoreless);
  // Measured: strong 18, weak 1, no 0:0 (PLAYERS.md has 40 matches: 2.1 vs 0.05 goals per
  // minute, 5 of them 0:0). Bounds with room for a changed simulator.
  EXPECT_GE(t.strong - t.weak, 5);
  EXPECT_GE(t.strong + t.weak, 6);
  EXPECT_LE(t.scoreless, 3);
  EXPECT_EQ(t.refused, 0u);
}

TEST(ClassicMatch, SameSeedsPlayTheSameMatch) {
  MatchSetup setup;
  setup.rules->time_limit_s = 10.0;
  setup.table_seed = setup.player_seed = setup.rules->seed = 3;
  const sim2d::TableModel model = sim2d::build_model(setup.table, setup.table_seed);
  auto play = [&] {
    ClassicPlayer a(player_geometry(model, 0), classic_strong());
    ClassicPlayer b(player_geometry(model, 1), classic_weak());
    return play_match(a, b, setup);
  };
  const MatchStats x = play(), y = play();
  EXPECT_EQ(x.score, y.score);
  EXPECT_EQ(x.touches, y.touches);
  EXPECT_EQ(x.steps, y.steps);
  EXPECT_EQ(x.end_reason, sim2d::EndReason::TimeLimit);
  // The clock starts at the first update, one step after the table's zero.
  EXPECT_NEAR(x.duration_s, 10.0 + 0.001, 1e-6);
}

}  // namespace
}  // namespace foos::control

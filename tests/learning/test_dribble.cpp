// The dribble task's rewards, lessons, observation and shaping on hand-built situations.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "foos/learning/dribble.h"
#include "foos/learning/shaping.h"
#include "foos/sim2d/frames.h"

namespace foos::learning {
namespace {

const sim2d::TableModel& model() {
  static const sim2d::TableModel m = sim2d::build_model(sim2d::TableConfig::defaults());
  return m;
}

Action hold() {
  return {{1, 1}, {}};
}

// The rod lifted and the ball parked at rest in its reach, out of every figure's way: time
// passes and nothing touches it.
void park(DribbleTask& task) {
  const int rod = sim2d::rod_of(task.side(), sim2d::Role::Midfield);
  sim2d::place_rod(model(), task.mutable_state(), rod, 0.0, M_PI / 2);
  sim2d::place_ball(task.mutable_state(), model().rods[rod].x_m + 0.02, 0.0);
  task.restart_history();
}

TEST(Dribble, ATickTackWithinTheTargetPairEarnsOneAndOneOutsideNothing) {
  DribbleTask task(model(), {});
  task.reset(1);
  task.set_target(1);                      // figures 1 and 2
  EXPECT_EQ(task.contact_reward(1), 0.0);  // first contact
  EXPECT_EQ(task.contact_reward(2), 1.0);
  EXPECT_EQ(task.contact_reward(1), 1.0);
  EXPECT_EQ(task.contact_reward(1), 0.0);  // the same figure
  EXPECT_EQ(task.target_tick_tacks(), 2);
  task.set_target(3);                      // figures 3 and 4: 1-2 is outside now
  EXPECT_EQ(task.contact_reward(2), 0.0);  // a tick-tack, not in the pair
  EXPECT_EQ(task.tick_tacks(), 3);
  EXPECT_EQ(task.target_tick_tacks(), 2);
  EXPECT_EQ(task.dribbles(), 0);
}

TEST(Dribble, ACompletedDribbleEarnsThreeOncePerTarget) {
  DribbleTask task(model(), {});
  task.reset(2);
  task.set_target(3);  // figures 3 and 4
  EXPECT_EQ(task.contact_reward(0), 0.0);
  EXPECT_EQ(task.contact_reward(1), 0.0);  // tick-tack outside the pair
  EXPECT_EQ(task.contact_reward(3), 3.0);  // the long pass arrives
  EXPECT_EQ(task.dribbles(), 1);
  EXPECT_EQ(task.contact_reward(4), 1.0);  // and tick-tacking there pays
  EXPECT_EQ(task.contact_reward(2), 0.0);  // the ball leaves the pair ...
  EXPECT_EQ(task.contact_reward(3), 0.0);  // ... and comes back: no second dribble
  EXPECT_EQ(task.dribbles(), 1);
  EXPECT_EQ(task.target_tick_tacks(), 1);
}

// Physics: the ball rolls from figure 2 into figure 3, the requested pair 2-3: +1; on the away
// side the same roll in its frame (figures numbered from its own right) too.
TEST(Dribble, ABallRolledWithinTheTargetPairEarnsOneOnEitherSide) {
  for (int side : {0, 1}) {
    DribbleTask::Config c;
    c.side = side;
    DribbleTask task(model(), c);
    task.reset(3);
    const int rod = sim2d::rod_of(side, sim2d::Role::Midfield);
    const double sign = sim2d::side_sign(side);
    sim2d::TableState& s = task.mutable_state();
    sim2d::place_rod(model(), s, rod, 0.0, 0.0);
    const sim2d::RodModel& r = model().rods[rod];
    // Side-frame figures 2 and 3 at side-frame y 0 and +spacing, the ball rolling from 2 to 3
    // (given in the table frame: sign * side-frame y).
    const double y3 = sign * model().figures[r.first_figure + task.side_figure(3)].y_on_rod_m;
    ASSERT_GT(y3, 0.0);
    sim2d::place_ball(s, r.x_m, sign * 0.5 * y3, 0.0, sign * 0.5);
    task.restart_history();
    task.set_target(2);
    task.contact_reward(2);
    double reward = 0;
    for (int i = 0; i < 10 && reward == 0; ++i) reward += task.step(hold()).reward;
    EXPECT_EQ(reward, 1.0) << "side " << side;
    EXPECT_EQ(task.target_tick_tacks(), 1) << "side " << side;
  }
}

TEST(Dribble, AnEpisodeStartsAwayFromTheTargetPairAndShowsItAsOneHot) {
  DribbleTask task(model(), {});
  for (uint64_t seed = 0; seed < 40; ++seed) {
    task.reset(seed);
    const int rod = sim2d::rod_of(0, sim2d::Role::Midfield);
    const sim2d::RodModel& r = model().rods[rod];
    // The figure whose lane holds the ball (rod-centred figure y nearest the ball).
    int f0 = 0;
    for (int f = 1; f < 5; ++f)
      if (std::abs(model().figures[r.first_figure + f].y_on_rod_m - task.state().ball.y_m) <
          std::abs(model().figures[r.first_figure + f0].y_on_rod_m - task.state().ball.y_m))
        f0 = f;
    EXPECT_TRUE(f0 != task.target() && f0 != task.target() + 1) << seed;
    std::vector<float> obs(task.observation_size());
    task.observe(obs.data());
    ASSERT_EQ(task.observation_size(), 3 * 4 + 4);
    for (int p = 0; p < 4; ++p) EXPECT_EQ(obs[12 + p], p == task.target() ? 1.0f : 0.0f);
    EXPECT_EQ(task.metrics(), (std::vector<double>{0, 0, 0}));
  }
}

// Lesson 0 keeps the pair, lesson 1 changes it once after the first dribble, lesson 2 after
// every one; each change after retarget_delay_s, to a pair sharing no figure with the last.
TEST(Dribble, LessonsChangeTheTargetAsThePaperSays) {
  for (int lesson = 0; lesson < 3; ++lesson) {
    DribbleTask::Config c;
    c.lesson = lesson;
    DribbleTask task(model(), c);
    task.reset(4);
    park(task);
    std::vector<int> targets{task.target()};
    for (int dribble = 0; dribble < 3; ++dribble) {
      const int t = task.target();
      const int outside = t >= 2 ? 0 : 4;
      task.contact_reward(outside);
      // Pays while the pair has not been reached since it was set.
      const bool pays = dribble == 0 || lesson == 2 || (lesson == 1 && dribble == 1);
      ASSERT_EQ(task.contact_reward(t), pays ? 3.0 : 0.0) << lesson << " " << dribble;
      // 0.5 s later (25 decisions) the lesson's change has happened.
      for (int i = 0; i < 30; ++i) ASSERT_FALSE(task.step(hold()).terminal);
      if (task.target() != targets.back()) {
        EXPECT_GE(std::abs(task.target() - targets.back()), 2);
        targets.push_back(task.target());
      }
    }
    const int changes = static_cast<int>(targets.size()) - 1;
    EXPECT_EQ(changes, lesson == 0 ? 0 : lesson == 1 ? 1 : 3) << "lesson " << lesson;
    EXPECT_EQ(task.target_changes(), changes);
    EXPECT_EQ(task.dribbles(), lesson + 1);
  }
}

TEST(Dribble, ALessonTakesEffectAtTheNextReset) {
  DribbleTask task(model(), {});
  task.reset(5);
  task.set_lesson(2);
  EXPECT_EQ(task.lesson(), 2);
  park(task);
  const int t = task.target();
  task.contact_reward(t >= 2 ? 0 : 4);
  task.contact_reward(t);
  for (int i = 0; i < 30; ++i) task.step(hold());
  EXPECT_EQ(task.target(), t);  // still lesson 0 in this episode
  task.reset(5);
  park(task);
  const int t2 = task.target();
  task.contact_reward(t2 >= 2 ? 0 : 4);
  task.contact_reward(t2);
  for (int i = 0; i < 30; ++i) task.step(hold());
  EXPECT_NE(task.target(), t2);
  EXPECT_THROW(task.set_lesson(3), std::invalid_argument);
}

TEST(Dribble, TheEpisodeEndsWhenTheBallLeavesTheReachAndIsTruncatedAt800) {
  DribbleTask task(model(), {});
  EXPECT_EQ(task.name(), "dribble");
  task.reset(6);
  const int rod = sim2d::rod_of(0, sim2d::Role::Midfield);
  sim2d::place_rod(model(), task.mutable_state(), rod, 0.0, M_PI / 2);
  sim2d::place_ball(task.mutable_state(), model().rods[rod].x_m + 0.03, 0.01, 2.0, 0.0);
  StepResult r;
  int steps = 0;
  while (!r.terminal && !r.truncated) r = task.step(hold()), ++steps;
  EXPECT_TRUE(r.terminal);
  EXPECT_LE(steps, 2);

  task.reset(7);
  park(task);
  steps = 0;
  r = {};
  while (!r.terminal && !r.truncated) r = task.step(hold()), ++steps;
  EXPECT_TRUE(r.truncated);
  EXPECT_EQ(steps, 800);
}

TEST(Dribble, MirroredSidesGiveTheSameObservations) {
  DribbleTask::Config home_config, away_config;
  away_config.side = 1;
  DribbleTask home(model(), home_config), away(model(), away_config);
  std::mt19937 rng(3);
  for (uint64_t seed : {11u, 12u}) {
    home.reset(seed);
    away.reset(seed);  // the same episode, drawn in each side's frame
    std::vector<float> oh(home.observation_size()), oa(away.observation_size());
    for (int step = 0; step < 5; ++step) {
      home.observe(oh.data());
      away.observe(oa.data());
      for (size_t i = 0; i < oh.size(); ++i) EXPECT_NEAR(oh[i], oa[i], 1e-4) << seed << " " << i;
      const Action a{{int(rng() % 3), int(rng() % 3)}, {}};
      const StepResult rh = home.step(a), ra = away.step(a);
      EXPECT_EQ(rh.reward, ra.reward);
      if (rh.terminal || ra.terminal) break;
    }
  }
}

TEST(Dribble, TheSameSeedGivesTheSameEpisode) {
  auto run = [](uint64_t seed) {
    DribbleTask task(model(), {});
    task.reset(seed);
    std::mt19937 rng(seed);
    std::vector<float> trace, obs(task.observation_size());
    for (int i = 0; i < 200; ++i) {
      const StepResult r = task.step({{int(rng() % 3), int(rng() % 3)}, {}});
      task.observe(obs.data());
      trace.insert(trace.end(), obs.begin(), obs.end());
      trace.push_back(static_cast<float>(r.reward));
      if (r.terminal || r.truncated) break;
    }
    return trace;
  };
  EXPECT_EQ(run(21), run(21));
  EXPECT_NE(run(21), run(22));
}

TEST(Shaping, TheTermsHaveThePapersValues) {
  MovementPenalty discrete(ActionSpace::Discrete, 2);
  EXPECT_EQ(discrete({{1, 1, 1, 1}, {}}), 0.0);
  EXPECT_DOUBLE_EQ(discrete({{0, 1, 1, 1}, {}}), -9e-4);
  EXPECT_DOUBLE_EQ(discrete({{1, 2, 1, 1}, {}}), -1.5e-3);
  EXPECT_DOUBLE_EQ(discrete({{2, 0, 0, 2}, {}}), -2 * (9e-4 + 1.5e-3));
  // Continuous: an axis pays when its target moved by more than 1 % of its range.
  MovementPenalty continuous(ActionSpace::Continuous, 1);
  continuous.reset({0.25}, {0.0});  // rotation target 0.5
  EXPECT_EQ(continuous({{}, {0.25f, 0.5f}}), 0.0);
  EXPECT_DOUBLE_EQ(continuous({{}, {0.5f, 0.5f}}), -9e-4);
  EXPECT_EQ(continuous({{}, {0.51f, 0.5f}}), 0.0);  // 0.5 % of the lateral range
  EXPECT_DOUBLE_EQ(continuous({{}, {0.51f, 0.9f}}), -1.5e-3);
  EXPECT_DOUBLE_EQ(stillness_reward(0.0), 0.002667);
  EXPECT_DOUBLE_EQ(stillness_reward(0.05), 0.002667 * 0.25);
  EXPECT_EQ(stillness_reward(0.1), 0.0);
  EXPECT_EQ(stillness_reward(3.0), 0.0);
}

// Shaping changes the reward only: the same seed and actions give the same physics, and the
// rewards differ by exactly the movement penalty (of T's one rod, discrete actions).
template <class T>
void expect_shaping_adds_the_movement_penalty(unsigned seed) {
  typename T::Config plain_config, shaped_config;
  shaped_config.reward_shaping = true;
  T plain(model(), plain_config), shaped(model(), shaped_config);
  plain.reset(seed);
  shaped.reset(seed);
  std::mt19937 rng(seed);
  for (int i = 0; i < 100; ++i) {
    const Action a{{int(rng() % 3), int(rng() % 3)}, {}};
    const double expected = (a.discrete[0] != 1 ? -9e-4 : 0) + (a.discrete[1] != 1 ? -1.5e-3 : 0);
    const StepResult p = plain.step(a), s = shaped.step(a);
    EXPECT_NEAR(s.reward - p.reward, expected, 1e-12);
    if (p.terminal || p.truncated) break;
  }
}

TEST(Dribble, ShapingAddsTheMovementPenaltyPerDecision) {
  expect_shaping_adds_the_movement_penalty<DribbleTask>(31);
}

}  // namespace
}  // namespace foos::learning

namespace foos::learning {
namespace {

// The switch works for tick-tacking as well: the same physics, rewards lower by the penalty.
TEST(Shaping, TickTackPaysTheMovementPenaltyWhenSwitchedOn) {
  expect_shaping_adds_the_movement_penalty<TickTackTask>(32);
}

}  // namespace
}  // namespace foos::learning

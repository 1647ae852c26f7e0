// The tick-tack task's reward, ends and observation on hand-built situations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "foos/control/players.h"
#include "foos/learning/task.h"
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

TEST(TickTack, OnlyAContactWithAnAdjacentFigureEarnsOne) {
  TickTackTask task(model(), {});
  task.reset(1);
  EXPECT_EQ(task.contact_reward(2), 0.0);  // the first contact: nothing to alternate with
  EXPECT_EQ(task.contact_reward(3), 1.0);  // the neighbour
  EXPECT_EQ(task.contact_reward(3), 0.0);  // the same figure again
  EXPECT_EQ(task.contact_reward(2), 1.0);
  EXPECT_EQ(task.contact_reward(0), 0.0);  // two figures away
  EXPECT_EQ(task.tick_tacks(), 2);
}

// The ball rolls along the rod from figure 2 into the side of figure 3 (rod hanging, holding):
// the physics' contact earns the +1.
TEST(TickTack, ABallRolledFromOneFigureIntoTheNextEarnsOne) {
  TickTackTask task(model(), {});
  task.reset(1);
  const int rod = sim2d::rod_of(0, sim2d::Role::Midfield);
  sim2d::TableState& s = task.mutable_state();
  sim2d::place_rod(model(), s, rod, 0.0, 0.0);
  const sim2d::RodModel& r = model().rods[rod];
  const double y2 = model().figures[r.first_figure + 2].y_on_rod_m;
  const double y3 = model().figures[r.first_figure + 3].y_on_rod_m;
  // Half-way between the two feet, in the rod's plane, rolling toward figure 3.
  sim2d::place_ball(s, r.x_m, 0.5 * (y2 + y3), 0.0, y3 > y2 ? 0.5 : -0.5);
  task.contact_reward(2);  // figure 2 touched it last
  double reward = 0;
  for (int i = 0; i < 10 && reward == 0; ++i) reward += task.step(hold()).reward;
  EXPECT_EQ(reward, 1.0);
  EXPECT_EQ(task.tick_tacks(), 1);
}

TEST(TickTack, TheEpisodeEndsWhenTheBallLeavesTheRodsReach) {
  TickTackTask task(model(), {});
  task.reset(2);
  const int rod = sim2d::rod_of(0, sim2d::Role::Midfield);
  sim2d::TableState& s = task.mutable_state();
  sim2d::place_rod(model(), s, rod, 0.0, M_PI / 2);  // lifted: the ball passes under
  sim2d::place_ball(s, model().rods[rod].x_m + 0.03, 0.01, 2.0, 0.0);
  StepResult r;
  int steps = 0;
  while (!r.terminal && !r.truncated) r = task.step(hold()), ++steps;
  EXPECT_TRUE(r.terminal);
  // 2 m/s leaves the reach (about 0.05 m beyond 0.03 m) within two decision steps.
  EXPECT_LE(steps, 2);
}

// foos-agent ends its episodes over DDS with the task's episode_over on the view: it must
// agree with the in-process terminal rule at the end of every decision, on both sides.
TEST(TickTack, TheViewsEpisodeEndAgreesWithTheInProcessOne) {
  for (int side : {0, 1}) {
    TickTackTask::Config c;
    c.side = side;
    TickTackTask task(model(), c);
    uint64_t rng = 99;
    int terminals = 0, decisions = 0;
    for (uint64_t episode = 0; episode < 20; ++episode) {
      task.reset(episode);
      StepResult r;
      while (!r.terminal && !r.truncated) {
        rng = rng * 6364136223846793005ull + 1442695040888963407ull;
        r = task.step({{static_cast<int>((rng >> 33) % 3), static_cast<int>((rng >> 40) % 3)}, {}});
        ++decisions;
        const bool over = task.episode_over(control::view_of(model(), task.state(), side), {});
        ASSERT_EQ(over, r.terminal) << "side " << side << ", episode " << episode;
        terminals += r.terminal;
      }
    }
    EXPECT_GT(terminals, 10) << side;
    EXPECT_GT(decisions, terminals) << side;
  }
  TickTackTask task(model(), {});
  task.reset(1);
  const std::vector<sim2d::Event> stuck{{sim2d::EventType::Stuck, 0.0}};
  EXPECT_TRUE(task.episode_over(control::view_of(model(), task.state(), 0), stuck));
}

TEST(TickTack, TheStepLimitTruncates) {
  TickTackTask::Config c;
  c.max_steps = 5;
  TickTackTask task(model(), c);
  task.reset(3);
  sim2d::place_rod(model(), task.mutable_state(), sim2d::rod_of(0, sim2d::Role::Midfield), 0.0,
                   M_PI / 2);
  StepResult r;
  for (int i = 0; i < 5; ++i) {
    ASSERT_FALSE(r.truncated);
    r = task.step(hold());
  }
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminal);
}

// The same situation seen from either side gives the same observation.
TEST(TickTack, MirroredSidesGiveTheSameObservation) {
  TickTackTask::Config home_config, away_config;
  away_config.side = 1;
  TickTackTask home(model(), home_config), away(model(), away_config);
  home.reset(4);
  away.reset(4);
  const int h = sim2d::rod_of(0, sim2d::Role::Midfield),
            a = sim2d::rod_of(1, sim2d::Role::Midfield);
  sim2d::place_rod(model(), home.mutable_state(), h, 0.02, 0.3);
  sim2d::place_ball(home.mutable_state(), model().rods[h].x_m + 0.02, 0.1);
  // The away side's picture: turned 180 degrees about z.
  sim2d::place_rod(model(), away.mutable_state(), a, -0.02, -0.3);
  sim2d::place_ball(away.mutable_state(), model().rods[a].x_m - 0.02, -0.1);
  ASSERT_NEAR(model().rods[a].x_m, -model().rods[h].x_m, 1e-12);
  home.restart_history();
  away.restart_history();
  std::vector<float> oh(home.observation_size()), oa(away.observation_size());
  home.observe(oh.data());
  away.observe(oa.data());
  for (size_t i = 0; i < oh.size(); ++i) EXPECT_NEAR(oh[i], oa[i], 1e-6) << i;
  // And the same action moves both the same way in their own frames.
  const Action up{{2, 1}, {}};
  home.step(up);
  away.step(up);
  home.observe(oh.data());
  away.observe(oa.data());
  for (size_t i = 8; i < oh.size(); ++i) EXPECT_NEAR(oh[i], oa[i], 1e-4) << i;
}

// Paper 001's power level dial: a discrete choice at level p drives its axis at p of the
// motor's top speed (the rotary 80 rad/s, the lateral 3.5 m/s of the default table), within 2 %.
TEST(TickTack, TheDiscretePowerLevelScalesTheRodsTopSpeed) {
  const int rod = sim2d::rod_of(0, sim2d::Role::Midfield);
  const sim2d::RodModel& r = model().rods[rod];
  // Three decisions of one axis driven up (the other holding) from rest; the peak speed.
  auto peak_speed = [&](DiscretePower power, bool rotary) {
    TickTackTask::Config c;
    c.discrete_power = power;
    TickTackTask task(model(), c);
    task.reset(6);
    const sim2d::FigureModel& f0 = model().figures[r.first_figure];
    const sim2d::FigureModel& f1 = model().figures[r.first_figure + 1];
    // Turning: the rod centred, the ball at rest within reach between two figures, where no
    // foot passes. Sliding: the figures raised horizontal, clear of the ball wherever it is.
    sim2d::place_rod(model(), task.mutable_state(), rod, rotary ? 0 : -r.travel_m,
                     rotary ? 0 : 1.5707963);
    sim2d::place_ball(task.mutable_state(), r.x_m + 0.03, (f0.y_on_rod_m + f1.y_on_rod_m) / 2);
    task.restart_history();
    double peak = 0;
    for (int d = 0; d < 3; ++d) {
      EXPECT_FALSE(task.step({{rotary ? 1 : 2, rotary ? 2 : 1}, {}}).terminal);
      const sim2d::RodState& s = task.state().rods[rod];
      peak = std::max(peak, std::abs(rotary ? s.rotary.velocity : s.lateral.velocity));
    }
    return peak;
  };
  EXPECT_NEAR(peak_speed({1, 1}, true), r.rotary.max_speed, 0.02 * r.rotary.max_speed);
  EXPECT_NEAR(peak_speed({1, 0.3}, true), 0.3 * r.rotary.max_speed,
              0.02 * 0.3 * r.rotary.max_speed);
  const double half_lateral = peak_speed({0.5, 1}, false);
  EXPECT_NEAR(half_lateral, 0.5 * r.lateral.max_speed, 0.02 * 0.5 * r.lateral.max_speed);
  EXPECT_GT(peak_speed({1, 1}, false), 1.2 * half_lateral);
}

TEST(TickTack, ALevelOutsideZeroToOneIsRefused) {
  for (double bad : {0.0, -0.5, 1.5, std::nan("")}) {
    TickTackTask::Config c;
    c.discrete_power.rotary = bad;
    try {
      TickTackTask task(model(), c);
      ADD_FAILURE() << bad << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(
          std::string(e.what()).find("discrete_power.rotary: discrete power must be in (0, 1]"),
          std::string::npos)
          << e.what();
    }
  }
}

TEST(TickTack, BadActionsAreRefused) {
  TickTackTask task(model(), {});
  task.reset(5);
  EXPECT_THROW(task.step({{1}, {}}), std::invalid_argument);
  EXPECT_THROW(task.step({{1, 3}, {}}), std::invalid_argument);
}

}  // namespace
}  // namespace foos::learning

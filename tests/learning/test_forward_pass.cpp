// The forward-pass task: its set-up, lessons, state machine and rewards on hand-built
// situations, mirroring, determinism, and a random policy's returns.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <optional>
#include <random>
#include <set>

#include "foos/learning/dribble.h"
#include "foos/learning/forward_pass.h"
#include "foos/learning/shaping.h"
#include "foos/learning/task_factory.h"
#include "foos/sim2d/frames.h"

namespace foos::learning {
namespace {

using State = ForwardPassTask::State;

const sim2d::TableModel& model() {
  static const sim2d::TableModel m = sim2d::build_model(sim2d::TableConfig::defaults());
  return m;
}

Action hold() {
  return {{1, 1, 1, 1}, {}};
}

ForwardPassTask::Config config(int lesson, bool shaping = false) {
  ForwardPassTask::Config c;
  c.lesson = lesson;
  c.reward_shaping = shaping;
  return c;
}

// Steps with hold until the episode ends; the summed reward.
double run_out(ForwardPassTask& task, StepResult* last = nullptr, int* steps = nullptr) {
  double total = 0;
  StepResult r;
  int n = 0;
  while (!r.terminal && !r.truncated) r = task.step(hold()), total += r.reward, ++n;
  if (last) *last = r;
  if (steps) *steps = n;
  return total;
}

double metric(const Task& task, const std::string& name) {
  const auto names = task.metric_names();
  const auto values = task.metrics();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return values[i];
  ADD_FAILURE() << "no metric " << name;
  return 0;
}

TEST(ForwardPass, TheStartIsThePapersSetUp) {
  ForwardPassTask task(model(), config(0));
  EXPECT_EQ(task.name(), "forward_pass");
  EXPECT_EQ(task.observation_size(), 3 * (2 + 2 * 3));
  EXPECT_EQ(task.controlled_rods(), 2);
  task.reset(1);
  const sim2d::TableState& s = task.state();
  const sim2d::RodModel& passer = model().rods[task.passer_rod()];
  // The passer pinned to its right bumper, the ball in front of its rightmost figure, at rest.
  EXPECT_NEAR(s.rods[task.passer_rod()].lateral.position, -passer.travel_m, 1e-9);
  EXPECT_NEAR(s.ball.y_m, -passer.travel_m + model().figures[passer.first_figure].y_on_rod_m, 1e-9);
  EXPECT_GT(s.ball.x_m, passer.x_m);
  EXPECT_LT(s.ball.x_m - passer.x_m, model().reach_x_m);
  EXPECT_EQ(s.ball.vx_mps, 0.0);
  EXPECT_EQ(task.pass_state(), State::Start);
  // Lesson 0: no opponent, its figures raised; so are the rods that take no part.
  EXPECT_EQ(task.opponent_name(), "none");
  EXPECT_NEAR(std::abs(s.rods[task.opponent_rod()].rotary.position), M_PI / 2, 1e-9);
  EXPECT_NEAR(s.rods[sim2d::rod_of(0, sim2d::Role::Goalie)].rotary.position, M_PI / 2, 1e-9);
}

TEST(ForwardPass, LessonsSetTheOpponentUpAsThePaperSays) {
  {  // 1: a figure of the standing opponent right in the straight pass's lane
    ForwardPassTask task(model(), config(1));
    task.reset(2);
    EXPECT_EQ(task.opponent_name(), "fixed");
    const sim2d::TableState& s = task.state();
    const sim2d::RodModel& opp = model().rods[task.opponent_rod()];
    double nearest = 1;
    for (int f = opp.first_figure; f < opp.first_figure + opp.figure_count; ++f)
      nearest = std::min(nearest, std::abs(sim2d::figure_y(model(), s, f) - s.ball.y_m));
    EXPECT_LT(nearest, 0.006);
    EXPECT_EQ(s.rods[task.opponent_rod()].rotary.position, 0.0);
  }
  {  // 2: standing anywhere, within 54 degrees of hanging
    ForwardPassTask task(model(), config(2));
    std::set<double> positions;
    for (uint64_t seed = 0; seed < 10; ++seed) {
      task.reset(seed);
      EXPECT_EQ(task.opponent_name(), "fixed");
      EXPECT_LE(std::abs(task.state().rods[task.opponent_rod()].rotary.position), 0.3 * M_PI);
      positions.insert(task.state().rods[task.opponent_rod()].lateral.position);
    }
    EXPECT_GT(positions.size(), 5u);
  }
  {  // 3: the oscillating opponent; 4: the configured one, or all four
    ForwardPassTask task(model(), config(3));
    task.reset(3);
    EXPECT_EQ(task.opponent_name(), "oscillating");
    ForwardPassTask::Config c = config(4);
    c.opponent = "tracking";
    ForwardPassTask tracking(model(), c);
    tracking.reset(3);
    EXPECT_EQ(tracking.opponent_name(), "tracking");
    ForwardPassTask all(model(), config(4));
    std::set<std::string> seen;
    for (uint64_t seed = 0; seed < 40; ++seed) all.reset(seed), seen.insert(all.opponent_name());
    EXPECT_EQ(seen,
              (std::set<std::string>{"oscillating", "tracking", "biased_random", "deceptive"}));
  }
  ForwardPassTask::Config bad = config(0);
  bad.opponent = "nobody";
  EXPECT_THROW(ForwardPassTask(model(), bad), std::invalid_argument);
  ForwardPassTask task(model(), config(0));
  EXPECT_THROW(task.set_lesson(5), std::invalid_argument);
}

// A pass straight into the standing opponent of lesson 1: passed (+1), then blocked (-1), and
// the episode ends.
TEST(ForwardPass, ABlockedPassEndsTheEpisode) {
  ForwardPassTask task(model(), config(1));
  task.reset(4);
  const sim2d::RodModel& passer = model().rods[task.passer_rod()];
  sim2d::TableState& s = task.mutable_state();
  sim2d::place_ball(s, passer.x_m + model().reach_x_m + 0.015, s.ball.y_m, 2.0, 0.0);
  task.restart_history();
  StepResult last;
  const double total = run_out(task, &last);
  EXPECT_TRUE(last.terminal);
  EXPECT_EQ(task.pass_state(), State::Blocked);
  EXPECT_DOUBLE_EQ(total, 1.0 - 1.0);
  EXPECT_EQ(metric(task, "blocked"), 1.0);
  EXPECT_EQ(metric(task, "passes"), 1.0);
  EXPECT_EQ(metric(task, "success"), 0.0);
}

// The ball at rest in the receiver's reach after a pass: received (+1); held for 2 s (100 of
// the paper's 20 ms physics steps = 100 decisions), caught (+3); with shaping, the stillness
// reward for each of those decisions too.
TEST(ForwardPass, ACatchHeldForTwoSecondsPaysTheCatchReward) {
  for (bool shaping : {false, true}) {
    ForwardPassTask task(model(), config(0, shaping));
    task.reset(5);
    sim2d::TableState& s = task.mutable_state();
    const int receiver = task.receiver_rod();
    sim2d::place_rod(model(), s, receiver, 0.0, M_PI / 2);
    sim2d::place_ball(s, model().rods[receiver].x_m + 0.03, 0.05);
    task.set_pass_state(State::Passed);
    task.restart_history();
    int steps = 0;
    StepResult last;
    const double total = run_out(task, &last, &steps);
    EXPECT_TRUE(last.terminal);
    EXPECT_EQ(task.pass_state(), State::Caught);
    EXPECT_EQ(steps, 101);  // enters "received" in the first decision, 2 s after that
    const double still = shaping ? steps * kStillnessReward : 0.0;
    EXPECT_NEAR(total, 1.0 + 3.0 + still, 1e-9) << shaping;
    EXPECT_EQ(metric(task, "success"), 1.0);
    EXPECT_EQ(metric(task, "ball_speed_after_catch_mps"), 0.0);
    EXPECT_EQ(metric(task, "caught_pinned"), 0.0);  // at rest in the reach, no figure on it
  }
  EXPECT_DOUBLE_EQ(ForwardPassTask::Config{}.catch_hold_s, 2.0);
}

// After a pass: the receiver at rest at `angle`, a ball rolling at `speed` toward it from 2 cm
// short of its reach, straight at its middle figure (or at the table's y `y` when given).
void pass_at_receiver(ForwardPassTask& task, double angle, double speed,
                      std::optional<double> y = std::nullopt) {
  sim2d::TableState& s = task.mutable_state();
  const int receiver = task.receiver_rod();
  sim2d::place_rod(model(), s, receiver, 0.0, angle);
  const double lane = y ? *y : sim2d::figure_y(model(), s, model().rods[receiver].first_figure + 1);
  sim2d::place_ball(s, model().rods[receiver].x_m - model().reach_x_m - 0.02, lane, speed, 0.0);
  task.set_pass_state(State::Passed);
  task.restart_history();
}

// A slow ball rolling into the foot of the receiver's middle figure, tilted forward (Star-Kick's
// lock): pinned on arrival, held, a catch with the ball pinned.
TEST(ForwardPass, ALockedBallIsAPinnedCatch) {
  ForwardPassTask task(model(), config(0));
  task.reset(5);
  pass_at_receiver(task, 0.9, 0.5);
  StepResult last;
  run_out(task, &last);
  EXPECT_EQ(task.pass_state(), State::Caught);
  EXPECT_EQ(metric(task, "caught_pinned"), 1.0);
  EXPECT_NEAR(metric(task, "arrival_speed_mps"), 0.5, 0.01);
}

// A ball that rolls under the lifted receiver: received (+1), then it leaves (-2).
TEST(ForwardPass, ABallThroughTheReceiverIsAMissedCatch) {
  ForwardPassTask task(model(), config(0));
  task.reset(6);
  pass_at_receiver(task, M_PI / 2, 2.0, 0.05);
  StepResult last;
  const double total = run_out(task, &last);
  EXPECT_TRUE(last.terminal);
  EXPECT_EQ(task.pass_state(), State::MissedCatch);
  EXPECT_DOUBLE_EQ(total, -1.0);
  EXPECT_EQ(metric(task, "missed_catch"), 1.0);
  EXPECT_EQ(metric(task, "missed_through"), 1.0);
  // 2 cm of rolling resistance at most before it arrives
  EXPECT_NEAR(metric(task, "arrival_speed_mps"), 2.0, 0.01);
}

// The state machine's rewards come from the task's configuration (foos.pass_rewards): the same
// ball through the receiver with a missed catch of -1.5 nets +0.5; the diagram shows them.
TEST(ForwardPass, TheRewardsAreTheConfiguredOnes) {
  ForwardPassTask::Config c = config(0);
  c.rewards.missed_catch = -1.5;
  c.rewards.received = 2;
  ForwardPassTask task(model(), c);
  task.reset(6);
  pass_at_receiver(task, M_PI / 2, 2.0, 0.05);
  StepResult last;
  const double total = run_out(task, &last);
  EXPECT_EQ(task.pass_state(), State::MissedCatch);
  EXPECT_DOUBLE_EQ(total, 2.0 - 1.5);  // received, then missed (the pass was made before)
  const std::string dot = ForwardPassTask::diagram(c.rewards);
  EXPECT_NE(dot.find("received -> missed_catch [label=\"ball left the receiver (-1.5)\"]"),
            std::string::npos)
      << dot;
  EXPECT_NE(dot.find("passed -> received [label=\"ball at the receiver (+2)\"]"),
            std::string::npos);
  ForwardPassTask::Config bad = config(0);
  bad.rewards.caught = std::nan("");
  EXPECT_THROW(ForwardPassTask(model(), bad), std::invalid_argument);
}

// Faster than the foot's capture speed, a ball bounces off the hanging receiver (restitution
// 0.5) and leaves its reach backward: a missed catch that did not go through.
TEST(ForwardPass, ABallBouncingOffTheReceiverIsAMissedCatchBackward) {
  ForwardPassTask task(model(), config(0));
  task.reset(6);
  pass_at_receiver(task, 0.0, 3.0);
  StepResult last;
  run_out(task, &last);
  EXPECT_TRUE(last.terminal);
  EXPECT_EQ(task.pass_state(), State::MissedCatch);
  EXPECT_EQ(metric(task, "missed_through"), 0.0);
  EXPECT_NEAR(metric(task, "arrival_speed_mps"), 3.0, 0.01);
  EXPECT_GT(metric(task, "arrival_speed_mps"), model().config.pin.capture_speed_mps);
}

TEST(ForwardPass, ALostBallEndsTheEpisode) {
  ForwardPassTask task(model(), config(0));
  task.reset(7);
  sim2d::TableState& s = task.mutable_state();
  const int passer = task.passer_rod();
  sim2d::place_rod(model(), s, passer, 0.0, M_PI / 2);  // the ball rolls back under it
  sim2d::place_ball(s, model().rods[passer].x_m + 0.02, 0.05, -2.0, 0.0);
  task.restart_history();
  StepResult last;
  int steps = 0;
  const double total = run_out(task, &last, &steps);
  EXPECT_TRUE(last.terminal);
  EXPECT_LE(steps, 3);
  EXPECT_EQ(task.pass_state(), State::Lost);
  EXPECT_DOUBLE_EQ(total, -1.0);
  EXPECT_EQ(metric(task, "lost"), 1.0);
  EXPECT_EQ(metric(task, "passes"), 0.0);
}

// Paper 001 on its tracking opponent: it "tries to be in front of the ball with the closest
// figure at all times but is not fast enough to catch fast well placed diagonal passes". From the
// paper's start (the tracker settled in front of the ball for 0.8 s), one decision of the passer:
// a straight kick (rotation only) is blocked at any power; a diagonal one (rotation while sliding
// toward the middle) is blocked at half rotary power (2.5 m/s at 16 degrees) and gets past at
// 0.65 (3.4 m/s at 18 degrees), every time.
TEST(ForwardPass, TheTrackerStopsStraightPassesButNotFastDiagonalOnes) {
  struct Outcome {
    int blocked = 0, received = 0;
    double speed_mps = 0, angle_deg = 0;  // the ball's as the last episode's pass was made
  };
  const auto kick = [](double rotary_power, bool diagonal) {
    ForwardPassTask::Config c = config(4);
    c.opponent = "tracking";
    c.discrete_power.rotary = rotary_power;
    ForwardPassTask task(model(), c);
    Outcome out;
    for (uint64_t seed = 0; seed < 4; ++seed) {
      task.reset(seed);
      for (int i = 0; i < 40; ++i) task.step(hold());
      // the tracker's closest figure in front of the ball (5 mm off: the controller stops its rod
      // 5 mm short of the bumper)
      const sim2d::RodModel& opp = model().rods[task.opponent_rod()];
      double nearest = 1;
      for (int f = opp.first_figure; f < opp.first_figure + opp.figure_count; ++f)
        nearest = std::min(nearest,
                           std::abs(sim2d::figure_y(model(), task.state(), f) - task.state().ball.y_m));
      EXPECT_LT(nearest, 0.006) << seed;
      StepResult r = task.step({{diagonal ? 2 : 1, 2, 1, 1}, {}});
      bool measured = false;
      for (int i = 0; i < 50 && !r.terminal && task.pass_state() != State::Received; ++i) {
        if (task.pass_state() == State::Passed && !measured) {
          measured = true;
          const sim2d::BallState& b = task.state().ball;
          out.speed_mps = std::hypot(b.vx_mps, b.vy_mps);
          out.angle_deg = std::atan2(std::abs(b.vy_mps), std::abs(b.vx_mps)) * 180 / M_PI;
        }
        r = task.step(hold());
      }
      out.blocked += task.pass_state() == State::Blocked;
      out.received += task.pass_state() == State::Received;
    }
    return out;
  };
  for (double power : {0.5, 0.65, 1.0}) EXPECT_EQ(kick(power, false).blocked, 4) << power;
  const Outcome half = kick(0.5, true), fast = kick(0.65, true);
  EXPECT_EQ(half.blocked, 4);
  EXPECT_EQ(fast.received, 4);
  EXPECT_NEAR(half.speed_mps, 2.5, 0.1);
  EXPECT_NEAR(half.angle_deg, 16, 2);
  EXPECT_NEAR(fast.speed_mps, 3.4, 0.1);
  EXPECT_NEAR(fast.angle_deg, 18, 2);
}

TEST(ForwardPass, TheStepLimitIsATimeout) {
  ForwardPassTask::Config c = config(0);
  c.max_steps = 3;
  ForwardPassTask task(model(), c);
  task.reset(8);
  StepResult last;
  int steps = 0;
  EXPECT_EQ(run_out(task, &last, &steps), 0.0);
  EXPECT_TRUE(last.truncated);
  EXPECT_FALSE(last.terminal);
  EXPECT_EQ(steps, 3);
  EXPECT_EQ(metric(task, "timeout"), 1.0);
  EXPECT_EQ(ForwardPassTask::Config{}.max_steps, 800);
}

TEST(ForwardPass, TheDiagramIsTheTableTheTaskRuns) {
  const std::string dot = ForwardPassTask::diagram();
  EXPECT_EQ(dot.rfind("digraph forward_pass {", 0), 0u);
  size_t arrows = 0;
  for (size_t at = dot.find("->"); at != std::string::npos; at = dot.find("->", at + 2)) ++arrows;
  EXPECT_EQ(arrows, ForwardPassTask::transitions().size());
  EXPECT_NE(dot.find("passed -> blocked [label=\"opponent touches the ball (-1)\"]"),
            std::string::npos);
  EXPECT_NE(dot.find("received -> caught [label=\"held for the catch time (+3)\"]"),
            std::string::npos);
  EXPECT_NE(dot.find("start [style=\"rounded,dotted\"]"), std::string::npos);
  // Every state but the initial and the intermediate ones is terminal, and only those have
  // transitions out.
  for (const auto& t : ForwardPassTask::transitions())
    EXPECT_FALSE(ForwardPassTask::terminal(t.from));
}

TEST(ForwardPass, MirroredSidesGiveTheSameObservations) {
  for (int lesson : {1, 4}) {
    ForwardPassTask::Config home_config = config(lesson), away_config = config(lesson);
    away_config.side = 1;
    ForwardPassTask home(model(), home_config), away(model(), away_config);
    home.reset(9);
    away.reset(9);
    EXPECT_EQ(home.opponent_name(), away.opponent_name());
    std::mt19937 rng(9);
    std::vector<float> oh(home.observation_size()), oa(away.observation_size());
    for (int step = 0; step < 5; ++step) {
      home.observe(oh.data());
      away.observe(oa.data());
      for (size_t i = 0; i < oh.size(); ++i)
        EXPECT_NEAR(oh[i], oa[i], 1e-4) << "lesson " << lesson << " step " << step << " " << i;
      Action a{{}, {}};
      for (int k = 0; k < 4; ++k) a.discrete.push_back(int(rng() % 3));
      const StepResult rh = home.step(a), ra = away.step(a);
      EXPECT_EQ(rh.reward, ra.reward);
      if (rh.terminal || ra.terminal) break;
    }
  }
}

TEST(ForwardPass, TheSameSeedGivesTheSameEpisode) {
  auto run = [](uint64_t seed) {
    ForwardPassTask task(model(), config(4, true));
    task.reset(seed);
    std::mt19937 rng(seed);
    std::vector<float> trace, obs(task.observation_size());
    for (int i = 0; i < 300; ++i) {
      Action a{{}, {}};
      for (int k = 0; k < 4; ++k) a.discrete.push_back(int(rng() % 3));
      const StepResult r = task.step(a);
      task.observe(obs.data());
      trace.insert(trace.end(), obs.begin(), obs.end());
      trace.push_back(static_cast<float>(r.reward));
      if (r.terminal || r.truncated) break;
    }
    return trace;
  };
  EXPECT_EQ(run(41), run(41));
  EXPECT_NE(run(41), run(42));
}

TEST(ForwardPass, MakeTaskBuildsTheTasksFromATrainingFile) {
  Hyperparameters hp;
  hp.task = "forward_pass";
  hp.opponent = "deceptive";
  hp.lesson = 4;
  hp.reward_shaping = true;
  hp.pass_rewards.missed_catch = -1.25;
  std::unique_ptr<Task> task = make_task(hp, model(), 1);
  EXPECT_EQ(task->name(), "forward_pass");
  EXPECT_EQ(dynamic_cast<ForwardPassTask&>(*task).rewards(), hp.pass_rewards);
  EXPECT_EQ(task->side(), 1);
  EXPECT_EQ(task->lesson(), 4);
  task->reset(1);
  EXPECT_EQ(dynamic_cast<ForwardPassTask&>(*task).opponent_name(), "deceptive");
  EXPECT_EQ(task->layout().rods, (std::vector<ObservedRod>{{false, control::Role::Midfield},
                                                           {false, control::Role::Attack},
                                                           {true, control::Role::Midfield}}));
  // A lesson set later takes effect at the next reset.
  task->set_lesson(0);
  EXPECT_EQ(dynamic_cast<ForwardPassTask&>(*task).opponent_name(), "deceptive");
  task->reset(2);
  EXPECT_EQ(dynamic_cast<ForwardPassTask&>(*task).opponent_name(), "none");
  hp.task = "dribble";
  hp.lesson = 2;
  task = make_task(hp, model());
  EXPECT_EQ(task->name(), "dribble");
  EXPECT_EQ(task->lesson(), 2);
  EXPECT_EQ(task->layout().extra, DribbleTask::kPairs);
}

// Random actions: mean return per lesson, recorded as test properties (the returns PPO starts
// from). The quick version only checks that rewards happen; the full one (200 episodes per
// lesson, a minute or so) runs with --gtest_also_run_disabled_tests.
template <class T>
void random_returns(int episodes, bool check) {
  for (int lesson = 0; lesson < T::kLessons; ++lesson) {
    typename T::Config c;
    c.lesson = lesson;
    T task(model(), c);
    std::mt19937 rng(lesson);
    double sum = 0;
    int nonzero = 0;
    std::map<std::string, double> metric_sums;
    for (int e = 0; e < episodes; ++e) {
      task.reset(1000 + e);
      double ret = 0;
      bool rewarded = false;  // some decision paid (a pass's +1 and a miss's -2 can sum to 0)
      StepResult r;
      while (!r.terminal && !r.truncated) {
        Action a;
        for (int k = 0; k < 2 * task.controlled_rods(); ++k) a.discrete.push_back(int(rng() % 3));
        r = task.step(a);
        ret += r.reward;
        rewarded = rewarded || r.reward != 0;
      }
      sum += ret;
      nonzero += rewarded;
      const auto names = task.metric_names();
      const auto values = task.metrics();
      for (size_t i = 0; i < names.size(); ++i) metric_sums[names[i]] += values[i];
    }
    const std::string key = task.name() + "_lesson" + std::to_string(lesson);
    ::testing::Test::RecordProperty(key + "_mean_return", std::to_string(sum / episodes));
    std::string summary;
    for (const auto& [name, value] : metric_sums)
      summary += name + "=" + std::to_string(value / episodes) + " ";
    ::testing::Test::RecordProperty(key + "_mean_metrics", summary);
    std::printf("%s: mean return %.3f over %d episodes, %d rewarded; %s\n", key.c_str(),
                sum / episodes, episodes, nonzero, summary.c_str());
    if (check) {
      EXPECT_GT(nonzero, 0) << key;
    }
  }
}

TEST(RandomPolicy, SometimesEarnsRewards) {
  random_returns<DribbleTask>(10, false);
  random_returns<ForwardPassTask>(10, true);
}

TEST(RandomPolicy, DISABLED_MeanReturns) {
  random_returns<DribbleTask>(200, false);
  random_returns<ForwardPassTask>(200, false);
}

}  // namespace
}  // namespace foos::learning

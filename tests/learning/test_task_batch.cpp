// A batch of tick-tack tables: deterministic whatever the thread count, finished episodes reset
// at once and reported.
#include <gtest/gtest.h>

#include "foos/learning/task_batch.h"
#include "foos/sim2d/frames.h"

namespace foos::learning {
namespace {

TaskBatch::Factory tick_tack(int max_steps) {
  static const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  return [max_steps](int) {
    TickTackTask::Config c;
    c.max_steps = max_steps;
    return std::make_unique<TickTackTask>(model, c);
  };
}

// Random discrete actions from a fixed seed, the same for every run.
std::vector<Action> actions(int n, int step) {
  std::vector<Action> a(n);
  for (int i = 0; i < n; ++i) a[i].discrete = {(i * 7 + step * 3) % 3, (i * 5 + step) % 3};
  return a;
}

std::vector<float> run(int threads, int steps, std::vector<EpisodeEnd>* ended) {
  TaskBatch batch(8, tick_tack(500), 42, threads);
  std::vector<float> obs, rewards, trace;
  std::vector<uint8_t> term, trunc;
  batch.reset(obs);
  for (int s = 0; s < steps; ++s) {
    batch.step(actions(batch.size(), s), obs, rewards, term, trunc, *ended);
    trace.insert(trace.end(), obs.begin(), obs.end());
    trace.insert(trace.end(), rewards.begin(), rewards.end());
  }
  return trace;
}

TEST(TaskBatch, OneAndTwoThreadsGiveTheSameTrajectories) {
  std::vector<EpisodeEnd> e1, e2;
  const std::vector<float> a = run(1, 60, &e1), b = run(2, 60, &e2);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << i;
  ASSERT_EQ(e1.size(), e2.size());
  EXPECT_GT(e1.size(), 0u);  // random actions lose the ball now and then
}

TEST(TaskBatch, FinishedEpisodesAreResetAndReported) {
  TaskBatch batch(4, tick_tack(3), 7, 2);
  std::vector<float> obs, rewards;
  std::vector<uint8_t> term, trunc;
  std::vector<EpisodeEnd> ended;
  batch.reset(obs);
  // Lift the rods: no contact, the ball stays, every episode runs to the 3-step limit.
  for (int i = 0; i < batch.size(); ++i) {
    auto& t = static_cast<TickTackTask&>(batch.task(i));
    sim2d::place_rod(t.model(), t.mutable_state(), sim2d::rod_of(0, sim2d::Role::Midfield), 0.0,
                     1.57);
  }
  const std::vector<Action> hold(batch.size(), Action{{1, 1}, {}});
  for (int s = 0; s < 3; ++s) batch.step(hold, obs, rewards, term, trunc, ended);
  int truncated = 0;
  for (const EpisodeEnd& e : ended) {
    if (e.truncated) {
      ++truncated;
      EXPECT_EQ(e.length, 3);
    }
  }
  EXPECT_GT(truncated, 0);
  // After the reset a table starts a new episode: its step count is 0.
  for (const EpisodeEnd& e : ended)
    EXPECT_EQ(static_cast<TickTackTask&>(batch.task(e.table)).steps(), 0);
}

}  // namespace
}  // namespace foos::learning

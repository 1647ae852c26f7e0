// The trained policies shipped in learning/policies/ (what foos-agent and the cluster files play
// by default): each loads, fits the task it names, and still plays as well as it did when it was
// committed. A change of the physics, the control or the observation that breaks a policy shows
// here, not only in a user's video. The measured values are `foos eval POLICY --episodes 100
// --seed 1000000 [--lesson L]` at the commit that shipped the policy; a test fails below half.
#include <gtest/gtest.h>

#include <filesystem>
#include <numeric>

#include "foos/learning/checkpoint.h"
#include "foos/learning/policy_runner.h"
#include "foos/learning/task_factory.h"

namespace foos::learning {
namespace {

const std::string kDir = std::string(FOOS_SOURCE_DIR) + "/learning/policies/";

struct Shipped {
  const char* file;
  int lesson;
  const char* metric;  // a task metric, or "return"
  double measured;     // its mean over the 100 episodes when committed
};

const Shipped kShipped[] = {
    {"tick_tack_discrete.pb", 0, "tick_tacks", 85.11},
    {"tick_tack_pid.pb", 0, "tick_tacks", 6.73},
    {"dribble_discrete.pb", 2, "dribbles", 1.22},
    {"forward_pass_discrete.pb", 4, "success", 0.78},
};

void PrintTo(const Shipped& s, std::ostream* os) { *os << s.file; }

std::unique_ptr<Task> task_for(const Policy& p, int lesson) {
  static const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  Hyperparameters hp = task_settings_of(p);
  hp.lesson = lesson;
  auto t = make_task(hp, model);
  t->set_lesson(lesson);
  return t;
}

TEST(ShippedPolicies, EveryFileLoadsAndFitsItsTask) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kDir)) {
    if (entry.path().extension() != ".pb") continue;
    ++files;
    const Policy p = load_policy(entry.path().string());
    const PolicyRunner runner(p);
    const auto task = task_for(p, 0);
    EXPECT_EQ(task->observation_size(), runner.observation_size()) << entry.path();
    EXPECT_EQ(task->controlled_rods(), runner.rods()) << entry.path();
    EXPECT_EQ(task->action_space(), runner.action_space()) << entry.path();
    EXPECT_EQ(task->discrete_power(), p.discrete_power) << entry.path();
    bool listed = false;
    for (const Shipped& s : kShipped) listed |= entry.path().filename() == s.file;
    EXPECT_TRUE(listed) << entry.path() << ": add it to kShipped with its measured value";
  }
  EXPECT_GE(files, 3);
}

class ShippedPolicy : public ::testing::TestWithParam<Shipped> {};

TEST_P(ShippedPolicy, PlaysAsWellAsWhenCommitted) {
  const Shipped& s = GetParam();
  const Policy p = load_policy(kDir + s.file);
  PolicyRunner runner(p);
  const auto task = task_for(p, s.lesson);
  const auto names = task->metric_names();
  const auto column = std::find(names.begin(), names.end(), std::string(s.metric));
  std::vector<float> obs(task->observation_size());
  double sum = 0;
  for (int e = 0; e < 100; ++e) {
    task->reset(1000000 + e);
    double ret = 0;
    for (int t = 0; t < 100000; ++t) {
      task->observe(obs.data());
      const StepResult r = task->step(runner.act(obs, true));
      ret += r.reward;
      if (r.terminal || r.truncated) break;
    }
    sum += column == names.end() ? ret : task->metrics()[column - names.begin()];
  }
  const double mean = sum / 100;
  // The same episodes as foos eval's: the same value up to the summation order.
  EXPECT_GT(mean, 0.5 * s.measured) << s.file << " " << s.metric << ": committed with "
                                    << s.measured;
  RecordProperty("mean", std::to_string(mean));
}

INSTANTIATE_TEST_SUITE_P(Files, ShippedPolicy, ::testing::ValuesIn(kShipped),
                         [](const auto& info) {
                           std::string n = info.param.file;
                           n = n.substr(0, n.find('.'));
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

}  // namespace
}  // namespace foos::learning

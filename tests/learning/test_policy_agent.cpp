// foos-agent's decisions without the bus (learning::PolicyAgent), with the shipped tick-tack
// policy: it acts on its task's rods; with reset_episodes the first decision, the episode's time
// up and the task's own end ask for a reset to the task's next episode start and hold; an
// observation the policy refuses holds with the reason; a policy that does not fit its task, or
// extra inputs of the wrong size, are refused.
#include <gtest/gtest.h>

#include <cmath>

#include "foos/learning/hyperparameters.h"
#include "foos/learning/policy_agent.h"
#include "foos/learning/task_factory.h"

namespace foos::learning {
namespace {

const std::string kPolicy =
    std::string(FOOS_SOURCE_DIR) + "/learning/policies/tick_tack_discrete.pb";

class PolicyAgentTest : public ::testing::Test {
 protected:
  sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  PolicyAgent agent(const PolicyAgentConfig& c) {
    PolicyRunner runner = PolicyRunner::load(kPolicy, 1);
    return PolicyAgent(std::move(runner), make_task(task_settings_of(runner.policy()), model, 0),
                       c);
  }
  // The ball at the midfield's feet, at rest: a view a tick-tack episode can start from.
  control::PlayerView view(double t) {
    control::PlayerView v;
    v.time_s = t;
    v.ball = {true, -0.07, 0.02, 0.0, 0.0};
    return v;
  }
};

TEST_F(PolicyAgentTest, ActsOnItsTasksRodsFromTheFirstDecision) {
  PolicyAgent a = agent({});
  int moved = 0;
  for (int k = 0; k < 20; ++k) {
    const PolicyAgent::Decision d = a.decide(0.02 * k, view(0.02 * k), {});
    ASSERT_EQ(d.commands.size(), a.roles().size());
    ASSERT_TRUE(d.action.has_value());
    EXPECT_FALSE(d.reset.has_value());
    EXPECT_TRUE(d.refused.empty());
    EXPECT_EQ(d.commands[0].mode, control::Mode::Discrete);
    moved += d.commands[0].lateral != 0 || d.commands[0].rotary != 0;
  }
  EXPECT_GT(moved, 0);
  EXPECT_EQ(a.decisions(), 20u);
  EXPECT_EQ(a.observation().size(), static_cast<size_t>(a.runner().observation_size()));
}

TEST_F(PolicyAgentTest, EpisodesAskForAResetAtTheStartAndWhenTheirTimeIsUp) {
  PolicyAgentConfig c;
  c.reset_episodes = true;
  c.episode_s = 0.1;  // 5 decisions
  PolicyAgent a = agent(c);
  PolicyAgent::Decision d = a.decide(0.0, view(0.0), {});
  ASSERT_TRUE(d.reset.has_value());  // the first decision: the task's episode start
  EXPECT_FALSE(d.action.has_value());
  for (const control::RodCommand& r : d.commands) EXPECT_EQ(r.mode, control::Mode::Hold);
  EXPECT_EQ(a.episodes(), 1u);
  a.reset_arrived(0.02);
  for (int k = 1; k <= 5; ++k) {
    d = a.decide(0.02 + 0.02 * (k - 1), view(0.02 * k), {});
    EXPECT_TRUE(d.action.has_value()) << k;
    EXPECT_FALSE(d.reset.has_value()) << k;
  }
  d = a.decide(0.12, view(0.12), {});  // 0.1 s after the reset came in
  EXPECT_TRUE(d.reset.has_value());
  EXPECT_EQ(a.episodes(), 2u);
  EXPECT_EQ(a.decisions(), 5u);
}

TEST_F(PolicyAgentTest, AnObservationThePolicyRefusesHoldsWithTheReason) {
  PolicyAgent a = agent({});
  control::PlayerView v = view(0);
  v.ball.x_m = std::nan("");
  const PolicyAgent::Decision d = a.decide(0, v, {});
  EXPECT_FALSE(d.action.has_value());
  EXPECT_FALSE(d.refused.empty());
  for (const control::RodCommand& r : d.commands) EXPECT_EQ(r.mode, control::Mode::Hold);
}

TEST_F(PolicyAgentTest, APolicyThatDoesNotFitItsTaskIsRefused) {
  PolicyRunner runner = PolicyRunner::load(kPolicy, 1);
  Hyperparameters hp = task_settings_of(runner.policy());
  hp.task = "forward_pass";
  try {
    PolicyAgent(std::move(runner), make_task(hp, model, 0), {});
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the policy takes"), std::string::npos) << e.what();
  }
  PolicyAgentConfig c;
  c.extra = {1.0f, 2.0f, 3.0f};  // tick-tack takes none
  EXPECT_THROW(agent(c), std::invalid_argument);
}

}  // namespace
}  // namespace foos::learning

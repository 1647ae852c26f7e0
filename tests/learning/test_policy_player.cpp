// A trained policy as a player ("policy:PATH"): it plays its task's rods from the view, holds
// the others, is refused naming the file when the file is not a policy, and serves as the
// forward pass's opponent from a training file's foos.opponent.
#include <gtest/gtest.h>

#include "foos/learning/hyperparameters.h"
#include "foos/learning/policy_player.h"

namespace foos::learning {
namespace {

const std::string kDir = std::string(FOOS_SOURCE_DIR) + "/learning/policies/";

TEST(PolicyPlayer, PlaysItsTasksRodsAndHoldsTheOthers) {
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  auto p = player_registry().make("policy:" + kDir + "tick_tack_discrete.pb",
                                  {&model, 1, control::Role::Midfield});
  p->reset(5);
  control::PlayerView v;
  v.ball = {true, -0.07, 0.02, 0.0, 0.0};
  int moved = 0;
  for (int k = 0; k < 20; ++k) {
    v.time_s = 0.02 * k;
    const auto c = p->decide(v);
    for (int r : {0, 1, 3}) EXPECT_EQ(c[r].mode, control::Mode::Hold) << r;
    EXPECT_EQ(c[2].mode, control::Mode::Discrete);  // tick-tack's midfield
    moved += c[2].lateral != 0 || c[2].rotary != 0;
  }
  EXPECT_GT(moved, 0);
}

TEST(PolicyPlayer, AFileThatIsNoPolicyIsRefusedByName) {
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  try {
    player_registry().make("policy:/nonexistent/p.pb", {&model, 0, control::Role::Midfield});
    FAIL() << "accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/p.pb"), std::string::npos) << e.what();
  }
  EXPECT_THROW(player_registry().make("policy", {&model, 0, control::Role::Midfield}),
               std::invalid_argument);
}

TEST(PolicyPlayer, ATrainingFileNamesAnyPlayerAsTheOpponent) {
  EXPECT_FALSE(opponent_problem("all"));
  EXPECT_FALSE(opponent_problem("tracking:max_speed_mps=1.5"));
  EXPECT_FALSE(opponent_problem("policy:" + kDir + "tick_tack_discrete.pb"));
  const auto bad = opponent_problem("tracking:speed=1");
  ASSERT_TRUE(bad);
  EXPECT_NE(bad->find("unknown parameter 'speed'"), std::string::npos) << *bad;
}

}  // namespace
}  // namespace foos::learning

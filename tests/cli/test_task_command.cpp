// `foos task`: each task's observation size and metrics as the task itself reports them, the
// forward pass's state machine as DOT with every state, and an unknown task refused.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

namespace {

int run(const std::string& args, std::string* output) {
  FILE* p = popen((std::string(FOOS_BIN_DIR) + "/foos task " + args + " 2>&1").c_str(), "r");
  char buf[512];
  while (p && fgets(buf, sizeof buf, p)) *output += buf;
  const int status = p ? pclose(p) : -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(TaskCommand, SaysWhatEachTaskObservesAndMeasures) {
  const struct {
    const char* name;
    const char* observation;
    const char* metric;
  } tasks[] = {{"tick_tack", "observation: 12 floats", "tick_tacks"},
               {"dribble", "observation: 16 floats", "dribbles"},
               {"forward_pass", "observation: 24 floats", "missed_catch"}};
  for (const auto& t : tasks) {
    std::string out;
    ASSERT_EQ(run(t.name, &out), 0) << out;
    EXPECT_NE(out.find(t.observation), std::string::npos) << out;
    EXPECT_NE(out.find(t.metric), std::string::npos) << out;
  }
}

TEST(TaskCommand, PrintsTheForwardPassStateMachineAsDot) {
  std::string out;
  ASSERT_EQ(run("forward_pass --diagram", &out), 0) << out;
  EXPECT_EQ(out.rfind("digraph forward_pass {", 0), 0u) << out;
  for (const char* state :
       {"start", "passed", "received", "caught", "blocked", "missed_catch", "lost", "timeout"})
    EXPECT_NE(out.find(std::string("  ") + state), std::string::npos) << state;
  EXPECT_NE(out.find("received -> caught"), std::string::npos) << out;
}

// With a training file, the diagram shows its foos.pass_rewards; a bad one is refused by key.
TEST(TaskCommand, TheDiagramShowsATrainingFilesRewards) {
  const std::string dir = ::testing::TempDir();
  const std::string good = dir + "rewards-" + std::to_string(getpid()) + ".yaml";
  const std::string bad = dir + "bad-rewards-" + std::to_string(getpid()) + ".yaml";
  std::ofstream(good) << "behaviors:\n  fp:\nfoos: {task: forward_pass, pass_rewards: "
                         "{missed_catch: -1.5}}\n";
  std::ofstream(bad) << "behaviors:\n  fp:\nfoos: {pass_rewards: {caught: .nan}}\n";
  std::string out, refused;
  ASSERT_EQ(run("forward_pass --diagram --config " + good, &out), 0) << out;
  EXPECT_NE(out.find("received -> missed_catch [label=\"ball left the receiver (-1.5)\"]"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("received -> caught [label=\"held for the catch time (+3)\"]"),
            std::string::npos)
      << out;
  EXPECT_EQ(run("forward_pass --diagram --config " + bad, &refused), 2) << refused;
  EXPECT_NE(refused.find("foos.pass_rewards.caught"), std::string::npos) << refused;
  std::remove(good.c_str());
  std::remove(bad.c_str());
}

TEST(TaskCommand, RefusesAnUnknownTask) {
  std::string out;
  EXPECT_EQ(run("juggling", &out), 2) << out;
  EXPECT_NE(out.find("juggling"), std::string::npos) << out;
}

}  // namespace

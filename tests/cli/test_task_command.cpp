// `foos task`: each task's observation size and metrics as the task itself reports them, the
// forward pass's state machine as DOT with every state, and an unknown task refused.
#include <gtest/gtest.h>
#include <sys/wait.h>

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

TEST(TaskCommand, RefusesAnUnknownTask) {
  std::string out;
  EXPECT_EQ(run("juggling", &out), 2) << out;
  EXPECT_NE(out.find("juggling"), std::string::npos) << out;
}

}  // namespace

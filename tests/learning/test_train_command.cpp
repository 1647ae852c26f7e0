// `foos train` on a tiny budget: it writes the policy, the CSV log and the learning curve; a
// malformed training file is refused with its key path.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>

#include "foos/learning/checkpoint.h"

namespace foos::learning {
namespace {

int run(const std::string& args, std::string* output) {
  FILE* p = popen((std::string(FOOS_BIN_DIR) + "/foos " + args + " 2>&1").c_str(), "r");
  char buf[512];
  while (p && fgets(buf, sizeof buf, p)) *output += buf;
  const int status = p ? pclose(p) : -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

const char* kTiny = R"(behaviors:
  tiny:
    trainer_type: ppo
    hyperparameters: {batch_size: 256, buffer_size: 512, num_epoch: 2}
    network_settings: {hidden_units: 16, num_layers: 2, normalize: true}
    max_steps: 2048
    summary_freq: 512
    checkpoint_interval: 1024
foos: {task: tick_tack, action_space: discrete, num_envs: 8, threads: 2, seed: 3}
)";

TEST(TrainCommand, WritesThePolicyTheLogAndTheCurve) {
  const std::string dir = ::testing::TempDir() + "train-" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::string out;
  ASSERT_EQ(run("train " + write(dir + "/tiny.yaml", kTiny) + " --out " + dir + "/r -q", &out), 0)
      << out;
  const Policy p = load_policy(dir + "/r/policy.pb");
  EXPECT_EQ(p.task, "tick_tack");
  EXPECT_EQ(p.observation_size, 12);
  EXPECT_EQ(p.discrete_branches, std::vector<int>({3, 3}));
  EXPECT_EQ(p.normalizer.mean.size(), 12u);
  std::ifstream csv(dir + "/r/progress.csv");
  int lines = 0;
  for (std::string l; std::getline(csv, l);) ++lines;
  EXPECT_EQ(lines, 1 + 4);  // header + a row every 512 of 2048 steps
  EXPECT_TRUE(std::filesystem::exists(dir + "/r/learning_curve.png"));
}

TEST(TrainCommand, MalformedFileIsRefusedWithTheKeyPath) {
  const std::string dir = ::testing::TempDir() + "train-bad-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  std::string text = kTiny;
  text.replace(text.find("num_epoch: 2"), 12, "num_epochs: 2");
  std::string out;
  EXPECT_EQ(run("train " + write(dir + "/bad.yaml", text) + " -q", &out), 2) << out;
  EXPECT_NE(out.find("behaviors.tiny.hyperparameters.num_epochs"), std::string::npos) << out;
}

}  // namespace
}  // namespace foos::learning

// `foos train` on a tiny budget: it writes the policy, the CSV log, the learning curve and
// checkpoints; a run killed mid-way resumes from its last checkpoint (--resume); a folder that
// holds a run is refused without --resume; a malformed training file is refused with its key path.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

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
  // Checkpoints at 1024 and 2048 (the end), the latest also as checkpoint.pb.
  EXPECT_TRUE(std::filesystem::exists(dir + "/r/checkpoint-1024.pb"));
  EXPECT_EQ(load_checkpoint(dir + "/r/checkpoint.pb").steps, 2048u);
  EXPECT_EQ(load_checkpoint(dir + "/r/checkpoint-2048.pb").updates, 4u);

  // The folder holds a run: without --resume (or --force) it is refused.
  out.clear();
  EXPECT_EQ(run("train " + dir + "/tiny.yaml --out " + dir + "/r -q", &out), 2) << out;
  EXPECT_NE(out.find("pass --resume"), std::string::npos) << out;
  EXPECT_NE(out.find("choose another --out"), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(run("train " + dir + "/tiny.yaml --out " + dir + "/r -q --force", &out), 0) << out;
}

struct Row {
  long long steps;
  int lesson;
};
std::vector<Row> read_rows(const std::string& csv_path, std::string* header) {
  std::ifstream csv(csv_path);
  std::getline(csv, *header);
  std::vector<Row> rows;
  for (std::string l; std::getline(csv, l);) {
    std::stringstream fields(l);
    std::vector<std::string> f;
    for (std::string x; std::getline(fields, x, ',');) f.push_back(x);
    rows.push_back({std::stoll(f.at(0)), std::stoi(f.at(3))});
  }
  return rows;
}

// The run is killed (SIGKILL) once its first checkpoint is on disk, then resumed: it goes on
// from the checkpoint's step count to max_steps, and the log has every summary row once.
TEST(TrainCommand, KilledRunResumesFromItsLastCheckpoint) {
  const std::string dir = ::testing::TempDir() + "train-resume-" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::string text = kTiny;
  text.replace(text.find("max_steps: 2048"), 15, "max_steps: 24576");
  const std::string cfg = write(dir + "/tiny.yaml", text);
  const std::string r = dir + "/r";

  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    const std::string foos = std::string(FOOS_BIN_DIR) + "/foos";
    execl(foos.c_str(), foos.c_str(), "train", cfg.c_str(), "--out", r.c_str(), "-q",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!std::filesystem::exists(r + "/checkpoint.pb") &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it was killed";
  const Checkpoint at_kill = load_checkpoint(r + "/checkpoint.pb");
  ASSERT_LT(at_kill.steps, 24576u);
  ASSERT_EQ(at_kill.steps % 1024, 0u);

  std::string out;
  ASSERT_EQ(run("train " + cfg + " --out " + r + " -q --resume", &out), 0) << out;
  EXPECT_NE(out.find("resuming " + r + "/checkpoint.pb at step " + std::to_string(at_kill.steps)),
            std::string::npos)
      << out;
  const Checkpoint final = load_checkpoint(r + "/checkpoint.pb");
  EXPECT_EQ(final.steps, 24576u);
  EXPECT_EQ(final.updates, 24576u / 512);
  EXPECT_GE(final.wall_time_s, at_kill.wall_time_s);
  // keep_checkpoints (5) numbered files at most; the last is the end.
  int numbered = 0;
  for (const auto& e : std::filesystem::directory_iterator(r))
    numbered += e.path().filename().string().rfind("checkpoint-", 0) == 0;
  EXPECT_LE(numbered, 5);
  EXPECT_TRUE(std::filesystem::exists(r + "/checkpoint-24576.pb"));
  EXPECT_EQ(load_policy(r + "/policy.pb"), final.policy);

  std::string header;
  const std::vector<Row> rows = read_rows(r + "/progress.csv", &header);
  EXPECT_NE(header.find(",lesson,"), std::string::npos) << header;
  EXPECT_NE(header.find(",tick_tacks"), std::string::npos) << header;
  ASSERT_FALSE(rows.empty());
  EXPECT_LE(rows.front().steps, 512);
  EXPECT_EQ(rows.back().steps, 24576);
  for (size_t i = 1; i < rows.size(); ++i) {
    EXPECT_GT(rows[i].steps, rows[i - 1].steps) << "row " << i;
    EXPECT_LE(rows[i].steps - rows[i - 1].steps, 512) << "row " << i;
  }
  EXPECT_EQ(rows.size(), 24576u / 512);

  // Resuming a finished run trains nothing more.
  out.clear();
  ASSERT_EQ(run("train " + cfg + " --out " + r + " -q --resume", &out), 0) << out;
  EXPECT_EQ(load_checkpoint(r + "/checkpoint.pb").steps, 24576u);
  EXPECT_EQ(read_rows(r + "/progress.csv", &header).size(), rows.size());
}

TEST(TrainCommand, ResumeNeedsACheckpointAndTheSameShapes) {
  const std::string dir = ::testing::TempDir() + "train-shapes-" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::string out;
  EXPECT_EQ(
      run("train " + write(dir + "/tiny.yaml", kTiny) + " --out " + dir + "/r -q --resume", &out),
      2)
      << out;
  EXPECT_NE(out.find("no checkpoint to resume from"), std::string::npos) << out;
  out.clear();
  std::string text = kTiny;
  text.replace(text.find("max_steps: 2048"), 15, "max_steps: 512");
  ASSERT_EQ(run("train " + write(dir + "/tiny.yaml", text) + " --out " + dir + "/r -q", &out), 0)
      << out;
  text.replace(text.find("hidden_units: 16"), 16, "hidden_units: 32");
  out.clear();
  EXPECT_EQ(
      run("train " + write(dir + "/wide.yaml", text) + " --out " + dir + "/r -q --resume", &out), 2)
      << out;
  EXPECT_NE(out.find("cannot resume"), std::string::npos) << out;
  EXPECT_NE(out.find("hidden_units"), std::string::npos) << out;
}

// A curriculum whose first lesson's gate opens at once (progress > 0 after one episode) moves to
// the next lesson: the log says so and the checkpoint keeps the lesson. tick_tack has one lesson,
// so both lessons play its lesson 0; the curriculum's position is what moves.
TEST(TrainCommand, CurriculumMovesOnAndIsLoggedAndCheckpointed) {
  const std::string dir = ::testing::TempDir() + "train-curriculum-" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::string text = kTiny;
  text += R"(environment_parameters:
  lesson:
    curriculum:
      - name: first
        completion_criteria: {measure: progress, behavior: tiny, threshold: 0.3,
                              min_lesson_length: 1}
        value: 0
      - name: second
        value: 0
)";
  std::string out;
  ASSERT_EQ(run("train " + write(dir + "/c.yaml", text) + " --out " + dir + "/r -q", &out), 0)
      << out;
  EXPECT_NE(out.find("lesson 0 -> 0 (\"second\") at step 1024: progress 0.500 > 0.300"),
            std::string::npos)
      << out;
  EXPECT_EQ(load_checkpoint(dir + "/r/checkpoint.pb").lesson, 1u);
  EXPECT_EQ(load_checkpoint(dir + "/r/checkpoint-1024.pb").lesson, 1u);

  // A lesson the task does not have is refused.
  std::string bad = text;
  bad.replace(bad.rfind("value: 0"), 8, "value: 3");
  out.clear();
  EXPECT_EQ(run("train " + write(dir + "/bad.yaml", bad) + " --out " + dir + "/r2 -q", &out), 2)
      << out;
  EXPECT_NE(out.find("environment_parameters.lesson.curriculum[1].value: the task tick_tack has 1 "
                     "lesson(s), got 3"),
            std::string::npos)
      << out;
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

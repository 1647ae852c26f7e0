// Policy and checkpoint files: bit-exact round trips, refusal of truncated, corrupted or foreign
// files with the path in the message, and atomic replacement that never tears an existing file.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "foos/learning/checkpoint.h"

namespace foos::learning {
namespace {

namespace fs = std::filesystem;

// Values that a lossy path would change: negative zero, a subnormal, NaN with a payload,
// infinities, and floats with all mantissa bits busy.
std::vector<float> tricky_floats(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<float> v(n);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t bits = rng();
    std::memcpy(&v[i], &bits, sizeof bits);
  }
  const uint32_t specials[] = {0x80000000u, 0x00000001u, 0x7fc12345u, 0x7f800000u, 0xff800000u};
  for (size_t i = 0; i < std::size(specials) && i < n; ++i)
    std::memcpy(&v[i], &specials[i], sizeof(float));
  return v;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Tick-tack's shape (12 observations; two ternary branches or two Gaussian targets), with a
// small hidden network unless asked for paper 001's 4 x 256.
Policy make_policy(ActionSpace space, int hidden = 16, int layers = 2) {
  Policy p;
  p.task = "tick_tack";
  p.action_space = space;
  p.observation_size = 12;
  const int outputs = space == ActionSpace::Discrete ? 6 : 2;
  if (space == ActionSpace::Discrete) {
    p.discrete_branches = {3, 3};
  } else {
    p.continuous_size = 2;
    p.log_std = {-0.5f, -0.0f};
  }
  std::vector<int> sizes = {12};
  for (int i = 0; i < layers; ++i) sizes.push_back(hidden);
  p.policy_network.layer_sizes = sizes;
  p.policy_network.layer_sizes.push_back(outputs);
  p.policy_network.activation = Activation::kTanh;
  p.policy_network.parameters = tricky_floats(parameter_count(p.policy_network.layer_sizes), 1);
  p.value_network.layer_sizes = sizes;
  p.value_network.layer_sizes.push_back(1);
  p.value_network.activation = Activation::kRelu;
  p.value_network.parameters = tricky_floats(parameter_count(p.value_network.layer_sizes), 2);
  p.normalizer.count = 12345.5;
  for (int i = 0; i < 12; ++i) {
    p.normalizer.mean.push_back(0.1 * i - 0.3);
    p.normalizer.var.push_back(1.0 / (i + 3));
  }
  return p;
}

Checkpoint make_checkpoint() {
  Checkpoint c;
  c.policy = make_policy(ActionSpace::Continuous);
  const size_t np = c.policy.policy_network.parameters.size() + c.policy.log_std.size();
  const size_t nv = c.policy.value_network.parameters.size();
  c.policy_adam = {tricky_floats(np, 3), tricky_floats(np, 4), 777};
  c.value_adam = {tricky_floats(nv, 5), tricky_floats(nv, 6), 778};
  c.steps = 15'000'000'123ull;
  c.episodes = 30'001;
  c.updates = 4'567;
  std::mt19937_64 rng(42);
  for (int i = 0; i < 1000; ++i) rng();
  std::ostringstream state;
  state << rng;
  c.rng_state = state.str();
  Hyperparameters hp;
  hp.behavior_name = "tick_tack_pid";
  hp.action_space = ActionSpace::Continuous;
  c.hyperparameters_yaml = to_yaml(hp);
  c.wall_time_s = 3600.25;
  return c;
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::vector<std::string> folder_entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

class CheckpointFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("foos-ckpt-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir_, ec);
  }
  // The CheckpointError message of `f`, or "" if it did not throw.
  template <typename F>
  static std::string error_of(F&& f) {
    try {
      f();
    } catch (const CheckpointError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(CheckpointFile, DiscretePolicyRoundTripIsBitExact) {
  Policy p = make_policy(ActionSpace::Discrete, 256, 4);  // paper 001's 4 x 256
  p.discrete_power = {1, 0.4};
  const std::string path = (dir_ / "tick_tack.pol").string();
  save_policy(path, p);
  const Policy q = load_policy(path);
  EXPECT_EQ(q.task, "tick_tack");
  EXPECT_EQ(q.action_space, ActionSpace::Discrete);
  EXPECT_EQ(q.observation_size, 12);
  EXPECT_EQ(q.discrete_branches, (std::vector<int>{3, 3}));
  EXPECT_EQ(q.policy_network.layer_sizes, (std::vector<int>{12, 256, 256, 256, 256, 6}));
  EXPECT_EQ(q.policy_network.activation, Activation::kTanh);
  EXPECT_EQ(q.value_network.activation, Activation::kRelu);
  EXPECT_EQ(q.policy_network.parameters.size(), 12 * 256 + 3 * 256 * 256 + 256 * 6 + 4 * 256 + 6u);
  EXPECT_TRUE(same_bits(q.policy_network.parameters, p.policy_network.parameters));
  EXPECT_TRUE(same_bits(q.value_network.parameters, p.value_network.parameters));
  EXPECT_TRUE(same_bits(q.normalizer.mean, p.normalizer.mean));
  EXPECT_TRUE(same_bits(q.normalizer.var, p.normalizer.var));
  EXPECT_EQ(q.normalizer.count, 12345.5);
  EXPECT_TRUE(q.log_std.empty());
  EXPECT_EQ(q.discrete_power, (DiscretePower{1, 0.4}));
}

TEST_F(CheckpointFile, ContinuousPolicyKeepsLogStdBits) {
  const Policy p = make_policy(ActionSpace::Continuous);
  const std::string path = (dir_ / "pid.pol").string();
  save_policy(path, p);
  const Policy q = load_policy(path);
  EXPECT_EQ(q.action_space, ActionSpace::Continuous);
  EXPECT_EQ(q.continuous_size, 2);
  EXPECT_TRUE(same_bits(q.log_std, p.log_std));  // -0.0f stays negative zero
  EXPECT_TRUE(same_bits(q.policy_network.parameters, p.policy_network.parameters));
}

TEST_F(CheckpointFile, RoundTripKeepsAdamCountersRngAndHyperparameters) {
  const Checkpoint c = make_checkpoint();
  const std::string path = (dir_ / "step_15000000123.ckpt").string();
  save_checkpoint(path, c);
  const Checkpoint d = load_checkpoint(path);
  EXPECT_TRUE(same_bits(d.policy.policy_network.parameters, c.policy.policy_network.parameters));
  EXPECT_TRUE(same_bits(d.policy_adam.m, c.policy_adam.m));
  EXPECT_TRUE(same_bits(d.policy_adam.v, c.policy_adam.v));
  EXPECT_TRUE(same_bits(d.value_adam.m, c.value_adam.m));
  EXPECT_TRUE(same_bits(d.value_adam.v, c.value_adam.v));
  EXPECT_EQ(d.policy_adam.step, 777u);
  EXPECT_EQ(d.value_adam.step, 778u);
  EXPECT_EQ(d.steps, 15'000'000'123ull);
  EXPECT_EQ(d.episodes, 30'001u);
  EXPECT_EQ(d.updates, 4'567u);
  EXPECT_EQ(d.wall_time_s, 3600.25);
  EXPECT_EQ(d.rng_state, c.rng_state);

  // The generator restored from the file continues the same sequence.
  std::mt19937_64 original(42);
  for (int i = 0; i < 1000; ++i) original();
  std::mt19937_64 restored;
  std::istringstream(d.rng_state) >> restored;
  for (int i = 0; i < 100; ++i) ASSERT_EQ(restored(), original()) << "draw " << i;

  const Hyperparameters hp = parse_hyperparameters(d.hyperparameters_yaml, "checkpoint");
  EXPECT_EQ(hp.behavior_name, "tick_tack_pid");
  EXPECT_EQ(hp.action_space, ActionSpace::Continuous);
}

TEST_F(CheckpointFile, CurriculumLessonRoundTripsAndOldFilesReadTheFirstLesson) {
  Checkpoint c = make_checkpoint();
  c.lesson = 3;
  const std::string path = (dir_ / "lesson.ckpt").string();
  save_checkpoint(path, c);
  EXPECT_EQ(load_checkpoint(path).lesson, 3u);
  // A file written before the field existed has no lesson field on disk, exactly like one of
  // lesson 0 (proto3 writes no default values): it reads back as the first lesson.
  c.lesson = 0;
  save_checkpoint(path, c);
  const auto with_zero = fs::file_size(path);
  c.lesson = 3;
  save_checkpoint(path, c);
  EXPECT_EQ(fs::file_size(path), with_zero + 2) << "tag and value of field 11 only";
  c.lesson = 0;
  save_checkpoint(path, c);
  EXPECT_EQ(load_checkpoint(path).lesson, 0u);
}

TEST_F(CheckpointFile, LoadPolicyReadsThePolicyOfACheckpoint) {
  const Checkpoint c = make_checkpoint();
  const std::string path = (dir_ / "run.ckpt").string();
  save_checkpoint(path, c);
  const Policy p = load_policy(path);
  EXPECT_TRUE(same_bits(p.policy_network.parameters, c.policy.policy_network.parameters));
  EXPECT_TRUE(same_bits(p.log_std, c.policy.log_std));
}

TEST_F(CheckpointFile, TruncatedFileIsRefusedWithItsPath) {
  const std::string path = (dir_ / "cut.ckpt").string();
  save_checkpoint(path, make_checkpoint());
  const std::string whole = read_bytes(path);
  ASSERT_GT(whole.size(), 100u);
  // Empty, inside the magic, inside the header, right after it, and one byte short.
  for (size_t keep : {size_t{0}, size_t{5}, size_t{12}, size_t{20}, size_t{21}, whole.size() / 2,
                      whole.size() - 1}) {
    SCOPED_TRACE("kept " + std::to_string(keep) + " bytes");
    write_bytes(path, whole.substr(0, keep));
    const std::string e = error_of([&] { load_checkpoint(path); });
    EXPECT_EQ(e.rfind(path + ": truncated", 0), 0u) << e;
    const std::string e2 = error_of([&] { load_policy(path); });
    EXPECT_EQ(e2.rfind(path + ": truncated", 0), 0u) << e2;
  }
}

TEST_F(CheckpointFile, CorruptedFileIsRefusedWithItsPath) {
  const std::string path = (dir_ / "flip.pol").string();
  save_policy(path, make_policy(ActionSpace::Discrete));
  const std::string whole = read_bytes(path);
  for (size_t at : {size_t{20}, whole.size() / 2, whole.size() - 1}) {
    SCOPED_TRACE("flipped byte " + std::to_string(at));
    std::string bad = whole;
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    write_bytes(path, bad);
    const std::string e = error_of([&] { load_policy(path); });
    EXPECT_EQ(e, path + ": corrupted: the payload's CRC-32 does not match");
  }
  write_bytes(path, whole + "x");
  EXPECT_EQ(error_of([&] { load_policy(path); }),
            path + ": corrupted: 1 unexpected bytes after the payload");
  write_bytes(path, whole);
  EXPECT_NO_THROW(load_policy(path));
}

TEST_F(CheckpointFile, ForeignOrNewerFilesAreRefused) {
  const std::string policy_path = (dir_ / "a.pol").string();
  save_policy(policy_path, make_policy(ActionSpace::Discrete));
  EXPECT_EQ(error_of([&] { load_checkpoint(policy_path); }),
            policy_path +
                ": not a Foos checkpoint file: it starts with 'FOOSPOL1', expected "
                "'FOOSCKP1'");

  std::string newer = read_bytes(policy_path);
  newer[7] = '2';
  write_bytes(policy_path, newer);
  EXPECT_EQ(error_of([&] { load_policy(policy_path); }),
            policy_path +
                ": file format 'FOOSPOL2' is not supported (this build reads "
                "'FOOSPOL1')");

  const std::string yaml_path = (dir_ / "train.yaml").string();
  write_bytes(yaml_path, "behaviors:\n  tick_tack:\n    max_steps: 1\n");
  const std::string e = error_of([&] { load_policy(yaml_path); });
  EXPECT_EQ(e.rfind(yaml_path + ": not a Foos policy file: it starts with 'behavior'", 0), 0u) << e;

  const std::string missing = (dir_ / "missing.pol").string();
  EXPECT_EQ(error_of([&] { load_policy(missing); }),
            missing + ": cannot open: No such file or directory");
}

TEST_F(CheckpointFile, InconsistentShapesAreRefusedBeforeWriting) {
  const std::string path = (dir_ / "bad.pol").string();
  Policy p = make_policy(ActionSpace::Discrete);
  p.policy_network.parameters.pop_back();
  const size_t need = parameter_count(p.policy_network.layer_sizes);
  EXPECT_EQ(error_of([&] { save_policy(path, p); }),
            path + ": refusing to save: policy_network.parameters: " + std::to_string(need - 1) +
                " values, the layer sizes need " + std::to_string(need));

  p = make_policy(ActionSpace::Discrete);
  p.value_network.layer_sizes.back() = 2;
  p.value_network.parameters.resize(parameter_count(p.value_network.layer_sizes));
  EXPECT_EQ(error_of([&] { save_policy(path, p); }),
            path + ": refusing to save: value_network.layer_sizes: 2 outputs, needs 1");

  p = make_policy(ActionSpace::Discrete);
  p.discrete_power.rotary = 1.5;
  EXPECT_EQ(error_of([&] { save_policy(path, p); }),
            path + ": refusing to save: discrete_rotary_power: must be in (0, 1], got 1.5");

  Checkpoint c = make_checkpoint();
  c.value_adam.v.pop_back();
  const std::string e = error_of([&] { save_checkpoint(path, c); });
  EXPECT_EQ(e.rfind(path + ": refusing to save: value_adam: m has", 0), 0u) << e;
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(folder_entries(dir_).empty());
}

TEST_F(CheckpointFile, SaveLeavesOnlyTheFileAndReplacesIt) {
  const std::string path = (dir_ / "latest.pol").string();
  const Policy first = make_policy(ActionSpace::Discrete);
  save_policy(path, first);
  Policy second = make_policy(ActionSpace::Discrete);
  second.policy_network.parameters[7] = 1.0f;
  save_policy(path, second);
  EXPECT_EQ(folder_entries(dir_), (std::vector<std::string>{"latest.pol"}));
  EXPECT_TRUE(
      same_bits(load_policy(path).policy_network.parameters, second.policy_network.parameters));
  // Readable by the services that load it, not only by the trainer's user.
  const fs::perms perms = fs::status(path).permissions();
  EXPECT_NE(perms & fs::perms::others_read, fs::perms::none);
  const std::string header = read_bytes(path).substr(0, 8);
  EXPECT_EQ(header, "FOOSPOL1");
}

TEST_F(CheckpointFile, WriterFailingMidwayLeavesTheOldFileIntact) {
  const std::string path = (dir_ / "latest.ckpt").string();
  const Checkpoint old = make_checkpoint();
  save_checkpoint(path, old);
  const std::string old_bytes = read_bytes(path);

  // A bigger network whose file cannot fit under a 4 KiB file-size limit: the write fails
  // part way, as when the disk fills up (works for root too, unlike a read-only folder).
  Checkpoint bigger = old;
  bigger.policy = make_policy(ActionSpace::Continuous, 64, 3);
  bigger.policy_adam = {};
  bigger.value_adam = {};
  bigger.steps += 1;
  rlimit saved_limit{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved_limit), 0);
  rlimit small = saved_limit;
  small.rlim_cur = 4096;
  auto* saved_handler = std::signal(SIGXFSZ, SIG_IGN);
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string e = error_of([&] { save_checkpoint(path, bigger); });
  setrlimit(RLIMIT_FSIZE, &saved_limit);
  std::signal(SIGXFSZ, saved_handler);

  EXPECT_EQ(e.rfind(path + ": cannot write: writing ", 0), 0u) << e;
  EXPECT_NE(e.find("File too large"), std::string::npos) << e;
  EXPECT_EQ(read_bytes(path), old_bytes);
  EXPECT_EQ(load_checkpoint(path).steps, old.steps);
  EXPECT_EQ(folder_entries(dir_), (std::vector<std::string>{"latest.ckpt"}));  // no temp left
}

TEST_F(CheckpointFile, MissingFolderFailsClearly) {
  // A folder that cannot exist: its parent is a regular file.
  const fs::path file = dir_ / "not_a_folder";
  write_bytes(file, "x");
  const std::string inside = (file / "policy.pol").string();
  const std::string e = error_of([&] { save_policy(inside, make_policy(ActionSpace::Discrete)); });
  EXPECT_EQ(e, inside + ": cannot write: creating a temporary file in " + file.string() +
                   ": Not a directory");
  EXPECT_EQ(folder_entries(dir_), (std::vector<std::string>{"not_a_folder"}));
}

TEST_F(CheckpointFile, ReadOnlyFolderFailsClearlyAndTouchesNothing) {
  // A read-only folder holding an older file (root ignores the permission: checked only when
  // the process is subject to it).
  const fs::path ro = dir_ / "read_only";
  fs::create_directories(ro);
  const std::string path = (ro / "latest.pol").string();
  save_policy(path, make_policy(ActionSpace::Discrete));
  const std::string before = read_bytes(path);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  if (access(ro.c_str(), W_OK) == 0) {
    fs::permissions(ro, fs::perms::owner_all);
    GTEST_SKIP() << "running with permission to write to read-only folders (root)";
  }
  Policy other = make_policy(ActionSpace::Continuous);
  const std::string e2 = error_of([&] { save_policy(path, other); });
  fs::permissions(ro, fs::perms::owner_all);
  EXPECT_EQ(e2, path + ": cannot write: creating a temporary file in " + ro.string() +
                    ": Permission denied");
  EXPECT_EQ(read_bytes(path), before);
  EXPECT_EQ(folder_entries(ro), (std::vector<std::string>{"latest.pol"}));
}

}  // namespace
}  // namespace foos::learning

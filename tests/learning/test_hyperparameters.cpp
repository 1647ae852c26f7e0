// The PPO training file: ML-Agents' defaults, the example configs, and every refusal naming its
// key path.
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <string>

#include "foos/learning/hyperparameters.h"

namespace foos::learning {
namespace {

using config::ConfigError;

// The message of the ConfigError that loading `yaml` throws, or "" if it loads.
std::string refusal(const std::string& yaml) {
  try {
    parse_hyperparameters(yaml, "test.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// A minimal file with one behavior whose body is `body` (already indented by 4).
std::string behavior(const std::string& body) {
  return "behaviors:\n  tt:\n" + body;
}

std::filesystem::path configs_dir() {
  // The test sources sit at tests/learning/ of the repository.
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "learning" /
         "configs";
}

TEST(Hyperparameters, EmptyBehaviorGetsMlAgentsDefaults) {
  const Hyperparameters hp = parse_hyperparameters("behaviors:\n  tick_tack:\n", "test.yaml");
  EXPECT_EQ(hp.behavior_name, "tick_tack");
  EXPECT_EQ(hp.batch_size, 1024);
  EXPECT_EQ(hp.buffer_size, 10240);
  EXPECT_EQ(hp.learning_rate, 3e-4);
  EXPECT_EQ(hp.learning_rate_schedule, LearningRateSchedule::kLinear);
  EXPECT_EQ(hp.beta, 5e-3);
  EXPECT_EQ(hp.epsilon, 0.2);
  EXPECT_EQ(hp.lambd, 0.95);
  EXPECT_EQ(hp.num_epoch, 3);
  EXPECT_EQ(hp.hidden_units, 128);
  EXPECT_EQ(hp.num_layers, 2);
  EXPECT_FALSE(hp.normalize);
  EXPECT_EQ(hp.gamma, 0.99);
  EXPECT_EQ(hp.strength, 1.0);
  EXPECT_EQ(hp.max_steps, 500000);
  EXPECT_EQ(hp.time_horizon, 64);
  EXPECT_EQ(hp.checkpoint_interval, 500000);
  EXPECT_EQ(hp.task, "tick_tack");
  EXPECT_EQ(hp.action_space, ActionSpace::Discrete);
  EXPECT_EQ(hp.activation, Activation::kTanh);
  EXPECT_EQ(hp.discrete_power, (DiscretePower{1, 1}));  // full power, as the paper's agents
  // Apart from the name, exactly the struct's defaults.
  Hyperparameters expected;
  expected.behavior_name = "tick_tack";
  EXPECT_EQ(hp, expected);
}

TEST(Hyperparameters, ReadsEveryKey) {
  const Hyperparameters hp = parse_hyperparameters(R"(
behaviors:
  pid:
    trainer_type: ppo
    hyperparameters: {batch_size: 256, buffer_size: 4096, learning_rate: 1.0e-4,
                      learning_rate_schedule: constant, beta: 0.01, epsilon: 0.1, lambd: 0.9,
                      num_epoch: 5}
    network_settings: {hidden_units: 64, num_layers: 3, normalize: true}
    reward_signals: {extrinsic: {gamma: 0.995, strength: 0.5}}
    max_steps: 1.0e10
    time_horizon: 32
    summary_freq: 1000
    checkpoint_interval: 2000
    keep_checkpoints: 2
foos:
  task: forward_pass
  action_space: continuous
  activation: relu
  num_envs: 8
  threads: 2
  seed: 18446744073709551615
  max_grad_norm: 1.5
  value_loss_coef: 0.25
  discrete_lateral_power: 0.75
  discrete_rotary_power: 0.4
  pass_rewards: {missed_catch: -1.5, caught: 4}
  results_dir: /tmp/runs
  log_csv: log.csv
)",
                                                   "test.yaml");
  EXPECT_EQ(hp.behavior_name, "pid");
  EXPECT_EQ(hp.batch_size, 256);
  EXPECT_EQ(hp.buffer_size, 4096);
  EXPECT_EQ(hp.learning_rate, 1e-4);
  EXPECT_EQ(hp.learning_rate_schedule, LearningRateSchedule::kConstant);
  EXPECT_EQ(hp.beta, 0.01);
  EXPECT_EQ(hp.epsilon, 0.1);
  EXPECT_EQ(hp.lambd, 0.9);
  EXPECT_EQ(hp.num_epoch, 5);
  EXPECT_EQ(hp.hidden_units, 64);
  EXPECT_EQ(hp.num_layers, 3);
  EXPECT_TRUE(hp.normalize);
  EXPECT_EQ(hp.gamma, 0.995);
  EXPECT_EQ(hp.strength, 0.5);
  EXPECT_EQ(hp.max_steps, 10000000000);  // beyond int: read exactly
  EXPECT_EQ(hp.time_horizon, 32);
  EXPECT_EQ(hp.summary_freq, 1000);
  EXPECT_EQ(hp.checkpoint_interval, 2000);
  EXPECT_EQ(hp.keep_checkpoints, 2);
  EXPECT_EQ(hp.task, "forward_pass");
  EXPECT_EQ(hp.action_space, ActionSpace::Continuous);
  EXPECT_EQ(hp.activation, Activation::kRelu);
  EXPECT_EQ(hp.num_envs, 8);
  EXPECT_EQ(hp.threads, 2);
  EXPECT_EQ(hp.seed, 18446744073709551615ull);  // all 64 bits, beyond a double's
  EXPECT_EQ(hp.max_grad_norm, 1.5);
  EXPECT_EQ(hp.value_loss_coef, 0.25);
  EXPECT_EQ(hp.discrete_power, (DiscretePower{0.75, 0.4}));
  PassRewards rewards;  // the two given, the rest their defaults
  rewards.missed_catch = -1.5;
  rewards.caught = 4;
  EXPECT_EQ(hp.pass_rewards, rewards);
  EXPECT_EQ(PassRewards{}.missed_catch, -2.0);
  EXPECT_EQ(hp.results_dir, "/tmp/runs");
  EXPECT_EQ(hp.log_csv, "log.csv");
}

TEST(Hyperparameters, ExampleConfigsLoadWithThePapersNetworks) {
  const auto dir = configs_dir();
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  int loaded = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    Hyperparameters hp;
    ASSERT_NO_THROW(hp = load_hyperparameters(entry.path().string()));
    EXPECT_EQ(hp.behavior_name, entry.path().stem().string());
    EXPECT_EQ(hp.hidden_units, 256);  // paper 001 uses 256 neurons per layer throughout
    ++loaded;
  }
  EXPECT_GE(loaded, 2);

  const Hyperparameters discrete = load_hyperparameters((dir / "tick_tack_discrete.yaml").string());
  EXPECT_EQ(discrete.num_layers, 4);
  EXPECT_EQ(discrete.max_steps, 15000000);
  EXPECT_EQ(discrete.action_space, ActionSpace::Discrete);
  const Hyperparameters pid = load_hyperparameters((dir / "tick_tack_pid.yaml").string());
  EXPECT_EQ(pid.num_layers, 4);
  EXPECT_EQ(pid.max_steps, 15000000);
  EXPECT_EQ(pid.action_space, ActionSpace::Continuous);
}

TEST(Hyperparameters, ToYamlLoadsBackToTheSameValues) {
  Hyperparameters hp;
  hp.behavior_name = "odd name: with colon";
  hp.learning_rate = 0.1 + 0.2;  // not a short decimal: needs the exact form
  hp.gamma = 0.997;
  hp.max_steps = 123456789012;
  hp.seed = 0xFFFFFFFFFFFFFFF1ull;
  hp.task = "dribble";
  hp.action_space = ActionSpace::Continuous;
  hp.activation = Activation::kRelu;
  hp.learning_rate_schedule = LearningRateSchedule::kConstant;
  hp.normalize = true;
  hp.results_dir = "runs/with space";
  hp.discrete_power = {0.3, 0.1 + 0.2};
  hp.pass_rewards = {0.5, 1.25, 3.5, -0.75, -1.5, -0.1 - 0.2};
  EXPECT_EQ(parse_hyperparameters(to_yaml(hp), "round_trip.yaml"), hp);
}

TEST(Hyperparameters, ActionsAreDescribedWithTheirPowerBelowFull) {
  EXPECT_EQ(describe_actions(ActionSpace::Discrete, {}), "discrete actions");
  EXPECT_EQ(describe_actions(ActionSpace::Discrete, {1, 0.5}),
            "discrete actions at power lateral 1, rotary 0.5");
  EXPECT_EQ(describe_actions(ActionSpace::Continuous, {1, 0.5}), "continuous actions");
}

TEST(Hyperparameters, UnknownKeyIsRefusedWithSuggestion) {
  const std::string e = refusal(behavior("    hyperparameters:\n      batch_sise: 64\n"));
  EXPECT_NE(e.find("test.yaml: behaviors.tt.hyperparameters.batch_sise: unknown key"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("did you mean 'batch_size'"), std::string::npos) << e;

  const std::string top = refusal("behaviors:\n  tt:\nenv_settings: {num_envs: 2}\n");
  EXPECT_NE(top.find("test.yaml: env_settings: unknown key"), std::string::npos) << top;
  const std::string foos = refusal("behaviors:\n  tt:\nfoos: {num_env: 2}\n");
  EXPECT_NE(foos.find("foos.num_env: unknown key (did you mean 'num_envs'?)"), std::string::npos)
      << foos;
}

TEST(Hyperparameters, WrongTypeIsRefusedWithKeyPath) {
  const std::string e = refusal(behavior("    network_settings:\n      hidden_units: lots\n"));
  EXPECT_NE(e.find("test.yaml: behaviors.tt.network_settings.hidden_units: must be a number, "
                   "got 'lots'"),
            std::string::npos)
      << e;
  const std::string frac = refusal(behavior("    hyperparameters:\n      num_epoch: 2.5\n"));
  EXPECT_NE(frac.find("behaviors.tt.hyperparameters.num_epoch: must be a whole number, got 2.5"),
            std::string::npos)
      << frac;
  const std::string flag = refusal(behavior("    network_settings:\n      normalize: maybe\n"));
  EXPECT_NE(flag.find("behaviors.tt.network_settings.normalize: must be true or false"),
            std::string::npos)
      << flag;
  const std::string map = refusal(behavior("    hyperparameters: 3\n"));
  EXPECT_NE(map.find("behaviors.tt.hyperparameters: must be a map of keys"), std::string::npos)
      << map;
  const std::string choice = refusal("behaviors:\n  tt:\nfoos: {action_space: pid}\n");
  EXPECT_NE(choice.find("foos.action_space: must be one of discrete, continuous; got 'pid'"),
            std::string::npos)
      << choice;
  const std::string trainer = refusal(behavior("    trainer_type: sac\n"));
  EXPECT_NE(trainer.find("behaviors.tt.trainer_type: must be one of ppo"), std::string::npos)
      << trainer;
}

TEST(Hyperparameters, BufferSizeMustBeAMultipleOfBatchSize) {
  const std::string e =
      refusal(behavior("    hyperparameters: {batch_size: 512, buffer_size: 3000}\n"));
  EXPECT_NE(e.find("test.yaml: behaviors.tt.hyperparameters.buffer_size: must be a multiple of "
                   "batch_size (512), got 3000"),
            std::string::npos)
      << e;
  const std::string small =
      refusal(behavior("    hyperparameters: {batch_size: 512, buffer_size: 256}\n"));
  EXPECT_NE(small.find("behaviors.tt.hyperparameters.buffer_size: must be >= batch_size (512), "
                       "got 256"),
            std::string::npos)
      << small;
  EXPECT_EQ(refusal(behavior("    hyperparameters: {batch_size: 512, buffer_size: 1536}\n")), "");
}

TEST(Hyperparameters, OutOfRangeValuesAreRefusedWithKeyPath) {
  struct Case {
    std::string yaml;
    std::string expected;
  };
  const Case cases[] = {
      {behavior("    reward_signals: {extrinsic: {gamma: 1.5}}\n"),
       "behaviors.tt.reward_signals.extrinsic.gamma: must be in (0, 1], got 1.5"},
      {behavior("    reward_signals: {extrinsic: {gamma: 0}}\n"),
       "behaviors.tt.reward_signals.extrinsic.gamma: must be in (0, 1], got 0"},
      {behavior("    hyperparameters: {lambd: -0.1}\n"),
       "behaviors.tt.hyperparameters.lambd: must be in [0, 1], got -0.1"},
      {behavior("    hyperparameters: {epsilon: 0}\n"),
       "behaviors.tt.hyperparameters.epsilon: must be in (0, 1], got 0"},
      {behavior("    hyperparameters: {learning_rate: -3.0e-4}\n"),
       "behaviors.tt.hyperparameters.learning_rate: must be in (0, 1], got -3e-04"},
      {behavior("    hyperparameters: {beta: -1}\n"),
       "behaviors.tt.hyperparameters.beta: must be in [0, 1], got -1"},
      {behavior("    hyperparameters: {num_epoch: 0}\n"),
       "behaviors.tt.hyperparameters.num_epoch: must be >= 1, got 0"},
      {behavior("    hyperparameters: {batch_size: 0}\n"),
       "behaviors.tt.hyperparameters.batch_size: must be >= 1, got 0"},
      {behavior("    network_settings: {num_layers: 0}\n"),
       "behaviors.tt.network_settings.num_layers: must be >= 1, got 0"},
      {behavior("    time_horizon: -5\n"), "behaviors.tt.time_horizon: must be >= 1, got -5"},
      {behavior("    max_steps: 0\n"), "behaviors.tt.max_steps: must be >= 1, got 0"},
      {"behaviors:\n  tt:\nfoos: {num_envs: 0}\n", "foos.num_envs: must be >= 1, got 0"},
      {"behaviors:\n  tt:\nfoos: {max_grad_norm: -1}\n", "foos.max_grad_norm: must be >= 0"},
      {"behaviors:\n  tt:\nfoos: {discrete_rotary_power: 0}\n",
       "foos.discrete_rotary_power: must be in (0, 1], got 0"},
      {"behaviors:\n  tt:\nfoos: {discrete_lateral_power: 1.5}\n",
       "foos.discrete_lateral_power: must be in (0, 1], got 1.5"},
      {"behaviors:\n  tt:\nfoos: {seed: -1}\n", "foos.seed: must be a whole number in [0, 2^64)"},
      {"behaviors:\n  tt:\nfoos: {task: juggle}\n", "foos.task: must be one of tick_tack"},
      {"behaviors:\n  tt:\nfoos: {log_csv: a/b.csv}\n", "foos.log_csv: must be a file name"},
  };
  for (const Case& c : cases) {
    const std::string e = refusal(c.yaml);
    EXPECT_NE(e.find("test.yaml: " + c.expected), std::string::npos) << "yaml:\n"
                                                                     << c.yaml << "message: " << e;
  }
}

TEST(Hyperparameters, NanAndInfinityAreRefused) {
  const std::string nan = refusal(behavior("    reward_signals: {extrinsic: {gamma: .nan}}\n"));
  EXPECT_NE(nan.find("test.yaml: behaviors.tt.reward_signals.extrinsic.gamma: must be a finite "
                     "number, got .nan"),
            std::string::npos)
      << nan;
  const std::string inf = refusal(behavior("    hyperparameters: {learning_rate: .inf}\n"));
  EXPECT_NE(inf.find("behaviors.tt.hyperparameters.learning_rate: must be a finite number"),
            std::string::npos)
      << inf;
  // A struct built in code is checked by the same rules, NaN included.
  Hyperparameters hp;
  hp.lambd = std::numeric_limits<double>::quiet_NaN();
  try {
    validate(hp, "code");
    FAIL() << "NaN lambd accepted";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "code: behaviors.foos.hyperparameters.lambd: must be in [0, 1], got nan");
  }
}

TEST(Hyperparameters, FileMustHoldExactlyOneBehavior) {
  const std::string none = refusal("foos: {num_envs: 4}\n");
  EXPECT_NE(none.find("test.yaml: behaviors: must hold exactly one behavior (one per file), got 0"),
            std::string::npos)
      << none;
  const std::string two = refusal("behaviors:\n  a:\n  b:\n");
  EXPECT_NE(two.find("behaviors: must hold exactly one behavior (one per file), got 2"),
            std::string::npos)
      << two;
}

TEST(Hyperparameters, ReadsTheCurriculumInMlAgentsFormat) {
  const Hyperparameters hp = parse_hyperparameters(R"(
behaviors:
  dribble:
    max_steps: 1000
environment_parameters:
  lesson:
    curriculum:
      - name: fixed target
        completion_criteria:
          measure: reward
          behavior: dribble
          signal_smoothing: true
          min_lesson_length: 200
          threshold: 4.5
        value: 0
      - name: second
        completion_criteria: {measure: progress, behavior: dribble, threshold: 0.6,
                              min_lesson_length: 0, signal_smoothing: false,
                              require_reset: true}
        value: 1
      - name: last
        value: 2
foos: {task: dribble, reward_shaping: true, opponent: tracking, lesson: 1}
)",
                                                   "test.yaml");
  ASSERT_EQ(hp.curriculum.size(), 3u);
  EXPECT_EQ(hp.curriculum[0].name, "fixed target");
  EXPECT_EQ(hp.curriculum[0].value, 0);
  EXPECT_EQ(hp.curriculum[0].measure, "reward");
  EXPECT_EQ(hp.curriculum[0].behavior, "dribble");
  EXPECT_EQ(hp.curriculum[0].threshold, 4.5);
  EXPECT_EQ(hp.curriculum[0].min_lesson_length, 200);
  EXPECT_TRUE(hp.curriculum[0].signal_smoothing);
  EXPECT_FALSE(hp.curriculum[0].require_reset);
  EXPECT_EQ(hp.curriculum[1].measure, "progress");
  EXPECT_EQ(hp.curriculum[1].threshold, 0.6);
  EXPECT_EQ(hp.curriculum[1].min_lesson_length, 0);
  EXPECT_FALSE(hp.curriculum[1].signal_smoothing);
  EXPECT_TRUE(hp.curriculum[1].require_reset);
  EXPECT_EQ(hp.curriculum[2].name, "last");
  EXPECT_EQ(hp.curriculum[2].value, 2);
  EXPECT_TRUE(hp.reward_shaping);
  EXPECT_EQ(hp.opponent, "tracking");
  EXPECT_EQ(hp.lesson, 1);
  EXPECT_EQ(parse_hyperparameters(to_yaml(hp), "round_trip.yaml"), hp);
}

TEST(Hyperparameters, CurriculumAndNewFoosKeysAreRefusedWithKeyPaths) {
  const std::string head =
      "behaviors:\n  tt:\nenvironment_parameters:\n  lesson:\n    curriculum:\n";
  struct Case {
    std::string yaml;
    std::string expected;
  };
  const Case cases[] = {
      {head + "      - {value: 0, completion_criteria: {threshold: 1}}\n"
              "      - {value: 1, completion_criteria: {threshold: .nan}}\n",
       "environment_parameters.lesson.curriculum[1].completion_criteria.threshold: must be a "
       "finite number"},
      {head + "      - {value: 0, completion_criteria: {measure: score}}\n",
       "environment_parameters.lesson.curriculum[0].completion_criteria.measure: must be one of "
       "reward, progress; got 'score'"},
      {head + "      - {value: 0, completion_criteria: {behavior: other}}\n",
       "environment_parameters.lesson.curriculum[0].completion_criteria.behavior: must be this "
       "file's behavior 'tt', got 'other'"},
      {head + "      - {value: 0, completion_criteria: {measure: progress, threshold: 2}}\n",
       "environment_parameters.lesson.curriculum[0].completion_criteria.threshold: must be in "
       "[0, 1] for measure progress, got 2"},
      {head + "      - {value: 0, completion_criteria: {min_lesson_length: -1}}\n",
       "environment_parameters.lesson.curriculum[0].completion_criteria.min_lesson_length: must "
       "be >= 0, got -1"},
      {head + "      - {value: 0, completion_criteria: {treshold: 1}}\n",
       "environment_parameters.lesson.curriculum[0].completion_criteria.treshold: unknown key "
       "(did you mean 'threshold'?)"},
      {head + "      - {value: -1}\n",
       "environment_parameters.lesson.curriculum[0].value: must be >= 0, got -1"},
      {head + "      - {name: a}\n", "environment_parameters.lesson.curriculum[0].value"},
      {head + "      - {value: 0}\n      - {value: 1}\n",
       "environment_parameters.lesson.curriculum[0].completion_criteria: needed by every lesson "
       "but the last"},
      {"behaviors:\n  tt:\nenvironment_parameters:\n  lessons:\n    curriculum: []\n",
       "environment_parameters.lessons: unknown key (did you mean 'lesson'?)"},
      {"behaviors:\n  tt:\nfoos: {opponent: clever}\n",
       "foos.opponent: unknown player 'clever' in 'clever' (known: biased_random, classic, "
       "deceptive, fixed, hold, oscillating, policy, random, tracking); or \"all\" for paper "
       "001's four"},
      {"behaviors:\n  tt:\nfoos: {opponent: 'tracking:max_speed_mps=-1'}\n",
       "foos.opponent: tracking: max_speed_mps must be > 0"},
      {"behaviors:\n  tt:\nfoos: {lesson: -2}\n", "foos.lesson: must be >= 0, got -2"},
      {"behaviors:\n  tt:\nfoos: {reward_shaping: 3}\n",
       "foos.reward_shaping: must be true or false"},
      {"behaviors:\n  tt:\nfoos: {pass_rewards: {missed_cath: -1}}\n",
       "foos.pass_rewards.missed_cath: unknown key (did you mean 'missed_catch'?)"},
      {"behaviors:\n  tt:\nfoos: {pass_rewards: {caught: .inf}}\n",
       "foos.pass_rewards.caught: must be a finite number"},
      {"behaviors:\n  tt:\nfoos: {pass_rewards: {lost: heavy}}\n", "foos.pass_rewards.lost"},
  };
  for (const Case& c : cases) {
    const std::string e = refusal(c.yaml);
    EXPECT_NE(e.find("test.yaml: " + c.expected), std::string::npos) << "yaml:\n"
                                                                     << c.yaml << "message: " << e;
  }
}

TEST(Hyperparameters, CurriculumConfigsHaveTheirLessons) {
  const auto dir = configs_dir();
  const Hyperparameters dribble = load_hyperparameters((dir / "dribble_discrete.yaml").string());
  ASSERT_EQ(dribble.curriculum.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(dribble.curriculum[i].value, i);
  EXPECT_EQ(dribble.curriculum[0].name, "fixed target");
  const Hyperparameters pass = load_hyperparameters((dir / "forward_pass_discrete.yaml").string());
  ASSERT_EQ(pass.curriculum.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(pass.curriculum[i].value, i);
  const Hyperparameters dribble_naive = load_hyperparameters((dir / "dribble_naive.yaml").string());
  EXPECT_TRUE(dribble_naive.curriculum.empty());
  EXPECT_EQ(dribble_naive.lesson, 2);
  const Hyperparameters pass_naive =
      load_hyperparameters((dir / "forward_pass_naive.yaml").string());
  EXPECT_TRUE(pass_naive.curriculum.empty());
  EXPECT_EQ(pass_naive.lesson, 4);
  // The naive runs differ from the curriculum runs only by the lessons.
  Hyperparameters a = dribble, b = dribble_naive;
  a.curriculum.clear(), a.lesson = 0, a.behavior_name = "";
  b.lesson = 0, b.behavior_name = "";
  EXPECT_EQ(a, b);
  // Fig. 8's pair too, with the missed catch at -1.5 in both and lesson 1 (the angled pass) given
  // a quarter of the steps (progress 0.1 to 0.35).
  EXPECT_EQ(pass.pass_rewards.missed_catch, -1.5);
  EXPECT_EQ(pass.curriculum[0].threshold, 0.1);
  EXPECT_EQ(pass.curriculum[1].threshold, 0.35);
  Hyperparameters c = pass, d = pass_naive;
  c.curriculum.clear(), c.lesson = 0, c.behavior_name = "";
  d.lesson = 0, d.behavior_name = "";
  EXPECT_EQ(c, d);
  // Fig. 9's shaped run is the curriculum run with shaping on, nothing else.
  Hyperparameters e = pass, f = load_hyperparameters((dir / "forward_pass_shaped.yaml").string());
  EXPECT_TRUE(f.reward_shaping);
  f.reward_shaping = false, f.behavior_name = e.behavior_name;
  for (auto& l : f.curriculum) l.behavior = "";
  for (auto& l : e.curriculum) l.behavior = "";
  EXPECT_EQ(e, f);
}

TEST(Hyperparameters, MissingFileAndSyntaxErrorNameTheFile) {
  try {
    load_hyperparameters("/nonexistent/train.yaml");
    FAIL() << "a missing file loaded";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/train.yaml: cannot open"), std::string::npos)
        << e.what();
  }
  const std::string syntax = refusal("behaviors:\n  tt: {batch_size: [\n");
  EXPECT_NE(syntax.find("test.yaml: line "), std::string::npos) << syntax;
}

}  // namespace
}  // namespace foos::learning

// PPO's training settings, read from a YAML file laid out like an ML-Agents trainer config
// (behaviors.<name>.hyperparameters / network_settings / reward_signals) plus a `foos:` section.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "foos/config/yaml_config.h"
#include "foos/learning/mlp.h"  // Activation
#include "foos/learning/pass_rewards.h"
#include "foos/learning/task.h"  // ActionSpace

namespace foos::learning {

enum class LearningRateSchedule { kLinear, kConstant };

// The names used in config and policy files: "linear", "tanh", "discrete", ...
std::string to_string(LearningRateSchedule s);
std::string to_string(Activation a);
std::string to_string(ActionSpace a);
// "discrete actions", "continuous actions", or below full power "discrete actions at power
// lateral 1, rotary 0.5".
std::string describe_actions(ActionSpace a, const DiscretePower& power);

// The tasks a training file may name (foos.task), as Task::name() spells them.
const std::vector<std::string>& task_names();
// What is wrong with a forward-pass opponent a training file names (foos.opponent): "all"
// (paper 001's four) or a player spec of control::PlayerRegistry ("tracking:max_speed_mps=1.5");
// nothing when it is good.
std::optional<std::string> opponent_problem(const std::string& spec);

// One lesson of a curriculum, as ML-Agents' environment_parameters.<p>.curriculum lists them:
// the task plays lesson `value` until the completion criteria hold, then the next one; the last
// lesson's criteria are unused (ML-Agents lets the last lesson leave them out).
struct Lesson {
  std::string name;
  int value = 0;                   // Task::set_lesson's argument
  std::string measure = "reward";  // "reward": mean return of the last min_lesson_length
                                   // episodes; "progress": steps / max_steps
  double threshold = 0;            // move on when the measure exceeds it (ML-Agents: >)
  int min_lesson_length = 100;     // episodes played in the lesson before moving on
                                   // (ML-Agents' default is 0; ours asks for a real mean)
  std::string behavior;            // completion_criteria.behavior: "" or the file's behavior
  bool signal_smoothing = true;    // reward measure = 0.25 previous + 0.75 mean (ML-Agents)
  bool require_reset = false;      // reset every table at once when the lesson changes
  bool operator==(const Lesson&) const = default;
};

// Defaults are ML-Agents' PPO defaults where it has the key (learning/README.md lists each with
// ML-Agents' recommended range); counts of steps are agent decision steps summed over all tables.
struct Hyperparameters {
  std::string behavior_name = "foos";  // the single key under `behaviors:`

  // behaviors.<name>.hyperparameters
  int batch_size = 1024;    // experiences per gradient step (minibatch)
  int buffer_size = 10240;  // experiences collected per update; a multiple of batch_size
  double learning_rate = 3e-4;
  LearningRateSchedule learning_rate_schedule = LearningRateSchedule::kLinear;  // to 0 at max_steps
  double beta = 5e-3;    // entropy bonus coefficient
  double epsilon = 0.2;  // PPO clip range of the probability ratio
  double lambd = 0.95;   // GAE lambda
  int num_epoch = 3;     // passes over the buffer per update

  // behaviors.<name>.network_settings
  int hidden_units = 128;  // neurons per hidden layer
  int num_layers = 2;      // hidden layers
  bool normalize = false;  // running mean/variance normalisation of observations

  // behaviors.<name>.reward_signals.extrinsic
  double gamma = 0.99;    // discount per decision step
  double strength = 1.0;  // scale of the task reward

  // behaviors.<name>
  int64_t max_steps = 500000;            // decision steps, all tables together
  int time_horizon = 64;                 // steps per table before bootstrapping with the value
  int64_t summary_freq = 50000;          // steps between log lines
  int64_t checkpoint_interval = 500000;  // steps between checkpoints
  int keep_checkpoints = 5;              // older checkpoints are deleted

  // foos
  std::string task = "tick_tack";  // one of task_names()
  ActionSpace action_space = ActionSpace::Discrete;
  // Discrete actions' power levels (keys discrete_lateral_power, discrete_rotary_power), each in
  // (0, 1]: paper 001's power level dial; kept in the trained policy.
  DiscretePower discrete_power;
  Activation activation = Activation::kTanh;  // of the hidden layers
  int num_envs = 32;                          // tables stepped in one batch
  int threads = 0;                            // worker threads; 0 = one per hardware thread
  uint64_t seed = 0;                          // table i is seeded seed + i
  double max_grad_norm = 0.5;                 // global gradient norm clip per network; 0 = off
  double value_loss_coef = 0.5;               // weight of the value loss (ML-Agents uses 0.5)
  std::string results_dir = "results";   // checkpoints, CSV log, plots go to results_dir/<name>/
  std::string log_csv = "progress.csv";  // file name inside results_dir/<name>/
  bool reward_shaping = false;           // the paper's movement penalty and stillness reward
  // Forward pass: the opponent midfield's rule-based policy ("oscillating", "tracking",
  // "biased_random", "deceptive"), or "all" for one drawn per episode.
  std::string opponent = "all";
  // Forward pass: the state machine's rewards (foos.pass_rewards: passed, received, caught,
  // blocked, lost, missed_catch; each finite, any left out keeps its default).
  PassRewards pass_rewards;
  int lesson = 0;  // the task's lesson throughout when there is no curriculum

  // environment_parameters.lesson.curriculum; empty: no curriculum
  std::vector<Lesson> curriculum;

  bool operator==(const Hyperparameters&) const = default;
};

// Reads a training file; unknown keys and bad values are refused with a ConfigError
// "file: behaviors.<name>.hyperparameters.gamma: must be in (0, 1], got 1.5".
Hyperparameters load_hyperparameters(const std::string& file);
// The same from YAML text; `name` stands for the file in messages.
Hyperparameters parse_hyperparameters(const std::string& yaml_text, const std::string& name);
// The same from the file's top-level map (consumes `behaviors` and `foos`, finishes the root).
Hyperparameters parse_hyperparameters(const config::Node& root);

// Range and cross-key checks (also run by the loaders); throws ConfigError prefixed by `where`.
void validate(const Hyperparameters& hp, const std::string& where = "");

// A training file that loads back to exactly `hp` (stored in checkpoints).
std::string to_yaml(const Hyperparameters& hp);

}  // namespace foos::learning

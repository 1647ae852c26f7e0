#include "foos/learning/hyperparameters.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <utility>

#include "foos/learning/policy_player.h"

namespace foos::learning {

using config::ConfigError;
using config::format_number;
using config::Node;

std::string to_string(LearningRateSchedule s) {
  return s == LearningRateSchedule::kLinear ? "linear" : "constant";
}
std::string to_string(Activation a) {
  return a == Activation::kTanh ? "tanh" : "relu";
}
std::string to_string(ActionSpace a) {
  return a == ActionSpace::Discrete ? "discrete" : "continuous";
}

std::string describe_actions(ActionSpace a, const DiscretePower& power) {
  const std::string s = to_string(a) + " actions";
  if (a != ActionSpace::Discrete || power == DiscretePower{}) return s;
  return s + " at power lateral " + format_number(power.lateral) + ", rotary " +
         format_number(power.rotary);
}

std::optional<std::string> opponent_problem(const std::string& spec) {
  if (spec == "all") return std::nullopt;
  try {
    learning::player_registry().check(spec);
  } catch (const std::invalid_argument& e) {
    return std::string(e.what()) + "; or \"all\" for paper 001's four";
  }
  return std::nullopt;
}

namespace {

// foos.pass_rewards' keys, in the order a written file lists them.
constexpr std::pair<const char*, double PassRewards::*> kPassRewardKeys[] = {
    {"passed", &PassRewards::passed}, {"received", &PassRewards::received},
    {"caught", &PassRewards::caught}, {"blocked", &PassRewards::blocked},
    {"lost", &PassRewards::lost},     {"missed_catch", &PassRewards::missed_catch}};

// Step counts go past int's range (the paper trains for 6e7 steps; 1e10 must still read exactly),
// so they are read as doubles that must be whole and below 2^53.
int64_t read_count(const Node& n, const std::string& key, int64_t fallback) {
  const double x = n.number(key, static_cast<double>(fallback));
  if (x != std::floor(x) || std::abs(x) > 9007199254740992.0)
    n.fail(key, "must be a whole number, got " + format_number(x));
  return static_cast<int64_t>(x);
}

// Seeds use the full 64 bits, beyond a double's exact range: parsed from the scalar's text.
uint64_t read_seed(const Node& n, const std::string& key, uint64_t fallback) {
  if (!n.has(key)) {
    n.string(key, "");  // marks the key as read
    return fallback;
  }
  const std::string s = n.string(key, "");
  uint64_t v = 0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || s.empty())
    n.fail(key, "must be a whole number in [0, 2^64), got '" + s + "'");
  return v;
}

}  // namespace

Hyperparameters parse_hyperparameters(const Node& root) {
  Hyperparameters hp;
  const Node behaviors = root.child("behaviors");
  const Node foos = root.child("foos");
  const Node parameters = root.child("environment_parameters");
  root.finish();

  const YAML::Node& raw = behaviors.raw();
  if (!raw.IsMap() || raw.size() != 1)
    behaviors.fail_here("must hold exactly one behavior (one per file), got " +
                        std::to_string(raw.IsMap() ? raw.size() : 0));
  hp.behavior_name = raw.begin()->first.as<std::string>();
  const Node b = behaviors.child(hp.behavior_name);
  behaviors.finish();

  b.choice("trainer_type", "ppo", {"ppo"});

  const Node h = b.child("hyperparameters");
  hp.batch_size = h.integer("batch_size", hp.batch_size);
  hp.buffer_size = h.integer("buffer_size", hp.buffer_size);
  hp.learning_rate = h.number("learning_rate", hp.learning_rate);
  hp.learning_rate_schedule =
      h.choice("learning_rate_schedule", to_string(hp.learning_rate_schedule),
               {"linear", "constant"}) == "linear"
          ? LearningRateSchedule::kLinear
          : LearningRateSchedule::kConstant;
  hp.beta = h.number("beta", hp.beta);
  hp.epsilon = h.number("epsilon", hp.epsilon);
  hp.lambd = h.number("lambd", hp.lambd);
  hp.num_epoch = h.integer("num_epoch", hp.num_epoch);
  h.finish();

  const Node net = b.child("network_settings");
  hp.hidden_units = net.integer("hidden_units", hp.hidden_units);
  hp.num_layers = net.integer("num_layers", hp.num_layers);
  hp.normalize = net.boolean("normalize", hp.normalize);
  net.finish();

  const Node signals = b.child("reward_signals");
  const Node extrinsic = signals.child("extrinsic");
  signals.finish();
  hp.gamma = extrinsic.number("gamma", hp.gamma);
  hp.strength = extrinsic.number("strength", hp.strength);
  extrinsic.finish();

  hp.max_steps = read_count(b, "max_steps", hp.max_steps);
  hp.time_horizon = b.integer("time_horizon", hp.time_horizon);
  hp.summary_freq = read_count(b, "summary_freq", hp.summary_freq);
  hp.checkpoint_interval = read_count(b, "checkpoint_interval", hp.checkpoint_interval);
  hp.keep_checkpoints = b.integer("keep_checkpoints", hp.keep_checkpoints);
  b.finish();

  hp.task = foos.choice("task", hp.task, task_names());
  hp.action_space = foos.choice("action_space", to_string(hp.action_space),
                                {"discrete", "continuous"}) == "discrete"
                        ? ActionSpace::Discrete
                        : ActionSpace::Continuous;
  hp.discrete_power.lateral = foos.number("discrete_lateral_power", hp.discrete_power.lateral);
  hp.discrete_power.rotary = foos.number("discrete_rotary_power", hp.discrete_power.rotary);
  hp.activation = foos.choice("activation", to_string(hp.activation), {"tanh", "relu"}) == "tanh"
                      ? Activation::kTanh
                      : Activation::kRelu;
  hp.num_envs = foos.integer("num_envs", hp.num_envs);
  hp.threads = foos.integer("threads", hp.threads);
  hp.seed = read_seed(foos, "seed", hp.seed);
  hp.max_grad_norm = foos.number("max_grad_norm", hp.max_grad_norm);
  hp.value_loss_coef = foos.number("value_loss_coef", hp.value_loss_coef);
  hp.results_dir = foos.string("results_dir", hp.results_dir);
  hp.log_csv = foos.string("log_csv", hp.log_csv);
  hp.reward_shaping = foos.boolean("reward_shaping", hp.reward_shaping);
  hp.opponent = foos.string("opponent", hp.opponent);
  if (const auto problem = opponent_problem(hp.opponent)) foos.fail("opponent", *problem);
  hp.lesson = foos.integer("lesson", hp.lesson);
  const Node rewards = foos.child("pass_rewards");
  foos.finish();
  for (const auto& [key, member] : kPassRewardKeys)
    hp.pass_rewards.*member = rewards.number(key, hp.pass_rewards.*member);
  rewards.finish();

  // ML-Agents' environment_parameters: our tasks take one, the lesson, as a curriculum.
  const Node lesson = parameters.child("lesson");
  parameters.finish();
  const std::vector<Node> lessons = lesson.items("curriculum");
  if (parameters.has("lesson") && lessons.empty())
    lesson.fail("curriculum", "must list at least one lesson");
  lesson.finish();
  for (size_t i = 0; i < lessons.size(); ++i) {
    const Node& l = lessons[i];
    Lesson out;
    out.name = l.string("name", "lesson " + std::to_string(i));
    out.value = l.require_integer("value");
    if (l.has("completion_criteria")) {
      const Node c = l.child("completion_criteria");
      out.measure = c.choice("measure", out.measure, {"reward", "progress"});
      out.behavior = c.string("behavior", out.behavior);
      out.threshold = c.number("threshold", out.threshold);
      out.min_lesson_length = c.integer("min_lesson_length", out.min_lesson_length);
      out.signal_smoothing = c.boolean("signal_smoothing", out.signal_smoothing);
      out.require_reset = c.boolean("require_reset", out.require_reset);
      c.finish();
    } else if (i + 1 < lessons.size()) {
      l.fail("completion_criteria", "needed by every lesson but the last");
    }
    l.finish();
    hp.curriculum.push_back(out);
  }

  validate(hp, root.file());
  return hp;
}

Hyperparameters load_hyperparameters(const std::string& file) {
  return parse_hyperparameters(Node::load_file(file));
}

Hyperparameters parse_hyperparameters(const std::string& yaml_text, const std::string& name) {
  return parse_hyperparameters(Node::load_string(yaml_text, name));
}

void validate(const Hyperparameters& hp, const std::string& where) {
  const std::string prefix = where.empty() ? "" : where + ": ";
  const std::string behavior = "behaviors." + hp.behavior_name + ".";
  auto fail = [&](const std::string& key, const std::string& reason) {
    throw ConfigError(prefix + key + ": " + reason);
  };
  // Written as !(ok) so that NaN, which compares false with everything, is refused too.
  auto check = [&](const std::string& key, double v, bool ok, const std::string& rule) {
    if (!ok) fail(key, rule + ", got " + format_number(v));
  };
  const std::string h = behavior + "hyperparameters.";
  const std::string net = behavior + "network_settings.";
  const std::string ext = behavior + "reward_signals.extrinsic.";

  if (hp.behavior_name.empty()) fail("behaviors", "the behavior needs a name");
  check(h + "batch_size", hp.batch_size, hp.batch_size >= 1, "must be >= 1");
  check(h + "buffer_size", hp.buffer_size, hp.buffer_size >= hp.batch_size,
        "must be >= batch_size (" + std::to_string(hp.batch_size) + ")");
  check(h + "buffer_size", hp.buffer_size, hp.buffer_size % hp.batch_size == 0,
        "must be a multiple of batch_size (" + std::to_string(hp.batch_size) + ")");
  check(h + "learning_rate", hp.learning_rate, hp.learning_rate > 0 && hp.learning_rate <= 1,
        "must be in (0, 1]");
  check(h + "beta", hp.beta, hp.beta >= 0 && hp.beta <= 1, "must be in [0, 1]");
  check(h + "epsilon", hp.epsilon, hp.epsilon > 0 && hp.epsilon <= 1, "must be in (0, 1]");
  check(h + "lambd", hp.lambd, hp.lambd >= 0 && hp.lambd <= 1, "must be in [0, 1]");
  check(h + "num_epoch", hp.num_epoch, hp.num_epoch >= 1, "must be >= 1");
  check(net + "hidden_units", hp.hidden_units, hp.hidden_units >= 1, "must be >= 1");
  check(net + "num_layers", hp.num_layers, hp.num_layers >= 1, "must be >= 1");
  check(ext + "gamma", hp.gamma, hp.gamma > 0 && hp.gamma <= 1, "must be in (0, 1]");
  check(ext + "strength", hp.strength, hp.strength > 0 && std::isfinite(hp.strength),
        "must be > 0");
  check(behavior + "max_steps", static_cast<double>(hp.max_steps), hp.max_steps >= 1,
        "must be >= 1");
  check(behavior + "time_horizon", hp.time_horizon, hp.time_horizon >= 1, "must be >= 1");
  check(behavior + "summary_freq", static_cast<double>(hp.summary_freq), hp.summary_freq >= 1,
        "must be >= 1");
  check(behavior + "checkpoint_interval", static_cast<double>(hp.checkpoint_interval),
        hp.checkpoint_interval >= 1, "must be >= 1");
  check(behavior + "keep_checkpoints", hp.keep_checkpoints, hp.keep_checkpoints >= 1,
        "must be >= 1");
  check("foos.discrete_lateral_power", hp.discrete_power.lateral,
        valid_power_level(hp.discrete_power.lateral), "must be in (0, 1]");
  check("foos.discrete_rotary_power", hp.discrete_power.rotary,
        valid_power_level(hp.discrete_power.rotary), "must be in (0, 1]");
  check("foos.num_envs", hp.num_envs, hp.num_envs >= 1, "must be >= 1");
  check("foos.threads", hp.threads, hp.threads >= 0, "must be >= 0 (0 = one per hardware thread)");
  check("foos.max_grad_norm", hp.max_grad_norm,
        hp.max_grad_norm >= 0 && std::isfinite(hp.max_grad_norm), "must be >= 0 (0 = off)");
  check("foos.value_loss_coef", hp.value_loss_coef,
        hp.value_loss_coef >= 0 && std::isfinite(hp.value_loss_coef), "must be >= 0");
  if (std::find(task_names().begin(), task_names().end(), hp.task) == task_names().end())
    fail("foos.task", "unknown task '" + hp.task + "'");
  if (const auto problem = opponent_problem(hp.opponent)) fail("foos.opponent", *problem);
  check("foos.lesson", hp.lesson, hp.lesson >= 0, "must be >= 0");
  for (const auto& [key, member] : kPassRewardKeys) {
    const double v = hp.pass_rewards.*member;
    check(std::string("foos.pass_rewards.") + key, v, std::isfinite(v), "must be finite");
  }
  for (size_t i = 0; i < hp.curriculum.size(); ++i) {
    const Lesson& l = hp.curriculum[i];
    const std::string at = "environment_parameters.lesson.curriculum[" + std::to_string(i) + "].";
    const std::string cc = at + "completion_criteria.";
    check(at + "value", l.value, l.value >= 0, "must be >= 0");
    if (l.measure != "reward" && l.measure != "progress")
      fail(cc + "measure", "must be reward or progress, got '" + l.measure + "'");
    if (!l.behavior.empty() && l.behavior != hp.behavior_name)
      fail(cc + "behavior",
           "must be this file's behavior '" + hp.behavior_name + "', got '" + l.behavior + "'");
    check(cc + "threshold", l.threshold, std::isfinite(l.threshold), "must be finite");
    if (l.measure == "progress")
      check(cc + "threshold", l.threshold, l.threshold >= 0 && l.threshold <= 1,
            "must be in [0, 1] for measure progress");
    check(cc + "min_lesson_length", l.min_lesson_length, l.min_lesson_length >= 0, "must be >= 0");
  }
  if (hp.results_dir.empty()) fail("foos.results_dir", "must not be empty");
  if (hp.log_csv.empty() || hp.log_csv.find('/') != std::string::npos)
    fail("foos.log_csv", "must be a file name without folders, got '" + hp.log_csv + "'");
}

std::string to_yaml(const Hyperparameters& hp) {
  // Numbers in their shortest exact form, so that the text loads back to the same bits.
  auto num = [](double v) { return format_number(v); };
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "behaviors" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << YAML::DoubleQuoted << hp.behavior_name << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "trainer_type" << YAML::Value << "ppo";
  out << YAML::Key << "hyperparameters" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "batch_size" << YAML::Value << hp.batch_size;
  out << YAML::Key << "buffer_size" << YAML::Value << hp.buffer_size;
  out << YAML::Key << "learning_rate" << YAML::Value << num(hp.learning_rate);
  out << YAML::Key << "learning_rate_schedule" << YAML::Value
      << to_string(hp.learning_rate_schedule);
  out << YAML::Key << "beta" << YAML::Value << num(hp.beta);
  out << YAML::Key << "epsilon" << YAML::Value << num(hp.epsilon);
  out << YAML::Key << "lambd" << YAML::Value << num(hp.lambd);
  out << YAML::Key << "num_epoch" << YAML::Value << hp.num_epoch;
  out << YAML::EndMap;
  out << YAML::Key << "network_settings" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "hidden_units" << YAML::Value << hp.hidden_units;
  out << YAML::Key << "num_layers" << YAML::Value << hp.num_layers;
  out << YAML::Key << "normalize" << YAML::Value << (hp.normalize ? "true" : "false");
  out << YAML::EndMap;
  out << YAML::Key << "reward_signals" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "extrinsic" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "gamma" << YAML::Value << num(hp.gamma);
  out << YAML::Key << "strength" << YAML::Value << num(hp.strength);
  out << YAML::EndMap << YAML::EndMap;
  out << YAML::Key << "max_steps" << YAML::Value << std::to_string(hp.max_steps);
  out << YAML::Key << "time_horizon" << YAML::Value << hp.time_horizon;
  out << YAML::Key << "summary_freq" << YAML::Value << std::to_string(hp.summary_freq);
  out << YAML::Key << "checkpoint_interval" << YAML::Value
      << std::to_string(hp.checkpoint_interval);
  out << YAML::Key << "keep_checkpoints" << YAML::Value << hp.keep_checkpoints;
  out << YAML::EndMap << YAML::EndMap;
  out << YAML::Key << "foos" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "task" << YAML::Value << hp.task;
  out << YAML::Key << "action_space" << YAML::Value << to_string(hp.action_space);
  out << YAML::Key << "discrete_lateral_power" << YAML::Value << num(hp.discrete_power.lateral);
  out << YAML::Key << "discrete_rotary_power" << YAML::Value << num(hp.discrete_power.rotary);
  out << YAML::Key << "activation" << YAML::Value << to_string(hp.activation);
  out << YAML::Key << "num_envs" << YAML::Value << hp.num_envs;
  out << YAML::Key << "threads" << YAML::Value << hp.threads;
  out << YAML::Key << "seed" << YAML::Value << std::to_string(hp.seed);
  out << YAML::Key << "max_grad_norm" << YAML::Value << num(hp.max_grad_norm);
  out << YAML::Key << "value_loss_coef" << YAML::Value << num(hp.value_loss_coef);
  out << YAML::Key << "results_dir" << YAML::Value << YAML::DoubleQuoted << hp.results_dir;
  out << YAML::Key << "log_csv" << YAML::Value << YAML::DoubleQuoted << hp.log_csv;
  out << YAML::Key << "reward_shaping" << YAML::Value << (hp.reward_shaping ? "true" : "false");
  out << YAML::Key << "opponent" << YAML::Value << hp.opponent;
  out << YAML::Key << "pass_rewards" << YAML::Value << YAML::BeginMap;
  for (const auto& [key, member] : kPassRewardKeys)
    out << YAML::Key << key << YAML::Value << num(hp.pass_rewards.*member);
  out << YAML::EndMap;
  out << YAML::Key << "lesson" << YAML::Value << hp.lesson;
  out << YAML::EndMap;
  if (!hp.curriculum.empty()) {
    out << YAML::Key << "environment_parameters" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "lesson" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "curriculum" << YAML::Value << YAML::BeginSeq;
    for (const Lesson& l : hp.curriculum) {
      out << YAML::BeginMap;
      out << YAML::Key << "name" << YAML::Value << YAML::DoubleQuoted << l.name;
      out << YAML::Key << "completion_criteria" << YAML::Value << YAML::BeginMap;
      out << YAML::Key << "measure" << YAML::Value << l.measure;
      out << YAML::Key << "behavior" << YAML::Value << YAML::DoubleQuoted << l.behavior;
      out << YAML::Key << "threshold" << YAML::Value << num(l.threshold);
      out << YAML::Key << "min_lesson_length" << YAML::Value << l.min_lesson_length;
      out << YAML::Key << "signal_smoothing" << YAML::Value
          << (l.signal_smoothing ? "true" : "false");
      out << YAML::Key << "require_reset" << YAML::Value << (l.require_reset ? "true" : "false");
      out << YAML::EndMap;
      out << YAML::Key << "value" << YAML::Value << l.value;
      out << YAML::EndMap;
    }
    out << YAML::EndSeq << YAML::EndMap << YAML::EndMap;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace foos::learning

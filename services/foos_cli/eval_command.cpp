// `foos eval POLICY.pb --episodes N`: plays a trained policy on its task on in-process tables
// (learning/policy_runner.h, make_task on the default table) and prints the return and each of
// the task's metrics over the episodes; optionally one CSV row per episode. Episode i starts
// from the task's reset(seed + i) and, with --stochastic, draws its actions from a generator
// seeded seed + i, so the results do not depend on --threads.
#include "eval_command.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numeric>

#include "foos/config/yaml_config.h"
#include "foos/learning/policy_runner.h"
#include "foos/learning/task_batch.h"  // ParallelFor
#include "foos/learning/task_factory.h"

namespace foos::cli {

namespace {

struct EvalOptions {
  std::string policy;
  int episodes = 100;
  uint64_t seed = 0;
  std::string task;  // must match the policy's when given
  std::string opponent = "all";
  int lesson = 0;
  bool stochastic = false;
  std::string csv;
  int threads = 1;
  int max_steps = 100000;  // a safety net for a task that never ends its episode
};

// Refused input: exit kExitBadInput.
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Episode {
  uint64_t seed = 0;
  double ret = 0;
  int length = 0;
  std::vector<double> metrics;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int run_eval(const EvalOptions& o) {
  learning::Policy policy;
  try {
    policy = learning::load_policy(o.policy);
  } catch (const std::exception& e) {
    throw BadInput(e.what());  // starts with the path
  }
  const learning::PolicyRunner proto = [&] {
    try {
      return learning::PolicyRunner(policy, o.seed);
    } catch (const std::exception& e) {
      throw BadInput(o.policy + ": " + e.what());
    }
  }();
  if (!o.task.empty() && o.task != policy.task)
    throw BadInput("--task " + o.task + ": " + o.policy + " is a policy for the task " +
                   policy.task);
  learning::Hyperparameters hp = learning::task_settings_of(policy);
  hp.opponent = o.opponent;
  hp.lesson = o.lesson;
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  auto make = [&] {
    try {
      auto t = learning::make_task(hp, model);
      t->set_lesson(o.lesson);
      return t;
    } catch (const std::exception& e) {
      throw BadInput(o.policy + ": task " + policy.task + ": " + e.what());
    }
  };
  const auto probe = make();
  if (o.lesson < 0 || o.lesson >= probe->lessons())
    throw BadInput("--lesson " + std::to_string(o.lesson) + ": the task " + probe->name() +
                   " has lessons 0.." + std::to_string(probe->lessons() - 1));
  if (probe->observation_size() != policy.observation_size ||
      probe->controlled_rods() != proto.rods())
    throw BadInput(o.policy + ": the policy takes " + std::to_string(policy.observation_size) +
                   " observations for " + std::to_string(proto.rods()) + " rods, the task " +
                   probe->name() + " gives " + std::to_string(probe->observation_size()) + " for " +
                   std::to_string(probe->controlled_rods()));
  const std::vector<std::string> names = probe->metric_names();

  std::vector<Episode> episodes(o.episodes);
  learning::ParallelFor pool(std::max(1, o.threads));
  const int workers = pool.threads();
  std::vector<std::unique_ptr<learning::Task>> tasks(workers);
  std::vector<std::string> errors(workers);
  // Worker w plays episodes w, w + workers, ...: one task and runner per worker.
  pool.run(workers, [&](int w) {
    try {
      auto task = make();
      learning::PolicyRunner runner = proto;
      std::vector<float> obs(task->observation_size());
      for (int i = w; i < o.episodes; i += workers) {
        Episode& e = episodes[i];
        e.seed = o.seed + static_cast<uint64_t>(i);
        runner.seed(e.seed);
        task->reset(e.seed);
        for (int t = 0; t < o.max_steps; ++t) {
          task->observe(obs.data());
          const learning::StepResult r = task->step(runner.act(obs, !o.stochastic));
          e.ret += r.reward;
          ++e.length;
          if (r.terminal || r.truncated) break;
        }
        e.metrics = task->metrics();
      }
    } catch (const std::exception& ex) {
      errors[w] = ex.what();
    }
  });
  for (const std::string& e : errors)
    if (!e.empty()) throw std::runtime_error(e);

  std::vector<double> returns, lengths;
  for (const Episode& e : episodes) returns.push_back(e.ret), lengths.push_back(e.length);
  auto mean = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  };
  auto max = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
  };
  std::printf("%s: %s, %s %s, %d episodes from seed %llu%s\n", o.policy.c_str(),
              policy.task.c_str(), o.stochastic ? "stochastic" : "greedy",
              learning::describe_actions(policy.action_space, policy.discrete_power).c_str(),
              o.episodes, static_cast<unsigned long long>(o.seed),
              probe->lessons() > 1 ? (", lesson " + std::to_string(o.lesson)).c_str() : "");
  std::printf("return: mean %.3f  median %.3f  max %.3f\n", mean(returns), median(returns),
              max(returns));
  std::printf("length: mean %.1f  max %.0f decision steps\n", mean(lengths), max(lengths));
  for (size_t k = 0; k < names.size(); ++k) {
    std::vector<double> v;
    for (const Episode& e : episodes) v.push_back(k < e.metrics.size() ? e.metrics[k] : 0.0);
    std::printf("%s: mean %.3f  max %.3f\n", names[k].c_str(), mean(v), max(v));
  }
  if (!o.csv.empty()) {
    std::ofstream csv(o.csv);
    if (!csv) throw std::runtime_error(o.csv + ": cannot write");
    csv << "episode,seed,return,length";
    for (const std::string& n : names) csv << "," << n;
    csv << "\n";
    char buf[64];
    for (size_t i = 0; i < episodes.size(); ++i) {
      const Episode& e = episodes[i];
      std::snprintf(buf, sizeof buf, "%zu,%llu,%.6g,%d", i, static_cast<unsigned long long>(e.seed),
                    e.ret, e.length);
      csv << buf;
      for (double m : e.metrics) {
        std::snprintf(buf, sizeof buf, ",%.6g", m);
        csv << buf;
      }
      csv << "\n";
    }
    if (!csv.flush()) throw std::runtime_error(o.csv + ": cannot write");
    std::printf("per-episode results: %s\n", o.csv.c_str());
  }
  return kExitOk;
}

}  // namespace

Command add_eval_command(CLI::App& foos) {
  auto o = std::make_shared<EvalOptions>();
  Command c;
  c.app = foos.add_subcommand("eval", "play a trained policy on its task and report its results");
  c.app->add_option("policy", o->policy, "policy file (foos train's policy.pb, a checkpoint)")
      ->required();
  c.app->add_option("--episodes", o->episodes, "episodes to play")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c.app->add_option("--seed", o->seed, "episode i starts from the task's reset(seed + i)")
      ->capture_default_str();
  c.app->add_option("--task", o->task, "expected task (refused when the policy's differs)");
  c.app
      ->add_option("--opponent", o->opponent,
                   "the forward pass's opponent: all (paper 001's four) or a player spec "
                   "(tracking:max_speed_mps=1.5, classic:skill=weak, policy:PATH; foos-opponent "
                   "--help lists them)")
      ->capture_default_str();
  c.app->add_option("--lesson", o->lesson, "the task's lesson")->capture_default_str();
  c.app->add_flag("--stochastic", o->stochastic, "sample the actions (default: the most likely)");
  c.app->add_option("--csv", o->csv, "one row per episode: episode, seed, return, length, metrics");
  c.app->add_option("--threads", o->threads, "worker threads")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c.app->add_option("--max-steps", o->max_steps, "decision steps after which an episode stops")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c.run = [o] {
    try {
      return run_eval(*o);
    } catch (const BadInput& e) {
      std::cerr << "foos eval: " << e.what() << "\n";
      return kExitBadInput;
    } catch (const config::ConfigError& e) {
      std::cerr << "foos eval: " << e.what() << "\n";
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "foos eval: " << e.what() << "\n";
      return kExitFailed;
    }
  };
  return c;
}

}  // namespace foos::cli

// `foos train CONFIG.yaml`: PPO on a batch of in-process tables (learning/ppo.h) for any task of
// learning/task_factory.h, with a progress line (steps, steps/s, lesson, mean return, the task's
// first metric, ETA), a CSV log, checkpoints every checkpoint_interval steps
// (checkpoint-<steps>.pb, the latest also as checkpoint.pb, keep_checkpoints numbered ones kept),
// the policy (policy.pb), a PNG learning curve, the curriculum of the training file, and
// `--resume` from the folder's checkpoint.pb.
#include "train_command.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "foos/config/yaml_config.h"
#include "foos/learning/curriculum.h"
#include "foos/learning/ppo.h"
#include "foos/learning/task_factory.h"
#include "plot.h"

namespace foos::cli {

namespace {

std::string plot_number(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.0f", v);
  return s;
}

namespace fs = std::filesystem;

struct TrainOptions {
  std::string config;
  std::string out;  // default: results_dir/<behavior>
  int64_t max_steps = 0;
  bool quiet = false;
  bool resume = false;
  bool force = false;
};

struct CurvePoint {
  double steps, mean_return, metric;
};

// The return over steps; below it the task's first metric when it has one (plot.h).
void write_curve(const std::string& path, const std::vector<CurvePoint>& points,
                 const std::string& metric) {
  plot::Series ret{"mean episode return", {}, {}}, met{"mean " + metric + " per episode", {}, {}};
  for (const CurvePoint& p : points) {
    ret.x.push_back(p.steps), ret.y.push_back(p.mean_return);
    met.x.push_back(p.steps), met.y.push_back(p.metric);
  }
  const double steps = points.empty() ? 0 : points.back().steps;
  std::vector<plot::Chart> charts{
      {{ret},
       {.title = "learning curve over " + plot_number(steps) + " decision steps",
        .xlabel = "decision steps",
        .ylabel = "mean episode return",
        .width = 800,
        .height = 450}}};
  if (!metric.empty())
    charts.push_back({{met},
                      {.title = "",
                       .xlabel = "decision steps",
                       .ylabel = "mean " + metric,
                       .width = 800,
                       .height = 450}});
  plot::stacked_lines(path, charts);
}

// checkpoint-<steps>.pb files of `dir`, oldest first.
std::vector<std::pair<uint64_t, fs::path>> numbered_checkpoints(const std::string& dir) {
  std::vector<std::pair<uint64_t, fs::path>> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("checkpoint-", 0) != 0 || e.path().extension() != ".pb") continue;
    const std::string digits = name.substr(11, name.size() - 11 - 3);
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    out.emplace_back(std::stoull(digits), e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The first comma-separated field of a CSV row as a step count (-1 if it is not one).
long long row_steps(const std::string& row) {
  try {
    size_t used = 0;
    const long long v = std::stoll(row.substr(0, row.find(',')), &used);
    return used == row.find(',') ? v : -1;
  } catch (const std::exception&) {
    return -1;
  }
}

// 64-bit mix for the seeds of a resumed run's fresh tables.
uint64_t mix(uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

int run_train(const TrainOptions& o) {
  learning::Hyperparameters hp = learning::load_hyperparameters(o.config);
  if (o.max_steps > 0) hp.max_steps = o.max_steps;
  const std::string out =
      o.out.empty() ? (fs::path(hp.results_dir) / hp.behavior_name).string() : o.out;
  fs::create_directories(out);
  const std::string latest = out + "/checkpoint.pb";
  const std::string csv_path = out + "/" + hp.log_csv;
  if (o.resume && o.force) throw config::ConfigError("--resume and --force exclude each other");
  if (fs::exists(latest) && !o.resume && !o.force)
    throw config::ConfigError(latest +
                              ": a training run is already in this folder; pass --resume to go "
                              "on with it, --force to start over, or choose another --out");
  if (o.resume && !fs::exists(latest))
    throw config::ConfigError(latest + ": no checkpoint to resume from (--resume)");
  if (o.force) {
    for (const auto& [steps, path] : numbered_checkpoints(out)) fs::remove(path);
    fs::remove(latest);
    fs::remove(csv_path);
  }
  std::optional<learning::Checkpoint> ckpt;
  if (o.resume) ckpt = learning::load_checkpoint(latest);

  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  // A resumed run's tables are fresh ones (the episodes in flight at the stop are lost): seeded
  // from the seed and the checkpoint's update count, so that they do not replay the first
  // episodes of the run.
  const uint64_t table_seed = ckpt ? hp.seed ^ mix(ckpt->updates) : hp.seed;
  std::unique_ptr<learning::TaskBatch> batch;
  try {
    batch = std::make_unique<learning::TaskBatch>(
        hp.num_envs, [&](int) { return learning::make_task(hp, model, 0); }, table_seed,
        hp.threads);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(o.config + ": foos.task: " + e.what());
  }
  const int lessons = batch->task(0).lessons();
  if (hp.curriculum.empty() && hp.lesson >= lessons)
    throw config::ConfigError(o.config + ": foos.lesson: the task " + hp.task + " has " +
                              std::to_string(lessons) + " lesson(s), got " +
                              std::to_string(hp.lesson));
  for (size_t i = 0; i < hp.curriculum.size(); ++i)
    if (hp.curriculum[i].value >= lessons)
      throw config::ConfigError(o.config + ": environment_parameters.lesson.curriculum[" +
                                std::to_string(i) + "].value: the task " + hp.task + " has " +
                                std::to_string(lessons) + " lesson(s), got " +
                                std::to_string(hp.curriculum[i].value));
  if (ckpt && !hp.curriculum.empty() && ckpt->lesson >= hp.curriculum.size())
    throw config::ConfigError(latest + ": it was in lesson " + std::to_string(ckpt->lesson) +
                              ", the curriculum of " + o.config + " has " +
                              std::to_string(hp.curriculum.size()));
  learning::Curriculum curriculum(hp.curriculum, hp.max_steps,
                                  ckpt ? static_cast<int>(ckpt->lesson) : 0);
  batch->set_lesson(curriculum.value(hp.lesson));  // before the Ppo resets the tables
  learning::Ppo ppo(hp, *batch);
  if (ckpt) {
    try {
      ppo.restore(*ckpt);
    } catch (const std::invalid_argument& e) {
      throw config::ConfigError(latest + ": cannot resume with " + o.config + ": " + e.what());
    }
    learning::Hyperparameters then = learning::parse_hyperparameters(
        ckpt->hyperparameters_yaml, latest + " (its hyperparameters)");
    then.max_steps = hp.max_steps;
    if (!(then == hp))
      std::fprintf(stderr,
                   "foos train: note: %s differs from the checkpoint's hyperparameters; going on "
                   "with the file's\n",
                   o.config.c_str());
    std::printf("resuming %s at step %llu (lesson %d)\n", latest.c_str(),
                static_cast<unsigned long long>(ckpt->steps), curriculum.value(hp.lesson));
    std::fflush(stdout);
  }

  const std::vector<std::string> metrics = batch->task(0).metric_names();
  std::string header =
      "steps,wall_s,episodes,lesson,mean_return,mean_length,policy_loss,value_loss,entropy,"
      "approx_kl,clip_fraction,learning_rate";
  for (const std::string& m : metrics) header += "," + m;
  std::vector<CurvePoint> curve;
  if (ckpt && fs::exists(csv_path)) {
    // Rows past the checkpoint were written by the killed run after its last checkpoint; the
    // resumed run writes them again, so they go first.
    std::ifstream in(csv_path);
    std::string first, kept, row;
    std::getline(in, first);
    if (first != header)
      throw config::ConfigError(csv_path + ": its columns are not this run's (" + first + ")");
    kept = header + "\n";
    while (std::getline(in, row)) {
      const long long s = row_steps(row);
      // A row cut short by the kill has fewer fields; it is after the checkpoint anyway.
      if (s < 0 || static_cast<uint64_t>(s) > ckpt->steps ||
          std::count(row.begin(), row.end(), ',') != std::count(header.begin(), header.end(), ','))
        continue;
      kept += row + "\n";
      std::istringstream fields(row);
      std::vector<double> v;
      for (std::string f; std::getline(fields, f, ',');) v.push_back(std::atof(f.c_str()));
      curve.push_back({v[0], v.size() > 4 ? v[4] : 0.0, v.size() > 12 ? v[12] : 0.0});
    }
    learning::write_file_atomically(csv_path, kept);
  } else {
    learning::write_file_atomically(csv_path, header + "\n");
  }
  std::ofstream csv(csv_path, std::ios::app);
  if (!csv) throw std::runtime_error(csv_path + ": cannot write the log");

  const auto save = [&](const learning::PpoStats& s) {
    learning::Checkpoint c = ppo.checkpoint();
    c.lesson = static_cast<uint32_t>(curriculum.index());
    learning::save_checkpoint(out + "/checkpoint-" + std::to_string(s.steps) + ".pb", c);
    learning::save_checkpoint(latest, c);
    auto numbered = numbered_checkpoints(out);
    for (size_t i = 0; i + hp.keep_checkpoints < numbered.size(); ++i)
      fs::remove(numbered[i].second);
    learning::save_policy(out + "/policy.pb", c.policy);
  };
  const int64_t start = ppo.stats().steps;
  int64_t next_summary = (start / hp.summary_freq + 1) * hp.summary_freq;
  int64_t next_checkpoint = (start / hp.checkpoint_interval + 1) * hp.checkpoint_interval;
  int64_t saved_at = ckpt ? start : -1;
  const auto t0 = std::chrono::steady_clock::now();
  while (ppo.stats().steps < hp.max_steps) {
    ppo.iterate();
    const learning::PpoStats& s = ppo.stats();
    for (const learning::EpisodeEnd& e : ppo.last_episodes())
      curriculum.add_episode(e.episode_return);
    const int before = curriculum.index();
    if (curriculum.update(s.steps)) {
      batch->set_lesson(curriculum.value());
      if (hp.curriculum[before].require_reset) ppo.reset_tables();
      std::fprintf(stderr, "%slesson %d -> %d (\"%s\") at step %lld: %s %.3f > %.3f\n",
                   o.quiet ? "" : "\n", hp.curriculum[before].value, curriculum.value(),
                   curriculum.lesson().name.c_str(), static_cast<long long>(s.steps),
                   hp.curriculum[before].measure.c_str(), curriculum.measure(),
                   hp.curriculum[before].threshold);
    }
    if (s.steps >= next_summary || s.steps >= hp.max_steps) {
      while (next_summary <= s.steps) next_summary += hp.summary_freq;
      char line[256];
      std::snprintf(line, sizeof line, "%lld,%.2f,%lld,%d,%.4f,%.1f,%.5f,%.5f,%.4f,%.5f,%.4f,%.3e",
                    static_cast<long long>(s.steps), s.wall_s, static_cast<long long>(s.episodes),
                    curriculum.value(hp.lesson), s.mean_return, s.mean_length, s.policy_loss,
                    s.value_loss, s.entropy, s.approx_kl, s.clip_fraction, s.learning_rate);
      std::string row = line;
      for (size_t k = 0; k < metrics.size(); ++k) {
        char v[32];
        std::snprintf(v, sizeof v, ",%.4f", k < s.mean_metrics.size() ? s.mean_metrics[k] : 0.0);
        row += v;
      }
      csv << row << "\n" << std::flush;
      curve.push_back({static_cast<double>(s.steps), s.mean_return,
                       s.mean_metrics.empty() ? 0.0 : s.mean_metrics[0]});
      if (!o.quiet) {
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double rate = (s.steps - start) / std::max(1e-9, elapsed);
        std::string metric;
        if (!metrics.empty() && !s.mean_metrics.empty()) {
          char v[64];
          std::snprintf(v, sizeof v, "  %s %.2f", metrics[0].c_str(), s.mean_metrics[0]);
          metric = v;
        }
        std::fprintf(stderr,
                     "\r%3.0f%%  %lld / %lld steps  %.0f steps/s  lesson %d  mean return %.3f%s  "
                     "ETA %.0f s   ",
                     std::min(100.0, 100.0 * s.steps / hp.max_steps),
                     static_cast<long long>(s.steps), static_cast<long long>(hp.max_steps), rate,
                     curriculum.value(hp.lesson), s.mean_return, metric.c_str(),
                     std::max<double>(0, hp.max_steps - s.steps) / std::max(1.0, rate));
      }
    }
    if (s.steps >= next_checkpoint) {
      while (next_checkpoint <= s.steps) next_checkpoint += hp.checkpoint_interval;
      save(s);
      saved_at = s.steps;
    }
  }
  if (saved_at != ppo.stats().steps) save(ppo.stats());
  learning::save_policy(out + "/policy.pb", ppo.export_policy());
  write_curve(out + "/learning_curve.png", curve, metrics.empty() ? "" : metrics[0]);
  if (!o.quiet) std::fprintf(stderr, "\n");
  std::printf(
      "trained %lld steps; policy %s/policy.pb, checkpoint %s, log %s, curve "
      "%s/learning_curve.png\n",
      static_cast<long long>(ppo.stats().steps), out.c_str(), latest.c_str(), csv_path.c_str(),
      out.c_str());
  return kExitOk;
}

}  // namespace

Command add_train_command(CLI::App& foos) {
  auto o = std::make_shared<TrainOptions>();
  Command c;
  c.app = foos.add_subcommand("train", "train a policy with PPO on in-process tables (learning/)");
  c.app->add_option("config", o->config, "training file (learning/configs/*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  c.app->add_option("--out", o->out, "results folder (default: results_dir/<behavior>)");
  c.app->add_option("--max-steps", o->max_steps, "override max_steps")->check(CLI::PositiveNumber);
  c.app->add_flag("--resume", o->resume,
                  "go on from the results folder's checkpoint.pb (steps, learning-rate schedule, "
                  "lesson; the CSV log is appended to)");
  c.app->add_flag("--force", o->force,
                  "start over in a results folder that holds a run (its checkpoints and log are "
                  "deleted)");
  c.app->add_flag("-q,--quiet", o->quiet, "no progress line");
  c.run = [o] {
    try {
      return run_train(*o);
    } catch (const config::ConfigError& e) {
      std::cerr << "foos train: " << e.what() << "\n";
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "foos train: " << e.what() << "\n";
      return kExitFailed;
    }
  };
  return c;
}

}  // namespace foos::cli

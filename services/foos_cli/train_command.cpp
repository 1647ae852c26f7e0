// `foos train CONFIG.yaml`: PPO on a batch of in-process tables (learning/ppo.h), with a
// progress line (steps, steps/s, mean return, ETA), a CSV log, the policy saved atomically
// every checkpoint_interval steps and at the end, and a PNG learning curve.
#include "train_command.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "foos/config/yaml_config.h"
#include "foos/learning/ppo.h"

namespace foos::cli {

namespace {

struct TrainOptions {
  std::string config;
  std::string out;  // default: results_dir/<behavior>
  int64_t max_steps = 0;
  bool quiet = false;
};

void write_curve(const std::string& path, const std::vector<std::pair<double, double>>& points) {
  const int w = 800, h = 450, m = 50;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  double x1 = 1, y0 = 0, y1 = 1;
  for (const auto& [x, y] : points)
    x1 = std::max(x1, x), y1 = std::max(y1, y), y0 = std::min(y0, y);
  auto px = [&](double x, double y) {
    return cv::Point(m + static_cast<int>((w - 2 * m) * x / x1),
                     h - m - static_cast<int>((h - 2 * m) * (y - y0) / (y1 - y0)));
  };
  cv::rectangle(img, px(0, y0), px(x1, y1), cv::Scalar(0, 0, 0), 1);
  for (size_t i = 1; i < points.size(); ++i)
    cv::line(img, px(points[i - 1].first, points[i - 1].second),
             px(points[i].first, points[i].second), cv::Scalar(200, 80, 0), 2, cv::LINE_AA);
  char label[128];
  std::snprintf(label, sizeof label, "mean episode return (max %.2f) over %.0f decision steps", y1,
                x1);
  cv::putText(img, label, {m, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  cv::imwrite(path, img);
}

int run_train(const TrainOptions& o) {
  learning::Hyperparameters hp = learning::load_hyperparameters(o.config);
  if (o.max_steps > 0) hp.max_steps = o.max_steps;
  if (hp.task != "tick_tack")
    throw config::ConfigError(o.config + ": foos.task: only tick_tack can be trained so far, got " +
                              hp.task);
  const std::string out =
      o.out.empty() ? (std::filesystem::path(hp.results_dir) / hp.behavior_name).string() : o.out;
  std::filesystem::create_directories(out);
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  learning::TickTackTask::Config tc;
  tc.action_space = hp.action_space;
  learning::TaskBatch batch(
      hp.num_envs, [&](int) { return std::make_unique<learning::TickTackTask>(model, tc); },
      hp.seed, hp.threads);
  learning::Ppo ppo(hp, batch);
  std::ofstream csv(out + "/" + hp.log_csv);
  if (!csv) throw std::runtime_error(out + "/" + hp.log_csv + ": cannot write the log");
  csv << "steps,wall_s,episodes,mean_return,mean_length,policy_loss,value_loss,entropy,"
         "approx_kl,clip_fraction,learning_rate\n";
  const auto t0 = std::chrono::steady_clock::now();
  int64_t next_summary = hp.summary_freq, next_checkpoint = hp.checkpoint_interval;
  std::vector<std::pair<double, double>> curve;
  while (ppo.stats().steps < hp.max_steps) {
    ppo.iterate();
    const learning::PpoStats& s = ppo.stats();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (s.steps >= next_summary || s.steps >= hp.max_steps) {
      next_summary += hp.summary_freq;
      char line[256];
      std::snprintf(line, sizeof line, "%lld,%.2f,%lld,%.4f,%.1f,%.5f,%.5f,%.4f,%.5f,%.4f,%.3e\n",
                    static_cast<long long>(s.steps), wall, static_cast<long long>(s.episodes),
                    s.mean_return, s.mean_length, s.policy_loss, s.value_loss, s.entropy,
                    s.approx_kl, s.clip_fraction, s.learning_rate);
      csv << line << std::flush;
      curve.emplace_back(static_cast<double>(s.steps), s.mean_return);
      if (!o.quiet) {
        const double rate = s.steps / wall;
        std::fprintf(
            stderr, "\r%3.0f%%  %lld / %lld steps  %.0f steps/s  mean return %.3f  ETA %.0f s   ",
            std::min(100.0, 100.0 * s.steps / hp.max_steps), static_cast<long long>(s.steps),
            static_cast<long long>(hp.max_steps), rate, s.mean_return,
            std::max<double>(0, hp.max_steps - s.steps) / std::max(1.0, rate));
      }
    }
    if (s.steps >= next_checkpoint) {
      next_checkpoint += hp.checkpoint_interval;
      learning::save_policy(out + "/policy.pb", ppo.export_policy());
    }
  }
  learning::save_policy(out + "/policy.pb", ppo.export_policy());
  write_curve(out + "/learning_curve.png", curve);
  if (!o.quiet) std::fprintf(stderr, "\n");
  std::printf("trained %lld steps; policy %s/policy.pb, log %s/%s, curve %s/learning_curve.png\n",
              static_cast<long long>(ppo.stats().steps), out.c_str(), out.c_str(),
              hp.log_csv.c_str(), out.c_str());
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

// `foos starkick --trials N --seed S [--seeds K] [--out DIR]`: paper 000's experiment in-process
// (foos/starkick/experiment.h): per seed a table with its own per-figure errors, N trials of
// pass, lock and (when locked) slide-kick, a CSV row per trial, the learned state saved; over the
// seeds a summary CSV and the plots of the paper's Figs. 9 to 12 as PNG.
#include "starkick_command.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "foos/starkick/files.h"
#include "plot.h"

namespace foos::cli {

namespace {

struct StarKickOptions {
  int trials = 100;
  uint64_t seed = 1;
  int seeds = 1;
  std::string out = "out/starkick";
  std::string demo;        // a demonstration file; empty: the synthesised one
  std::string resume;      // a learned-state file to continue from (one seed)
  std::string write_demo;  // write the synthesised demonstration here and exit
  bool quiet = false;
  bool no_learning = false;
  int evaluate = 100;  // trials at fixed parameters after each session (0: none)
};

using plot::Series;
using starkick::mean_sd;
using starkick::smooth;
using starkick::window_mean;

// A line chart of the figures (plot.h), y fixed to [y_min, y_max].
void chart(const std::string& path, const std::string& title, const std::string& x_label,
           const std::vector<Series>& series, double y_min, double y_max) {
  plot::lines(path, series, {.title = title, .xlabel = x_label, .y_min = y_min, .y_max = y_max});
}

Series across(const std::string& label, const std::vector<std::vector<double>>& rows, size_t length,
              double x_first = 1) {
  Series s{label, {}, {}};
  for (size_t i = 0; i < length; ++i) {
    double m, sd;
    mean_sd(rows, i, m, sd);
    s.x.push_back(x_first + i);
    s.y.push_back(m);
    s.spread.push_back(sd);
  }
  return s;
}

int run_starkick(const StarKickOptions& o) {
  if (!o.write_demo.empty()) {
    const starkick::Demonstration d = starkick::synthesise_human_slide_kick();
    starkick::save_demonstration(o.write_demo, d);
    std::cout << o.write_demo << ": " << d.t_s.size() << " samples; " << d.description << "\n";
    return kExitOk;
  }
  if (o.trials < 1) throw std::invalid_argument("--trials: must be >= 1");
  if (o.seeds < 1) throw std::invalid_argument("--seeds: must be >= 1");
  if (o.evaluate < 0) throw std::invalid_argument("--evaluate: must be >= 0");
  if (!o.resume.empty() && o.seeds != 1)
    throw std::invalid_argument("--resume: continues one session, so --seeds must be 1");
  const starkick::Demonstration demo = o.demo.empty() ? starkick::synthesise_human_slide_kick()
                                                      : starkick::load_demonstration(o.demo);
  std::optional<starkick::LearnedState> resume;
  if (!o.resume.empty()) resume = starkick::load_learned_state(o.resume);
  std::filesystem::create_directories(o.out);
  starkick::ExperimentConfig config;
  config.learn = !o.no_learning;
  const auto t0 = std::chrono::steady_clock::now();

  std::vector<std::vector<double>> rewards, locks, d_lat, d_ang;
  // Per seed: lock rate and reward at the session's first parameters and at the learned ones.
  std::vector<std::vector<double>> evaluation;
  std::ofstream eval_csv;
  if (o.evaluate > 0 && config.learn) {
    eval_csv.open(o.out + "/evaluation.csv");
    if (!eval_csv) throw std::runtime_error(o.out + "/evaluation.csv: cannot write");
    eval_csv << "seed,angle_error_rad,x_error_m,a_w0_rad,x_w0_m,lock_rate0,reward0,a_w_rad,x_w_m,"
                "lock_rate,reward\n";
  }
  std::vector<starkick::TrialRecord> first_kick, late_kick;  // seed S only: Fig. 12
  for (int k = 0; k < o.seeds; ++k) {
    const uint64_t seed = o.seed + k;
    const std::string dir = o.out + "/seed_" + std::to_string(seed);
    std::filesystem::create_directories(dir);
    const starkick::SeedRun run = starkick::run_seed(config, demo, seed, o.trials,
                                                     eval_csv.is_open() ? o.evaluate : 0, resume);
    std::ofstream csv(dir + "/trials.csv");
    if (!csv) throw std::runtime_error(dir + "/trials.csv: cannot write");
    csv << "trial,pass_speed_mps,a_w_rad,x_w_m,lock_outcome,a_l_rad,x_l_m,truly_pinned,"
           "slide_kick,d_lateral_m,d_angle_rad,kicked,goal,reward\n";
    std::vector<double> rew, lck, dl, da;
    for (const starkick::TrialRecord& r : run.trials) {
      char line[320];
      std::snprintf(line, sizeof line, "%d,%.4f,%.4f,%.4f,%s,%.4f,%.4f,%d,%d,%.5f,%.4f,%d,%d,%.1f",
                    r.trial, r.pass_speed_mps, r.a_w_rad, r.x_w_m,
                    starkick::to_string(r.lock.outcome), r.lock.a_l_rad, r.lock.x_l_m,
                    r.truly_pinned, r.slide_kick, r.d_lateral, r.d_angle, r.kicked, r.goal,
                    r.reward);
      csv << line << '\n';
      rew.push_back(r.reward);
      lck.push_back(r.lock.outcome == starkick::LockOutcome::Locked ? 1.0 : 0.0);
      if (r.slide_kick) {
        dl.push_back(r.d_lateral);
        da.push_back(r.d_angle);
        if (k == 0 && first_kick.empty()) first_kick.push_back(r);
        if (k == 0 && r.goal && dl.size() >= 15 && late_kick.empty()) late_kick.push_back(r);
      }
    }
    starkick::save_learned_state(dir + "/learned.pb", run.learned);
    if (run.first && run.final) {
      const starkick::SeedRun::Evaluation &a = *run.first, &b = *run.final;
      char line[320];
      std::snprintf(line, sizeof line, "%llu,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.4f,%.4f,%.3f,%.3f",
                    static_cast<unsigned long long>(seed), run.angle_error_rad, run.x_error_m,
                    a.a_w_rad, a.x_w_m, a.lock_rate, a.reward, b.a_w_rad, b.x_w_m, b.lock_rate,
                    b.reward);
      eval_csv << line << '\n';
      evaluation.push_back({a.lock_rate, a.reward, b.lock_rate, b.reward});
    }
    rewards.push_back(rew);
    locks.push_back(lck);
    d_lat.push_back(dl);
    d_ang.push_back(da);
    if (!o.quiet) {
      std::printf(
          "seed %llu: figure errors angle %+.3f rad x %+.1f mm; lock rate %.2f, mean reward "
          "%.2f; learned a_w %.3f rad x_w %.1f mm -> %s/learned.pb\n",
          static_cast<unsigned long long>(seed), run.angle_error_rad, run.x_error_m * 1e3,
          window_mean({lck}, 0, lck.size()), window_mean({rew}, 0, rew.size()),
          run.learned.lock.a_w_rad, run.learned.lock.x_w_m * 1e3, dir.c_str());
      std::fflush(stdout);
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // Summary per trial over the seeds: reward smoothed over 9 trials, lock rate over 10.
  std::vector<std::vector<double>> rew9, lock10;
  for (const auto& r : rewards) rew9.push_back(smooth(r, 4));
  for (const auto& l : locks) lock10.push_back(smooth(l, 5));
  std::ofstream sum(o.out + "/summary.csv");
  sum << "trial,reward_mean,reward_sd,reward9_mean,reward9_sd,lock_mean,lock10_mean,lock10_sd\n";
  for (int i = 0; i < o.trials; ++i) {
    double rm, rs, r9m, r9s, lm, ls, l10m, l10s;
    mean_sd(rewards, i, rm, rs);
    mean_sd(rew9, i, r9m, r9s);
    mean_sd(locks, i, lm, ls);
    mean_sd(lock10, i, l10m, l10s);
    sum << i + 1 << ',' << rm << ',' << rs << ',' << r9m << ',' << r9s << ',' << lm << ',' << l10m
        << ',' << l10s << '\n';
  }
  const size_t n = static_cast<size_t>(o.trials);
  chart(o.out + "/starkick_reward.png",
        "Fig. 9: reward per trial, smoothed over 9 trials (mean +- sd over " +
            std::to_string(o.seeds) + " seeds)",
        "trial", {across("reward (9-trial mean)", rew9, n)}, 0, 1);
  chart(
      o.out + "/starkick_lock_rate.png",
      "Fig. 10: lock rate, 11-trial window (mean +- sd over " + std::to_string(o.seeds) + " seeds)",
      "trial", {across("lock rate", lock10, n)}, 0, 1);
  // Fig. 11: d_a over slide-kick trials, averaged over 10 trials as the paper does.
  size_t kicks = 1000000;
  for (const auto& d : d_lat) kicks = std::min(kicks, d.size());
  if (kicks >= 2) {
    std::vector<std::vector<double>> dl10, da10;
    for (const auto& d : d_lat) dl10.push_back(smooth(d, 5));
    for (const auto& d : d_ang) da10.push_back(smooth(d, 5));
    double dl_max = 0, da_max = 0;
    for (const auto& d : dl10)
      for (double v : d) dl_max = std::max(dl_max, v);
    for (const auto& d : da10)
      for (double v : d) da_max = std::max(da_max, v);
    Series sl = across("position d_a (m) / max", dl10, kicks);
    Series sa = across("angle d_a (rad) / max", da10, kicks);
    for (auto& v : sl.y) v /= dl_max;
    for (auto& v : sl.spread) v /= dl_max;
    for (auto& v : sa.y) v /= da_max;
    for (auto& v : sa.spread) v /= da_max;
    char title[200];
    std::snprintf(title, sizeof title,
                  "Fig. 11: eq. 3 d_a per slide-kick trial, 11-trial mean (max %.3f m, %.1f rad)",
                  dl_max, da_max);
    chart(o.out + "/starkick_similarity.png", title, "slide-kick trial (locked trials only)",
          {sl, sa}, 0, 1);
    std::ofstream sim(o.out + "/similarity.csv");
    sim << "slide_kick_trial,d_lateral_mean_m,d_lateral_sd_m,d_angle_mean_rad,d_angle_sd_rad\n";
    for (size_t i = 0; i < kicks; ++i) {
      double a, b, c, d;
      mean_sd(d_lat, i, a, b);
      mean_sd(d_ang, i, c, d);
      sim << i + 1 << ',' << a << ',' << b << ',' << c << ',' << d << '\n';
    }
  }
  // Fig. 12: the human and the robot, first slide-kick and a late one that scored (seed S).
  auto trajectory_plot = [&](const std::string& path, bool angle) {
    std::vector<Series> s;
    Series human{"human (demonstration)", demo.t_s, angle ? demo.angle_rad : demo.lateral_m};
    for (double& t : human.x) t *= 1e3;
    if (!angle)
      for (double& v : human.y) v *= 1e3;
    s.push_back(human);
    auto robot = [&](const starkick::TrialRecord& r) {
      Series q{"robot, trial " + std::to_string(r.trial),
               r.feedback.t_s,
               angle ? r.feedback.angle_rad : r.feedback.lateral_m,
               {},
               true};
      for (double& t : q.x) t *= 1e3;
      if (!angle)
        for (double& v : q.y) v *= 1e3;
      s.push_back(q);
    };
    if (!first_kick.empty()) robot(first_kick[0]);
    if (!late_kick.empty()) robot(late_kick[0]);
    double lo = 0, hi = 0;
    for (const Series& q : s)
      for (double v : q.y) lo = std::min(lo, v), hi = std::max(hi, v);
    chart(path,
          std::string("Fig. 12: ") + (angle ? "turning (rad)" : "moving (mm)") +
              ", human vs robot, seed " + std::to_string(o.seed),
          "time (ms)", s, lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo));
  };
  trajectory_plot(o.out + "/starkick_trajectory_position.png", false);
  trajectory_plot(o.out + "/starkick_trajectory_angle.png", true);

  std::printf("%d seeds x %d trials in %.1f s wall\n", o.seeds, o.trials, wall);
  std::printf("lock rate: trials 1-10 %.2f, 11-20 %.2f, 21-%d %.2f\n", window_mean(locks, 0, 10),
              window_mean(locks, 10, 20), o.trials, window_mean(locks, 20, n));
  std::printf("mean reward: trials 1-9 %.2f, 10-20 %.2f, 21-%d %.2f\n", window_mean(rewards, 0, 9),
              window_mean(rewards, 9, 20), o.trials, window_mean(rewards, 20, n));
  if (kicks >= 10)
    std::printf(
        "d_a position (m): slide-kicks 1-10 %.3f, last 10 of %zu %.3f; angle (rad): %.2f, "
        "%.2f\n",
        window_mean(d_lat, 0, 10), kicks, window_mean(d_lat, kicks - 10, kicks),
        window_mean(d_ang, 0, 10), window_mean(d_ang, kicks - 10, kicks));
  if (!evaluation.empty()) {
    std::vector<double> m(4), sd(4);  // over the seeds
    for (size_t c = 0; c < 4; ++c) {
      double s = 0, ss = 0;
      for (const auto& row : evaluation) s += row[c], ss += row[c] * row[c];
      const double k = static_cast<double>(evaluation.size());
      m[c] = s / k;
      sd[c] = k > 1 ? std::sqrt(std::max(0.0, (ss - k * m[c] * m[c]) / (k - 1))) : 0;
    }
    std::printf(
        "fixed parameters, %d fresh passes per seed: lock rate %.2f +- %.2f at the first "
        "(a_w, x_w), %.2f +- %.2f at the learned; reward %.2f -> %.2f (%s/evaluation.csv)\n",
        o.evaluate, m[0], sd[0], m[2], sd[2], m[1], m[3], o.out.c_str());
  }
  std::printf("wrote %s/summary.csv and the plots %s/starkick_*.png\n", o.out.c_str(),
              o.out.c_str());
  return kExitOk;
}

}  // namespace

Command add_starkick_command(CLI::App& foos) {
  auto o = std::make_shared<StarKickOptions>();
  CLI::App* app = foos.add_subcommand(
      "starkick", "paper 000's lock and slide-kick learning experiment on in-process tables");
  app->add_option("--trials", o->trials, "trials per seed (default 100)");
  app->add_option("--seed", o->seed, "first seed: table errors, passes, sensor noise (default 1)");
  app->add_option("--seeds", o->seeds, "how many seeds from --seed (default 1)");
  app->add_option("--out", o->out, "output folder (default out/starkick)");
  app->add_option("--demo", o->demo, "demonstration file (default: the synthesised one)");
  app->add_option("--resume", o->resume, "learned-state file of an earlier session to continue");
  app->add_option("--write-demo", o->write_demo,
                  "write the synthesised human demonstration to this file and exit");
  app->add_flag("--quiet", o->quiet, "no line per seed");
  app->add_flag("--no-learning", o->no_learning,
                "baseline: keep the initial lock guess and the demonstration's primitives");
  app->add_option("--evaluate", o->evaluate,
                  "after each session, this many trials at the first and at the learned lock "
                  "parameters, no learning, fresh passes (default 100; 0: none)");
  return {app, [o] {
            try {
              return run_starkick(*o);
            } catch (const starkick::StarKickFileError& e) {
              std::cerr << "foos starkick: " << e.what() << "\n";
              return kExitBadInput;
            } catch (const std::invalid_argument& e) {
              std::cerr << "foos starkick: " << e.what() << "\n";
              return kExitBadInput;
            } catch (const std::exception& e) {
              std::cerr << "foos starkick: " << e.what() << "\n";
              return kExitFailed;
            }
          }};
}

}  // namespace foos::cli

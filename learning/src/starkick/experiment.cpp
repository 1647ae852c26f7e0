#include "foos/starkick/experiment.h"

#include <algorithm>
#include <cmath>

#include "foos/starkick/trial.h"

namespace foos::starkick {

std::pair<double, double> initial_lock_guess(const sim2d::TableModel& m) {
  return initial_lock_guess(m.axis_height_m, m.foot_length_m, 2 * m.foot_half_thickness_m,
                            2 * m.ball_radius_m);
}

namespace {

LockLearner make_lock_learner(const ExperimentConfig& c, const TableRig& rig, uint64_t seed,
                              const std::optional<LearnedState>& resume) {
  if (resume) return LockLearner(c.lock_learner, resume->lock, seed);
  const auto [a0, x0] = initial_lock_guess(rig.model());
  return LockLearner(c.lock_learner, a0, x0, seed);
}

SlideKickLearner make_slide_learner(const ExperimentConfig& c, const Demonstration& demo,
                                    const std::optional<LearnedState>& resume) {
  if (resume) return SlideKickLearner(c.slide_kick, demo, resume->slide_kick);
  return SlideKickLearner(c.slide_kick, demo);
}

}  // namespace

Experiment::Experiment(const ExperimentConfig& config, const Demonstration& demo, uint64_t seed,
                       const std::optional<LearnedState>& resume)
    : config_(config),
      rig_(config.rig, seed),
      lock_(make_lock_learner(config, rig_, seed + 1, resume)),
      slide_(make_slide_learner(config, demo, resume)),
      machine_(std::make_unique<TrialMachine>(config, config.rig.rod, config.rig.figure_on_rod,
                                              rig_.figure(), rig_.rod_x_m(),
                                              rig_.figure_nominal_y_m(), lock_, slide_)),
      rng_(seed * 7919 + 17 + config.pass_stream * 104729) {}

Experiment::~Experiment() = default;

LearnedState Experiment::learned() const {
  return {lock_.state(), slide_.state(), slide_.demonstration().description};
}

TrialRecord Experiment::run_trial() {
  const double speed = rig_.draw_pass_speed(rng_);
  std::normal_distribution<double> vy(0.0, config_.rig.pass.vy_sigma_mps);
  const double vy_mps = config_.rig.pass.vy_sigma_mps > 0 ? vy(rng_) : 0.0;
  TrialMachine& m = *machine_;
  const TrialSetup setup = m.start(++trials_, speed, vy_mps);
  rig_.reset(setup.rod_lateral_m, setup.a_w_rad);
  rig_.pass(setup.speed_mps, setup.vy_mps);
  m.table_ready(rig_.time_s());
  auto input = [&](const std::vector<sim2d::Event>* events) {
    const sim2d::TableState& s = rig_.state();
    const control::RodFeedback rod = rig_.feedback();
    return TrialInput{rig_.time_s(),   rig_.sensor().estimate(rig_.time_s()),
                      rod.lateral_m,   rod.angle_rad,
                      events,          s.ball.in_play,
                      s.ball.pinned_by};
  };
  // What the machine asks for while the trial is on (its closing hold is not sent: the next
  // trial resets the rig).
  auto send = [&](const std::optional<control::RodCommand>& c) {
    if (!c || m.done()) return;
    const control::CommandResult ok = rig_.command(*c);
    if (!ok.ok) throw std::logic_error("trial command refused: " + ok.reason);
  };
  // The lock decides on the camera's frames (the rig's decision period) ...
  rig_.run(config_.lock.give_up_s + config_.lock.observe_s + 1.0, [&] {
    send(m.step(input(nullptr)));
    return !m.lock_done();
  });
  // ... the settling and the slide-kick every physics step, seeing each step's events.
  std::vector<sim2d::Event> events;
  while (!m.done()) {
    send(m.step(input(&events)));
    if (m.done()) break;
    events = rig_.run(rig_.model().step_s);
  }
  return m.record();
}

SeedRun run_seed(const ExperimentConfig& config, const Demonstration& demo, uint64_t seed,
                 int trials, int evaluate, const std::optional<LearnedState>& resume) {
  SeedRun run;
  run.seed = seed;
  Experiment e(config, demo, seed, resume);
  const sim2d::FigureModel& f = e.rig().model().figures[e.rig().figure()];
  run.angle_error_rad = f.angle_offset_rad;
  run.x_error_m = f.x_offset_m;
  for (int i = 0; i < trials; ++i) run.trials.push_back(e.run_trial());
  run.learned = e.learned();
  if (evaluate > 0 && config.learn) {
    // Fixed parameters, no learning, on passes of the same table the session did not see.
    ExperimentConfig frozen = config;
    frozen.learn = false;
    frozen.pass_stream = 1;
    auto evaluate_from = [&](const std::optional<LearnedState>& from) {
      Experiment x(frozen, demo, seed, from);
      double locked = 0, reward = 0;
      for (int i = 0; i < evaluate; ++i) {
        const TrialRecord r = x.run_trial();
        locked += r.lock.outcome == LockOutcome::Locked;
        reward += r.reward;
      }
      return SeedRun::Evaluation{x.lock_learner().a_w(), x.lock_learner().x_w(), locked / evaluate,
                                 reward / evaluate};
    };
    run.first = evaluate_from(resume);
    run.final = evaluate_from(run.learned);
  }
  return run;
}

std::vector<double> smooth(const std::vector<double>& v, int half) {
  std::vector<double> out(v.size());
  const int n = static_cast<int>(v.size());
  for (int i = 0; i < n; ++i) {
    double s = 0;
    int c = 0;
    for (int j = std::max(0, i - half); j <= std::min(n - 1, i + half); ++j) s += v[j], ++c;
    out[i] = s / c;
  }
  return out;
}

void mean_sd(const std::vector<std::vector<double>>& rows, size_t i, double& mean, double& sd) {
  double s = 0, ss = 0;
  int n = 0;
  for (const auto& r : rows)
    if (i < r.size()) s += r[i], ss += r[i] * r[i], ++n;
  mean = n ? s / n : 0;
  sd = n > 1 ? std::sqrt(std::max(0.0, (ss - n * mean * mean) / (n - 1))) : 0;
}

double window_mean(const std::vector<std::vector<double>>& rows, size_t from, size_t to) {
  double s = 0;
  int n = 0;
  for (const auto& r : rows)
    for (size_t i = from; i < to && i < r.size(); ++i) s += r[i], ++n;
  return n ? s / n : 0;
}

RightLockParameters right_lock_parameters(TableRig& rig, const LockActionConfig& config,
                                          const std::vector<double>& speeds, double a_step,
                                          double x_step) {
  struct Cell {
    double a, x, rate, a_l;
  };
  std::vector<Cell> cells;
  for (double a = 0.60; a <= 1.40 + 1e-9; a += a_step)
    for (double x = 0.0; x <= 0.080 + 1e-9; x += x_step) {
      int locked = 0;
      double a_l = 0;
      for (double v : speeds) {
        const LockTrial t = run_lock(rig, config, a, x, v);
        if (t.feedback.outcome == LockOutcome::Locked)
          ++locked, a_l += std::abs(t.feedback.a_l_rad);
      }
      cells.push_back(
          {a, x, static_cast<double>(locked) / speeds.size(), locked ? a_l / locked : 0});
    }
  RightLockParameters r;
  for (const Cell& c : cells) r.best_rate = std::max(r.best_rate, c.rate);
  double w = 0;
  for (const Cell& c : cells) {
    if (c.rate < r.best_rate - 0.05) continue;
    const double weight = std::exp((c.a_l - 1.0) / 0.02);
    r.a_w_rad += weight * c.a, r.x_w_m += weight * c.x, w += weight;
  }
  r.a_w_rad /= w;
  r.x_w_m /= w;
  return r;
}

}  // namespace foos::starkick

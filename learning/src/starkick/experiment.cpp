#include "foos/starkick/experiment.h"

#include <algorithm>
#include <cmath>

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
      rng_(seed * 7919 + 17 + config.pass_stream * 104729) {}

LearnedState Experiment::learned() const {
  return {lock_.state(), slide_.state(), slide_.demonstration().description};
}

TrialRecord Experiment::run_trial() {
  TrialRecord r;
  r.trial = ++trials_;
  r.pass_speed_mps = rig_.draw_pass_speed(rng_);
  std::normal_distribution<double> vy(0.0, config_.rig.pass.vy_sigma_mps);
  r.a_w_rad = lock_.a_w();
  r.x_w_m = lock_.x_w();
  const LockTrial lt = run_lock(rig_, config_.lock, r.a_w_rad, r.x_w_m, r.pass_speed_mps,
                                config_.rig.pass.vy_sigma_mps > 0 ? vy(rng_) : 0.0);
  r.lock = lt.feedback;
  r.truly_pinned = lt.truly_pinned;
  if (config_.learn) lock_.update(lt.feedback);
  // A successful lock triggers the slide-kick (the paper: the two learners in one process).
  if (lt.feedback.outcome == LockOutcome::Locked) run_slide_kick(r);
  return r;
}

void Experiment::run_slide_kick(TrialRecord& r) {
  rig_.run(config_.settle_s);
  r.slide_kick = true;
  const control::RodFeedback start = rig_.feedback();
  const double t0 = start.time_s;
  const control::CommandResult ok = rig_.command(slide_.command());
  if (!ok.ok) throw std::logic_error("slide-kick command refused: " + ok.reason);
  SlideKickFeedback& fb = r.feedback;
  const double demo_end = slide_.demonstration().t_s.back();
  double next_sample = t0;
  const int figure = rig_.figure();
  const int rod = rig_.config().rod;
  bool scored = false, kicked = false;
  const auto steps = static_cast<long>(std::lround(config_.evaluate_s / rig_.model().step_s));
  for (long k = 0; k < steps; ++k) {
    const double now = rig_.time_s();
    if (now <= t0 + demo_end + 1e-9 && now + 1e-9 >= next_sample) {
      next_sample += config_.feedback_period_s;
      const control::RodFeedback f = rig_.feedback();
      fb.t_s.push_back(now - t0);
      fb.lateral_m.push_back(f.lateral_m - start.lateral_m);
      fb.angle_rad.push_back(f.angle_rad - start.angle_rad);
    }
    for (const sim2d::Event& e : rig_.run(rig_.model().step_s)) {
      if (e.type == sim2d::EventType::Goal && e.side == 0) scored = true;
      if (e.type == sim2d::EventType::Touch && e.rod == rod &&
          e.figure == rig_.config().figure_on_rod && e.value >= config_.kicked_speed_mps)
        kicked = true;
    }
    (void)figure;
    if (scored || !rig_.state().ball.in_play) break;
  }
  r.goal = scored;
  r.kicked = kicked || scored;
  r.reward = scored ? 1.0 : (r.kicked ? 0.5 : 0.0);
  if (config_.learn) {
    const SlideKickUpdate up = slide_.update(fb);
    r.d_lateral = up.d_lateral;
    r.d_angle = up.d_angle;
  } else {
    const Demonstration& d = slide_.demonstration();
    r.d_lateral = similarity_d_a(fb.t_s, fb.lateral_m, d.t_s, d.lateral_m);
    r.d_angle = similarity_d_a(fb.t_s, fb.angle_rad, d.t_s, d.angle_rad);
  }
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

#include "foos/starkick/session.h"

#include <cstdio>

#include "foos/starkick/files.h"
#include "foos/starkick/table_rig.h"

namespace foos::starkick {

double draw_pass_speed(const PassConfig& p, std::mt19937_64& rng) {
  std::normal_distribution<double> n(p.speed_mean_mps, p.speed_sigma_mps);
  for (int i = 0; i < 1000; ++i) {
    const double v = n(rng);
    if (v >= p.speed_min_mps && v <= p.speed_max_mps) return v;
  }
  return p.speed_mean_mps;
}

namespace {

LockLearner make_lock(const ExperimentConfig& config, const sim2d::TableModel& model, uint64_t seed,
                      const std::optional<LearnedState>& resume) {
  const uint64_t s = seed + 1 + (resume ? resume->lock.trials : 0);
  if (resume) return LockLearner(config.lock_learner, resume->lock, s);
  const auto [a0, x0] = initial_lock_guess(model);
  return LockLearner(config.lock_learner, a0, x0, s);
}

double figure_nominal_y(const sim2d::TableModel& m, int rod, int figure_on_rod) {
  const sim2d::RodConfig& rc = m.config.rods[rod];
  return (figure_on_rod - (rc.figures - 1) / 2.0) * rc.spacing_m;
}

}  // namespace

Session::Session(const ExperimentConfig& config, const sim2d::TableModel& model,
                 const Demonstration& demo, const SessionOptions& options,
                 const std::optional<LearnedState>& resume)
    : config_(config),
      model_(model),
      demo_description_(demo.description),
      options_(options),
      lock_(make_lock(config, model, options.seed, resume)),
      slide_(resume ? SlideKickLearner(config.slide_kick, demo, resume->slide_kick)
                    : SlideKickLearner(config.slide_kick, demo)),
      trial_(resume ? resume->lock.trials : 0),
      first_trial_(trial_),
      rng_(options.pass_seed * 7919 + 17 + static_cast<uint64_t>(trial_)),
      machine_(config_, config.rig.rod, config.rig.figure_on_rod,
               model_.rods[config.rig.rod].first_figure + config.rig.figure_on_rod,
               model_.rods[config.rig.rod].x_m,
               figure_nominal_y(model_, config.rig.rod, config.rig.figure_on_rod), lock_, slide_) {}

bool Session::wants_reset() const {
  return machine_.phase() == TrialMachine::Phase::Idle || machine_.done();
}

sim2d::TableState Session::next_trial() {
  const TrialSetup t = machine_.start(trial_ + 1, draw_pass_speed(config_.rig.pass, rng_));
  sim2d::TableState s = trial_table(model_, config_.rig, t.rod_lateral_m, t.a_w_rad);
  sim2d::place_ball(s, t.ball_x_m, t.ball_y_m, t.speed_mps, t.vy_mps);
  return s;
}

Session::Step Session::step(const TrialInput& input) {
  Step out;
  out.command = machine_.step(input);
  if (!machine_.done()) return out;
  const TrialRecord& r = machine_.record();
  ++trial_;
  locks_ += r.lock.outcome == LockOutcome::Locked;
  goals_ += r.goal;
  out.finished = &r;
  if (!options_.state_file.empty()) {
    try {
      save_learned_state(options_.state_file, learned());
    } catch (const std::exception& e) {
      out.save_error = e.what();
    }
  }
  return out;
}

LearnedState Session::learned() const {
  return {lock_.state(), slide_.state(), demo_description_};
}

std::string session_csv_header() {
  return "trial,tick,time_s,pass_speed_mps,a_w_rad,x_w_m,lock_outcome,a_l_rad,x_l_m,"
         "truly_pinned,slide_kick,d_lateral_m,d_angle_rad,kicked,goal,reward";
}

std::string session_csv_row(const TrialRecord& r, uint64_t tick, double time_s) {
  char line[512];
  std::snprintf(line, sizeof line,
                "%d,%llu,%.4f,%.4f,%.6f,%.6f,%s,%.6f,%.6f,%d,%d,%.6f,%.4f,%d,%d,%.1f", r.trial,
                static_cast<unsigned long long>(tick), time_s, r.pass_speed_mps, r.a_w_rad, r.x_w_m,
                to_string(r.lock.outcome), r.lock.a_l_rad, r.lock.x_l_m, r.truly_pinned,
                r.slide_kick, r.d_lateral, r.d_angle, r.kicked, r.goal, r.reward);
  return line;
}

}  // namespace foos::starkick

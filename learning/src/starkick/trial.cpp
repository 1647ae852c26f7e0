#include "foos/starkick/trial.h"

namespace foos::starkick {

namespace {

constexpr double kTimeTolerance_s = 1e-9;

}  // namespace

TrialMachine::TrialMachine(const ExperimentConfig& config, int rod, int figure_on_rod,
                           int figure_index, double rod_x_m, double figure_nominal_y_m,
                           LockLearner& lock, SlideKickLearner& slide)
    : config_(config),
      rod_(rod),
      figure_on_rod_(figure_on_rod),
      figure_(figure_index),
      rod_x_m_(rod_x_m),
      figure_nominal_y_m_(figure_nominal_y_m),
      lock_(lock),
      slide_(slide),
      lock_machine_(config.lock, rod_x_m, figure_index) {}

TrialSetup TrialMachine::start(int trial, double pass_speed_mps, double vy_mps) {
  record_ = TrialRecord{};
  record_.trial = trial;
  record_.pass_speed_mps = pass_speed_mps;
  record_.a_w_rad = lock_.a_w();
  record_.x_w_m = lock_.x_w();
  lock_done_ = false;
  phase_ = Phase::Resetting;
  const PassConfig& p = config_.rig.pass;
  // y_w follows the ball's lane: the pass is along x, so the rod starts there.
  return {p.y_m - figure_nominal_y_m_, record_.a_w_rad, p.x_m, p.y_m, pass_speed_mps, vy_mps};
}

void TrialMachine::table_ready(double time_s) {
  lock_machine_.start(record_.a_w_rad, record_.x_w_m, time_s);
  phase_ = Phase::Locking;
}

std::optional<control::RodCommand> TrialMachine::step(const TrialInput& in) {
  const double now = in.time_s;
  switch (phase_) {
    case Phase::Idle:
    case Phase::Resetting:
    case Phase::Done:
      return std::nullopt;
    case Phase::Locking: {
      const std::optional<control::RodCommand> turn =
          lock_machine_.step({now, in.ball, in.rod_angle_rad, in.pinned_by});
      if (!lock_machine_.done()) return turn;
      record_.lock = lock_machine_.trial().feedback;
      record_.truly_pinned = lock_machine_.trial().truly_pinned;
      return end_lock(in);
    }
    case Phase::Settling:
      if (now - settle_from_ < config_.settle_s - kTimeTolerance_s) return std::nullopt;
      record_.slide_kick = true;
      kick_t0_ = now;
      kick_lateral0_ = in.rod_lateral_m;
      kick_angle0_ = in.rod_angle_rad;
      next_feedback_s_ = now;
      phase_ = Phase::Kicking;
      if (now + kTimeTolerance_s >= next_feedback_s_) {  // the kick's first encoder sample
        next_feedback_s_ += config_.feedback_period_s;
        record_.feedback.t_s.push_back(0.0);
        record_.feedback.lateral_m.push_back(0.0);
        record_.feedback.angle_rad.push_back(0.0);
      }
      return slide_.command();
    case Phase::Kicking: {
      if (in.events)
        for (const sim2d::Event& e : *in.events) {
          if (e.type == sim2d::EventType::Goal && e.side == 0) record_.goal = true;
          if (e.type == sim2d::EventType::Touch && e.rod == rod_ && e.figure == figure_on_rod_ &&
              e.value >= config_.kicked_speed_mps)
            record_.kicked = true;
        }
      if (record_.goal || !in.ball_in_play ||
          now - kick_t0_ >= config_.evaluate_s - kTimeTolerance_s) {
        end_slide_kick();
        return control::RodCommand{};  // hold: nothing of this trial runs on
      }
      const double demo_end = slide_.demonstration().t_s.back();
      if (now <= kick_t0_ + demo_end + kTimeTolerance_s &&
          now + kTimeTolerance_s >= next_feedback_s_) {
        next_feedback_s_ += config_.feedback_period_s;
        record_.feedback.t_s.push_back(now - kick_t0_);
        record_.feedback.lateral_m.push_back(in.rod_lateral_m - kick_lateral0_);
        record_.feedback.angle_rad.push_back(in.rod_angle_rad - kick_angle0_);
      }
      return std::nullopt;
    }
  }
  return std::nullopt;
}

std::optional<control::RodCommand> TrialMachine::end_lock(const TrialInput& in) {
  lock_done_ = true;
  if (config_.learn) lock_.update(record_.lock);
  // A successful lock triggers the slide-kick (the paper: the two learners in one process).
  if (record_.lock.outcome != LockOutcome::Locked) {
    phase_ = Phase::Done;
    return control::RodCommand{};
  }
  settle_from_ = in.time_s;
  phase_ = Phase::Settling;
  return std::nullopt;
}

void TrialMachine::end_slide_kick() {
  record_.kicked = record_.kicked || record_.goal;
  record_.reward = record_.goal ? 1.0 : (record_.kicked ? 0.5 : 0.0);
  const SlideKickFeedback& fb = record_.feedback;
  if (fb.t_s.size() >= 2) {
    if (config_.learn) {
      const SlideKickUpdate up = slide_.update(fb);
      record_.d_lateral = up.d_lateral;
      record_.d_angle = up.d_angle;
    } else {
      const Demonstration& d = slide_.demonstration();
      record_.d_lateral = similarity_d_a(fb.t_s, fb.lateral_m, d.t_s, d.lateral_m);
      record_.d_angle = similarity_d_a(fb.t_s, fb.angle_rad, d.t_s, d.angle_rad);
    }
  }
  phase_ = Phase::Done;
}

}  // namespace foos::starkick

// One Star-Kick trial as a state machine without a table: set the table up, wait at (a_w, x_w)
// until the ball model's prediction reaches x_w, turn the figure down, observe and classify the
// lock, and after a lock settle and play the slide-kick learner's primitives, then score and
// update both learners. It is stepped with what the robot sees (the ball estimate, the rod's
// encoders, the table's events) and answers with the rod command to send. The in-process
// experiment (Experiment, on the rig) and foos-starkick (on DDS) both run this one machine; only
// how they set the table up and how often they step it differ.
#pragma once

#include <optional>
#include <vector>

#include "foos/control/rod_command.h"
#include "foos/sim2d/step.h"
#include "foos/starkick/experiment.h"

namespace foos::starkick {

// The table a trial starts from: every rod raised but the active one, waiting at a_w in the
// ball's lane, the opponent's goalie upright in the lane, the ball passed along +x.
struct TrialSetup {
  double rod_lateral_m = 0;  // the active rod's lateral position: its figure in the lane
  double a_w_rad = 0;
  double ball_x_m = 0, ball_y_m = 0, speed_mps = 0, vy_mps = 0;
};

// What the robot knows at one step.
struct TrialInput {
  double time_s = 0;
  BallEstimate ball;                                  // invalid: none seen
  double rod_lateral_m = 0, rod_angle_rad = 0;        // the active rod's encoders
  const std::vector<sim2d::Event>* events = nullptr;  // since the last step
  bool ball_in_play = true;
  int pinned_by = -1;  // ground truth, logged only (TrialRecord::truly_pinned)
};

class TrialMachine {
 public:
  enum class Phase { Idle, Resetting, Locking, Settling, Kicking, Done };

  // rod: the active rod's table index, figure_on_rod its figure, rod_x_m its calibrated x and
  // figure_nominal_y_m the figure's nominal y on the rod. The learners are the caller's.
  TrialMachine(const ExperimentConfig& config, int rod, int figure_on_rod, int figure_index,
               double rod_x_m, double figure_nominal_y_m, LockLearner& lock,
               SlideKickLearner& slide);

  // A new trial with the lock learner's current parameters: the table to set up.
  TrialSetup start(int trial, double pass_speed_mps, double vy_mps = 0.0);
  // The set-up is in at time_s (at once in-process; on DDS when the reset comes back).
  void table_ready(double time_s);

  // One step: the command to send now, if any. Phase Done: record() is the finished trial.
  std::optional<control::RodCommand> step(const TrialInput& input);

  Phase phase() const { return phase_; }
  bool done() const { return phase_ == Phase::Done; }
  bool lock_done() const { return lock_done_; }  // the lock was classified (and learned from)
  const TrialRecord& record() const { return record_; }

 private:
  std::optional<control::RodCommand> end_lock(const TrialInput& in);
  void end_slide_kick();

  ExperimentConfig config_;
  int rod_, figure_on_rod_, figure_;
  double rod_x_m_, figure_nominal_y_m_;
  LockLearner& lock_;
  SlideKickLearner& slide_;
  Phase phase_ = Phase::Idle;
  TrialRecord record_;
  LockMachine lock_machine_;
  bool lock_done_ = false;
  double settle_from_ = 0;
  double kick_t0_ = 0, kick_lateral0_ = 0, kick_angle0_ = 0, next_feedback_s_ = 0;
};

}  // namespace foos::starkick

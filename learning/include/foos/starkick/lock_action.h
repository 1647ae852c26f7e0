// Performing one lock on the rig: wait at a_w with the figure in the ball's lane, turn the
// figure down (a rotary motor primitive) when the ball model's x at t + dt reaches x_w, record
// the ball track around the turn and classify it.
#pragma once

#include <optional>
#include <vector>

#include "foos/starkick/lock.h"
#include "foos/starkick/table_rig.h"

namespace foos::starkick {

struct LockActionConfig {
  double prediction_dt_s = 0.035;  // the ball model looks this far ahead (latency + turn)
  double turn_power = -0.10;       // rotary power of the turn (8 rad/s toward -x)
  double turn_time_s = 0.060;      // then the rotary axis holds
  double observe_s = 0.30;         // the track is recorded this long after the turn
  double give_up_s = 2.0;          // no turn by then: the ball never came
  LockClassifierConfig classifier;
};

struct LockTrial {
  LockFeedback feedback;
  bool turned = false;
  double t_turn_s = 0;
  bool truly_pinned = false;  // ground truth, for the logs only: the learner never reads it
  std::vector<LockTrackSample> track;
};

// What the robot sees at one decision of a lock (and of a slide-kick, trial.h).
struct LockInput {
  double time_s = 0;
  BallEstimate ball;         // invalid: none seen
  double rod_angle_rad = 0;  // the active rod's encoder
  int pinned_by = -1;        // ground truth, logged only (LockTrial::truly_pinned)
};

// The lock as a state machine without a table: started at (a_w, x_w) once the pass is on its
// way, stepped with what the robot sees, it answers the turn command when the ball model's
// prediction reaches x_w and classifies the track once the observation is over (or the ball
// never came). The rig (run_lock), the in-process experiment and foos-starkick all run it.
class LockMachine {
 public:
  explicit LockMachine(const LockActionConfig& config, double rod_x_m, int figure_index);
  void start(double a_w_rad, double x_w_m, double time_s);
  // The turn, on the step it is due; nothing otherwise.
  std::optional<control::RodCommand> step(const LockInput& input);
  bool done() const { return done_; }
  const LockTrial& trial() const { return trial_; }

 private:
  void sample(const LockInput& in);
  LockActionConfig config_;
  double rod_x_m_;
  int figure_;
  double x_w_m_ = 0, t0_ = 0;
  bool done_ = true;
  LockTrial trial_;
};

// Resets the rig, passes a ball at speed_mps and runs the lock at (a_w, x_w). The rig is left in
// the state at the end of the observation (a locked ball pinned under the figure).
LockTrial run_lock(TableRig& rig, const LockActionConfig& config, double a_w_rad, double x_w_m,
                   double speed_mps, double vy_mps = 0.0);

}  // namespace foos::starkick

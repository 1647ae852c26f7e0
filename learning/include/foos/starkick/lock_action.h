// Performing one lock on the rig: wait at a_w with the figure in the ball's lane, turn the
// figure down (a rotary motor primitive) when the ball model's x at t + dt reaches x_w, record
// the ball track around the turn and classify it.
#pragma once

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

// Resets the rig, passes a ball at speed_mps and runs the lock at (a_w, x_w). The rig is left in
// the state at the end of the observation (a locked ball pinned under the figure).
LockTrial run_lock(TableRig& rig, const LockActionConfig& config, double a_w_rad, double x_w_m,
                   double speed_mps, double vy_mps = 0.0);

}  // namespace foos::starkick

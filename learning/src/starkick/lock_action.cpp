#include "foos/starkick/lock_action.h"

namespace foos::starkick {

LockTrial run_lock(TableRig& rig, const LockActionConfig& c, double a_w, double x_w,
                   double speed_mps, double vy_mps) {
  LockTrial trial;
  // y_w follows the ball's lane: the pass is along x, so the rod starts there.
  rig.reset(rig.config().pass.y_m - rig.figure_nominal_y_m(), a_w);
  rig.pass(speed_mps, vy_mps);
  const double t0 = rig.time_s();
  auto sample = [&] {
    const BallEstimate e = rig.sensor().estimate(rig.time_s());
    if (!e.valid) return;
    trial.track.push_back({e.capture_time_s, e.x_m - rig.rod_x_m(), rig.feedback().angle_rad});
  };
  rig.run(c.give_up_s, [&] {
    sample();
    const BallEstimate e = rig.sensor().estimate(rig.time_s());
    if (!e.valid) return true;
    if (predict_x(e, rig.time_s() + c.prediction_dt_s) - rig.rod_x_m() < x_w) return true;
    control::RodCommand turn;
    turn.mode = control::Mode::Primitives;
    turn.rotary_primitives.steps = {{0.0, c.turn_power}};
    turn.rotary_primitives.end_s = c.turn_time_s;
    rig.command(turn);
    trial.turned = true;
    trial.t_turn_s = rig.time_s();
    return false;
  });
  if (!trial.turned) {
    trial.feedback = classify_lock_track(trial.track, t0, c.classifier);
    return trial;
  }
  rig.run(c.observe_s, [&] {
    sample();
    return true;
  });
  trial.truly_pinned = rig.state().ball.pinned_by == rig.figure();
  trial.feedback = classify_lock_track(trial.track, trial.t_turn_s, c.classifier);
  return trial;
}

}  // namespace foos::starkick

#include "foos/starkick/lock_action.h"

namespace foos::starkick {

namespace {

constexpr double kTimeTolerance_s = 1e-9;

}  // namespace

LockMachine::LockMachine(const LockActionConfig& config, double rod_x_m, int figure_index)
    : config_(config), rod_x_m_(rod_x_m), figure_(figure_index) {}

void LockMachine::start(double /*a_w_rad*/, double x_w_m, double time_s) {
  x_w_m_ = x_w_m;
  t0_ = time_s;
  trial_ = LockTrial{};
  done_ = false;
}

void LockMachine::sample(const LockInput& in) {
  if (!in.ball.visible) return;
  trial_.track.push_back({in.ball.capture_time_s, in.ball.x_m - rod_x_m_, in.rod_angle_rad});
}

std::optional<control::RodCommand> LockMachine::step(const LockInput& in) {
  if (done_) return std::nullopt;
  const double now = in.time_s;
  if (!trial_.turned) {
    if (now - t0_ >= config_.give_up_s - kTimeTolerance_s) {  // the ball never came
      trial_.feedback = classify_lock_track(trial_.track, t0_, config_.classifier);
      done_ = true;
      return std::nullopt;
    }
    sample(in);
    if (!in.ball.visible || predict_x(in.ball, now + config_.prediction_dt_s) - rod_x_m_ < x_w_m_)
      return std::nullopt;
    control::RodCommand turn;
    turn.mode = control::Mode::Primitives;
    turn.rotary_primitives.steps = {{0.0, config_.turn_power}};
    turn.rotary_primitives.end_s = config_.turn_time_s;
    trial_.turned = true;
    trial_.t_turn_s = now;
    return turn;
  }
  if (now - trial_.t_turn_s >= config_.observe_s - kTimeTolerance_s) {
    trial_.truly_pinned = in.pinned_by == figure_;
    trial_.feedback = classify_lock_track(trial_.track, trial_.t_turn_s, config_.classifier);
    done_ = true;
    return std::nullopt;
  }
  sample(in);
  return std::nullopt;
}

LockTrial run_lock(TableRig& rig, const LockActionConfig& c, double a_w, double x_w,
                   double speed_mps, double vy_mps) {
  // y_w follows the ball's lane: the pass is along x, so the rod starts there.
  rig.reset(rig.config().pass.y_m - rig.figure_nominal_y_m(), a_w);
  rig.pass(speed_mps, vy_mps);
  LockMachine lock(c, rig.rod_x_m(), rig.figure());
  lock.start(a_w, x_w, rig.time_s());
  // On the camera's frames (the rig's decision period), until the lock is classified.
  rig.run(c.give_up_s + c.observe_s + 1.0, [&] {
    const std::optional<control::RodCommand> turn =
        lock.step({rig.time_s(), rig.sensor().estimate(rig.time_s()), rig.feedback().angle_rad,
                   rig.state().ball.pinned_by});
    if (turn) rig.command(*turn);
    return !lock.done();
  });
  return lock.trial();
}

}  // namespace foos::starkick

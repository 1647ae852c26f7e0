#include <cmath>
#include <stdexcept>

#include "foos/control/players.h"
#include "foos/learning/task.h"
#include "foos/sim2d/frames.h"

namespace foos::learning {

control::ControllerConfig task_controller_config(const sim2d::TableModel& model, int rod) {
  control::ControllerConfig c;
  c.limits.travel_m = model.rods[rod].travel_m;
  return c;
}

sim2d::AxisCommand to_motor_command(const control::AxisOutput& a) {
  return a.hold ? sim2d::AxisCommand::hold_position() : sim2d::AxisCommand::power(a.u);
}

TickTackTask::TickTackTask(const sim2d::TableModel& model, const Config& config)
    : model_(model),
      config_(config),
      rod_(sim2d::rod_of(config.side, sim2d::Role::Midfield)),
      state_(sim2d::initial_state(model_)),
      controller_(task_controller_config(model_, rod_)),
      motors_(sim2d::hold_all()),
      history_(ObservationLayout{{ObservedRod{false, control::Role::Midfield}}, 0}),
      movement_(config.action_space, 1) {
  if (config.side != 0 && config.side != 1)
    throw std::invalid_argument("TickTackTask: side must be 0 (home) or 1 (away)");
  if (config.max_steps < 1 || config.decision_steps < 1)
    throw std::invalid_argument("TickTackTask: max_steps and decision_steps must be >= 1");
}

void TickTackTask::reset(uint64_t seed) {
  rng_.seed(seed);
  state_ = sim2d::initial_state(model_);
  const sim2d::RodModel& rod = model_.rods[rod_];
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // The rod anywhere in its travel, at any angle between hanging and lifted.
  sim2d::place_rod(model_, state_, rod_, u(rng_) * rod.travel_m, u(rng_) * 0.8);
  // The ball at rest in front of or behind the rod, within a figure's reach, anywhere along it.
  const double side_x = (u(rng_) > 0 ? 1.0 : -1.0) * (model_.ball_radius_m + 0.012);
  const double y = u(rng_) * (model_.half_width_m - model_.ball_radius_m - 0.01);
  sim2d::place_ball(state_, rod.x_m + side_x, y);
  controller_ = control::RodController(task_controller_config(model_, rod_));
  motors_ = sim2d::hold_all();
  last_figure_ = -1;
  steps_ = 0;
  tick_tacks_ = 0;
  restart_history();
}

void TickTackTask::restart_history() {
  const control::PlayerView view = control::view_of(model_, state_, config_.side);
  history_.restart(view);
  const control::RodView& r = view.own[static_cast<int>(control::Role::Midfield)];
  movement_.reset({r.lateral_m / model_.rods[rod_].travel_m}, {r.angle_rad});
}

void TickTackTask::observe(float* out) const {
  history_.write(out, nullptr);
}

double TickTackTask::contact_reward(int figure) {
  const bool alternating = last_figure_ >= 0 && std::abs(figure - last_figure_) == 1;
  last_figure_ = figure;
  if (!alternating) return 0.0;
  ++tick_tacks_;
  return 1.0;
}

StepResult TickTackTask::step(const Action& action) {
  const control::RodCommand side_command = rod_command_of(config_.action_space, action, 0, 1);
  controller_.set_command(control::command_to_table_frame(config_.side, side_command),
                          state_.time_s);
  StepResult result;
  if (config_.reward_shaping) result.reward += movement_(action);
  for (int i = 0; i < config_.decision_steps; ++i) {
    const sim2d::RodState& r = state_.rods[rod_];
    const control::RodOutput out =
        controller_.update({state_.time_s, r.lateral.position, r.rotary.position});
    motors_[rod_] = {to_motor_command(out.lateral), to_motor_command(out.rotary)};
    events_.clear();
    sim2d::step(model_, state_, motors_, &events_);
    for (const sim2d::Event& e : events_)
      if (e.type == sim2d::EventType::Touch && e.rod == rod_)
        result.reward += contact_reward(e.figure);  // its index along the rod
    const double dx = std::abs(state_.ball.x_m - model_.rods[rod_].x_m);
    if (!state_.ball.in_play || dx > model_.reach_x_m + config_.reach_margin_m) {
      result.terminal = true;
      break;
    }
  }
  ++steps_;
  history_.push(control::view_of(model_, state_, config_.side));
  if (!result.terminal && steps_ >= config_.max_steps) result.truncated = true;
  return result;
}

}  // namespace foos::learning

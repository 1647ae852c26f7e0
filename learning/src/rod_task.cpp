#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "foos/control/players.h"
#include "foos/learning/task.h"
#include "foos/sim2d/frames.h"

namespace foos::learning {

namespace {

int checked_side(const std::string& name, int side, int max_steps, int decision_steps) {
  if (side != 0 && side != 1)
    throw std::invalid_argument(name + ": side must be 0 (home) or 1 (away)");
  if (max_steps < 1 || decision_steps < 1)
    throw std::invalid_argument(name + ": max_steps and decision_steps must be >= 1");
  return side;
}

}  // namespace

RodTask::RodTask(const std::string& name, const sim2d::TableModel& model, int side,
                 ActionSpace action_space, int max_steps, int decision_steps,
                 std::vector<control::Role> roles, const ObservationLayout& layout)
    : model_(model),
      state_(sim2d::initial_state(model_)),
      side_(checked_side(name, side, max_steps, decision_steps)),
      action_space_(action_space),
      max_steps_(max_steps),
      decision_steps_(decision_steps),
      roles_(std::move(roles)),
      loop_(model_),
      history_(layout),
      movement_(action_space, static_cast<int>(roles_.size())) {
  for (control::Role r : roles_) drive(sim2d::rod_of(side_, r));
}

void RodTask::set_discrete_power(const DiscretePower& power) {
  validate(power, "discrete_power");
  discrete_power_ = power;
}

int RodTask::drive(int rod) {
  driven_.push_back(rod);
  loop_.drive_only(driven_);  // the others hold, and cost no controller step
  return static_cast<int>(driven_.size()) - 1;
}

void RodTask::reset_controller(int k) {
  loop_.side(sim2d::rod_side(driven_[k])).reset(sim2d::rod_role(driven_[k]));
}

void RodTask::start_episode() {
  loop_.reset();
  steps_ = 0;
  restart_history();
}

void RodTask::restart_history() {
  const control::PlayerView view = control::view_of(model_, state_, side_);
  history_.restart(view);
  std::vector<double> lateral_fraction, angle_rad;
  for (control::Role role : roles_) {
    const control::RodView& r = view.own[static_cast<int>(role)];
    lateral_fraction.push_back(r.lateral_m / model_.rods[sim2d::rod_of(side_, role)].travel_m);
    angle_rad.push_back(r.angle_rad);
  }
  movement_.reset(lateral_fraction, angle_rad);
}

void RodTask::observe(float* out) const {
  const std::vector<float> extra = extra_inputs();
  history_.write(out, extra.empty() ? nullptr : extra.data());
}

std::vector<control::RodCommand> RodTask::side_commands(const Action& action) const {
  const int n = static_cast<int>(roles_.size());
  std::vector<control::RodCommand> commands;
  for (int k = 0; k < n; ++k)
    commands.push_back(rod_command_of(action_space_, action, k, n, discrete_power_));
  return commands;
}

double RodTask::start_decision(const std::vector<control::RodCommand>& commands,
                               const Action& action, bool shaping) {
  for (size_t k = 0; k < commands.size(); ++k)
    loop_.side(side_).command(roles_[k], commands[k], state_.time_s);
  return shaping ? movement_(action) : 0.0;
}

void RodTask::physics_step() {
  events_.clear();
  loop_.step(model_, state_, &events_);
}

bool RodTask::ball_out_of_reach(int rod, double margin_m) const {
  const double dx = std::abs(state_.ball.x_m - model_.rods[rod].x_m);
  return !state_.ball.in_play || dx > model_.reach_x_m + margin_m;
}

bool RodTask::episode_over(const control::PlayerView& view,
                           const std::vector<sim2d::Event>& events) const {
  if (!view.ball.visible) return true;
  for (const sim2d::Event& e : events)
    if (e.type == sim2d::EventType::Stuck) return true;
  double lo = 1e9, hi = -1e9;
  for (control::Role r : roles_) {
    const double x =
        sim2d::side_sign(side_) * model_.config.rods[sim2d::rod_of(side_, r)].x_m;  // side frame
    lo = std::min(lo, x), hi = std::max(hi, x);
  }
  const double margin = model_.reach_x_m + reach_margin_m();
  return view.ball.x_m < lo - margin || view.ball.x_m > hi + margin;
}

bool RodTask::end_decision() {
  ++steps_;
  history_.push(control::view_of(model_, state_, side_));
  return steps_ >= max_steps_;
}

}  // namespace foos::learning

#include <cmath>

#include "foos/control/players.h"
#include "foos/learning/task.h"
#include "foos/sim2d/frames.h"

namespace foos::learning {

TickTackTask::TickTackTask(const sim2d::TableModel& model, const Config& config)
    : RodTask("TickTackTask", model, config.side, config.action_space, config.max_steps,
              config.decision_steps, {control::Role::Midfield},
              ObservationLayout{{ObservedRod{false, control::Role::Midfield}}, 0}),
      config_(config),
      rod_(sim2d::rod_of(config.side, sim2d::Role::Midfield)) {
  set_discrete_power(config.discrete_power);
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
  last_figure_ = -1;
  tick_tacks_ = 0;
  start_episode();
}

double TickTackTask::contact_reward(int figure) {
  const bool alternating = last_figure_ >= 0 && std::abs(figure - last_figure_) == 1;
  last_figure_ = figure;
  if (!alternating) return 0.0;
  ++tick_tacks_;
  return 1.0;
}

StepResult TickTackTask::step(const Action& action) {
  return decide_on_rod(action, config_.reward_shaping, rod_, config_.reach_margin_m,
                       [this](double& reward) {
                         for (const sim2d::Event& e : events())
                           if (e.type == sim2d::EventType::Touch && e.rod == rod_)
                             reward += contact_reward(e.figure);  // its index along the rod
                       });
}

}  // namespace foos::learning

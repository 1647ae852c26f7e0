#include "foos/learning/dribble.h"

#include <cmath>
#include <stdexcept>

#include "foos/control/players.h"
#include "foos/sim2d/frames.h"

namespace foos::learning {

DribbleTask::DribbleTask(const sim2d::TableModel& model, const Config& config)
    : RodTask("DribbleTask", model, config.side, config.action_space, config.max_steps,
              config.decision_steps, {control::Role::Midfield},
              ObservationLayout{{ObservedRod{false, control::Role::Midfield}}, kPairs}),
      config_(config),
      rod_(sim2d::rod_of(config.side, sim2d::Role::Midfield)),
      figures_(model_.rods[rod_].figure_count),
      lesson_(config.lesson),
      active_lesson_(config.lesson) {
  if (figures_ != kPairs + 1)
    throw std::invalid_argument("DribbleTask: the midfield rod must have 5 figures");
  if (config.retarget_delay_s < 0)
    throw std::invalid_argument("DribbleTask: retarget_delay_s must be >= 0");
  set_discrete_power(config.discrete_power);
  set_lesson(config.lesson);
  active_lesson_ = lesson_;
}

void DribbleTask::set_lesson(int lesson) {
  if (lesson < 0 || lesson >= kLessons)
    throw std::invalid_argument("DribbleTask: lesson must be in 0.." +
                                std::to_string(kLessons - 1) + ", got " + std::to_string(lesson));
  lesson_ = lesson;
}

int DribbleTask::side_figure(int table_figure) const {
  return config_.side == 0 ? table_figure : figures_ - 1 - table_figure;
}

std::vector<float> DribbleTask::extra_inputs() const {
  std::vector<float> v(kPairs, 0.0f);
  v[target_] = 1.0f;
  return v;
}

void DribbleTask::set_target(int pair) {
  if (pair < 0 || pair >= kPairs) throw std::invalid_argument("DribbleTask: no such pair");
  target_ = pair;
  dribble_pending_ = true;
  retarget_at_s_ = -1;
}

// A pair that shares no figure with `pair`, so that the ball must travel along the rod.
int DribbleTask::draw_target_away_from(int pair) {
  std::vector<int> choices;
  for (int q = 0; q < kPairs; ++q)
    if (std::abs(q - pair) >= 2) choices.push_back(q);
  return choices[std::uniform_int_distribution<size_t>(0, choices.size() - 1)(rng_)];
}

void DribbleTask::reset(uint64_t seed) {
  rng_.seed(seed);
  active_lesson_ = lesson_;
  state_ = sim2d::initial_state(model_);
  const sim2d::RodModel& rod = model_.rods[rod_];
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Drawn in the side frame (sign), so that a seed gives mirrored episodes on the two sides.
  const double sign = sim2d::side_sign(config_.side);
  const double lateral = u(rng_) * rod.travel_m, angle = u(rng_) * 0.8;
  sim2d::place_rod(model_, state_, rod_, sign * lateral, sign * angle);
  // The ball at rest in front of or behind the rod, in the lane only figure f0 reaches
  // (within 25 mm of its centre), and a requested pair without f0.
  const int f0 = std::uniform_int_distribution<int>(0, figures_ - 1)(rng_);
  const int table_f0 = side_figure(f0);  // the map is its own inverse
  const double side_x = sign * (u(rng_) > 0 ? 1.0 : -1.0) * (model_.ball_radius_m + 0.012);
  const double y = model_.figures[rod.first_figure + table_f0].y_on_rod_m + sign * 0.025 * u(rng_);
  sim2d::place_ball(state_, rod.x_m + side_x, y);
  std::vector<int> pairs;
  for (int p = 0; p < kPairs; ++p)
    if (f0 != p && f0 != p + 1) pairs.push_back(p);
  set_target(pairs[std::uniform_int_distribution<size_t>(0, pairs.size() - 1)(rng_)]);
  last_figure_ = -1;
  tick_tacks_ = target_tick_tacks_ = dribbles_ = target_changes_ = 0;
  start_episode();
}

double DribbleTask::contact_reward(int figure) {
  double reward = 0;
  if (last_figure_ >= 0 && std::abs(figure - last_figure_) == 1) {
    ++tick_tacks_;
    if (in_target(figure) && in_target(last_figure_)) {
      ++target_tick_tacks_;
      reward += 1.0;
    }
  }
  if (dribble_pending_ && in_target(figure) && last_figure_ >= 0 && !in_target(last_figure_)) {
    ++dribbles_;
    reward += 3.0;
    dribble_pending_ = false;
    const bool change = active_lesson_ == 2 || (active_lesson_ == 1 && target_changes_ == 0);
    if (change) retarget_at_s_ = state_.time_s + config_.retarget_delay_s;
  }
  last_figure_ = figure;
  return reward;
}

StepResult DribbleTask::step(const Action& action) {
  return decide_on_rod(action, config_.reward_shaping, rod_, config_.reach_margin_m,
                       [this](double& reward) {
                         for (const sim2d::Event& e : events())
                           if (e.type == sim2d::EventType::Touch && e.rod == rod_)
                             reward += contact_reward(side_figure(e.figure));
                         if (retarget_at_s_ >= 0 && state_.time_s >= retarget_at_s_) {
                           set_target(draw_target_away_from(target_));
                           ++target_changes_;
                         }
                       });
}

}  // namespace foos::learning

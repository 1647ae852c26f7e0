#include "foos/learning/task_factory.h"

#include <stdexcept>

#include "foos/learning/dribble.h"
#include "foos/learning/forward_pass.h"

namespace foos::learning {

namespace {

// T's Config with what every task takes from hp (side, action space, shaping), then `more`.
template <class T, class More>
std::unique_ptr<Task> make(const Hyperparameters& hp, const sim2d::TableModel& model, int side,
                           More more) {
  typename T::Config c;
  c.side = side;
  c.action_space = hp.action_space;
  c.reward_shaping = hp.reward_shaping;
  c.discrete_power = hp.discrete_power;
  more(c);
  return std::make_unique<T>(model, c);
}

}  // namespace

Hyperparameters task_settings_of(const Policy& policy) {
  Hyperparameters hp;
  hp.task = policy.task;
  hp.action_space = policy.action_space;
  hp.discrete_power = policy.discrete_power;
  return hp;
}

std::unique_ptr<Task> make_task(const Hyperparameters& hp, const sim2d::TableModel& model,
                                int side) {
  if (hp.task == "tick_tack") return make<TickTackTask>(hp, model, side, [](auto&) {});
  if (hp.task == "dribble")
    return make<DribbleTask>(hp, model, side, [&](auto& c) { c.lesson = hp.lesson; });
  if (hp.task == "forward_pass")
    return make<ForwardPassTask>(hp, model, side, [&](auto& c) {
      c.opponent = hp.opponent;
      c.lesson = hp.lesson;
      c.rewards = hp.pass_rewards;
    });
  throw std::invalid_argument("make_task: no task named \"" + hp.task + "\" is built yet");
}

}  // namespace foos::learning

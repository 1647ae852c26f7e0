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

namespace {

// Every task by name: adding a task is its class plus one line here (docs/spec.md, "Extension
// points"); task_names(), make_task, foos train, foos eval and foos-agent follow.
using TaskFactory = std::unique_ptr<Task> (*)(const Hyperparameters&, const sim2d::TableModel&,
                                              int side);
struct TaskEntry {
  const char* name;
  TaskFactory make;
};
const TaskEntry kTasks[] = {
    {"tick_tack", [](const Hyperparameters& hp, const sim2d::TableModel& m,
                     int side) { return make<TickTackTask>(hp, m, side, [](auto&) {}); }},
    {"dribble",
     [](const Hyperparameters& hp, const sim2d::TableModel& m, int side) {
       return make<DribbleTask>(hp, m, side, [&](auto& c) { c.lesson = hp.lesson; });
     }},
    {"forward_pass",
     [](const Hyperparameters& hp, const sim2d::TableModel& m, int side) {
       return make<ForwardPassTask>(hp, m, side, [&](auto& c) {
         c.opponent = hp.opponent;
         c.lesson = hp.lesson;
         c.rewards = hp.pass_rewards;
       });
     }},
};

}  // namespace

const std::vector<std::string>& task_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const TaskEntry& t : kTasks) n.push_back(t.name);
    return n;
  }();
  return names;
}

std::unique_ptr<Task> make_task(const Hyperparameters& hp, const sim2d::TableModel& model,
                                int side) {
  for (const TaskEntry& t : kTasks)
    if (hp.task == t.name) return t.make(hp, model, side);
  throw std::invalid_argument("make_task: no task named \"" + hp.task + "\" is built yet");
}

}  // namespace foos::learning

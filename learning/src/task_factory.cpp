#include "foos/learning/task_factory.h"

#include <stdexcept>

#include "foos/learning/dribble.h"
#include "foos/learning/forward_pass.h"

namespace foos::learning {

std::unique_ptr<Task> make_task(const Hyperparameters& hp, const sim2d::TableModel& model,
                                int side) {
  if (hp.task == "tick_tack") {
    TickTackTask::Config c;
    c.side = side;
    c.action_space = hp.action_space;
    c.reward_shaping = hp.reward_shaping;
    return std::make_unique<TickTackTask>(model, c);
  }
  if (hp.task == "dribble") {
    DribbleTask::Config c;
    c.side = side;
    c.action_space = hp.action_space;
    c.reward_shaping = hp.reward_shaping;
    c.lesson = hp.lesson;
    return std::make_unique<DribbleTask>(model, c);
  }
  if (hp.task == "forward_pass") {
    ForwardPassTask::Config c;
    c.side = side;
    c.action_space = hp.action_space;
    c.reward_shaping = hp.reward_shaping;
    c.opponent = hp.opponent;
    c.lesson = hp.lesson;
    return std::make_unique<ForwardPassTask>(model, c);
  }
  throw std::invalid_argument("make_task: no task named \"" + hp.task + "\" is built yet");
}

}  // namespace foos::learning

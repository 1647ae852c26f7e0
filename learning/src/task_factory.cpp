#include "foos/learning/task_factory.h"

#include <stdexcept>

namespace foos::learning {

std::unique_ptr<Task> make_task(const Hyperparameters& hp, const sim2d::TableModel& model,
                                int side) {
  if (hp.task == "tick_tack") {
    TickTackTask::Config c;
    c.side = side;
    c.action_space = hp.action_space;
    return std::make_unique<TickTackTask>(model, c);
  }
  throw std::invalid_argument("make_task: no task named \"" + hp.task + "\" is built yet");
}

}  // namespace foos::learning

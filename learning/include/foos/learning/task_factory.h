// The tasks a training file can name (Hyperparameters::task), built from its settings.
#pragma once

#include <memory>

#include "foos/learning/checkpoint.h"
#include "foos/learning/hyperparameters.h"
#include "foos/learning/task.h"
#include "foos/sim2d/table_model.h"

namespace foos::learning {

// The task hp.task with hp's action space, shaping, opponent and lesson, for the agent on
// `side` (0 home, 1 away). Throws std::invalid_argument for a task it does not know.
std::unique_ptr<Task> make_task(const Hyperparameters& hp, const sim2d::TableModel& model,
                                int side = 0);

// The settings that a trained policy's task is played with (foos eval, foos-agent): its task,
// action space and discrete power levels; the rest (opponent, lesson, shaping) defaults.
Hyperparameters task_settings_of(const Policy& policy);

}  // namespace foos::learning

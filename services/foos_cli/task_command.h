// `foos task NAME [--diagram]`: what a learning task shows its agent and asks of it (observation
// layout, actions, lessons, metrics), and for the forward pass its episode state machine as
// Graphviz DOT.
#pragma once

#include "command.h"

namespace foos::cli {
Command add_task_command(CLI::App& foos);
}

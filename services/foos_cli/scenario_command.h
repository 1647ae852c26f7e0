// `foos scenario FILE.yaml`: runs a scenario file (foos/control/scenario.h) and prints its events.
#pragma once

#include "command.h"

namespace foos::cli {

Command add_scenario_command(CLI::App& foos);

}  // namespace foos::cli

// `foos up CLUSTER.yaml`: starts the processes a cluster file lists and supervises them until the
// main one ends or Ctrl-C (foos/launcher/launcher.h).
#pragma once

#include "command.h"

namespace foos::cli {

Command add_up_command(CLI::App& foos);

}  // namespace foos::cli

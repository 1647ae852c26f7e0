// `foos train`: see train_command.cpp.
#pragma once

#include "command.h"

namespace foos::cli {
Command add_train_command(CLI::App& foos);
}

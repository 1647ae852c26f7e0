// `foos eval`: see eval_command.cpp.
#pragma once

#include "command.h"

namespace foos::cli {
Command add_eval_command(CLI::App& foos);
}

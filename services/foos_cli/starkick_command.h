// `foos starkick`: see starkick_command.cpp.
#pragma once

#include "command.h"

namespace foos::cli {
Command add_starkick_command(CLI::App& foos);
}

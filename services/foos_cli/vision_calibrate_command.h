// `foos vision calibrate`: see vision_calibrate_command.cpp.
#pragma once

#include "command.h"

namespace foos::cli {
Command add_vision_calibrate_command(CLI::App& vision);
}

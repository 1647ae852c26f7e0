// `foos vision track`: see vision_track_command.cpp.
#pragma once

#include "command.h"

namespace foos::cli {
Command add_vision_track_command(CLI::App& vision);
}

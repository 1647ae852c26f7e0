// `foos render FILE --video OUT.mp4`: turns a recording's table states into a video at a fixed
// frame rate of simulated time, and the final state into a PNG.
#pragma once

#include "command.h"

namespace foos::cli {

Command add_render_command(CLI::App& foos);

}  // namespace foos::cli

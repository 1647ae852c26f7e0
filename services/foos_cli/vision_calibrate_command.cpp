// (being written)
#include "vision_calibrate_command.h"

namespace foos::cli {
Command add_vision_calibrate_command(CLI::App& vision) {
  Command c;
  c.app = vision.add_subcommand("calibrate", "(not yet)");
  c.run = [] { return kExitFailed; };
  return c;
}
}  // namespace foos::cli

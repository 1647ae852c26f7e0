// (being written)
#include "vision_track_command.h"

namespace foos::cli {
Command add_vision_track_command(CLI::App& vision) {
  Command c;
  c.app = vision.add_subcommand("track", "(not yet)");
  c.run = [] { return kExitFailed; };
  return c;
}
}  // namespace foos::cli

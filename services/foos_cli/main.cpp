// `foos`: the project's command line tool. Each subcommand lives in its own file and registers
// itself here; main() only parses and dispatches.
#include <CLI/CLI.hpp>
#include <iostream>
#include <vector>

#include "command.h"
#include "demo_command.h"
#include "eval_command.h"
#include "plot_command.h"
#include "recording_command.h"
#include "render_command.h"
#include "replay_command.h"
#include "scenario_command.h"
#include "starkick_command.h"
#include "task_command.h"
#include "teleop_command.h"
#include "train_command.h"
#include "up_command.h"
#include "vision_calibrate_command.h"
#include "vision_track_command.h"

int main(int argc, char** argv) {
  using namespace foos::cli;
  CLI::App foos{"Foos: a robotic table football simulator", "foos"};
  foos.set_version_flag("--version", FOOS_VERSION);
  // At most one, not exactly one: CLI11 would then call `foos bogus` a missing subcommand
  // instead of naming the word it did not expect.
  foos.require_subcommand(0, 1);
  CLI::App* vision = foos.add_subcommand("vision", "camera calibration and offline ball tracking");
  vision->require_subcommand(1);
  CLI::App* recording =
      foos.add_subcommand("recording", "convert old recordings, and say what a recording holds");
  recording->require_subcommand(1);
  const std::vector<Command> commands = {
      add_scenario_command(foos),
      add_up_command(foos),
      add_replay_command(foos),
      add_render_command(foos),
      add_train_command(foos),
      add_starkick_command(foos),
      add_demo_command(foos),
      add_teleop_command(foos),
      add_eval_command(foos),
      add_plot_command(foos),
      add_task_command(foos),
      add_vision_calibrate_command(*vision),
      add_vision_track_command(*vision),
      add_recording_convert_command(*recording),
      add_recording_info_command(*recording),
  };
  try {
    foos.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = foos.exit(e);
    if (code == 0) return kExitOk;  // --help, --version
    std::cerr << "Run 'foos --help' to see the commands.\n";
    return kExitBadInput;
  }
  for (const Command& c : commands)
    if (c.app->parsed()) return c.run();
  std::cerr << "A subcommand is required.\nRun 'foos --help' to see the commands.\n";
  return kExitBadInput;
}

// `foos replay FILE`: republishes a recording's samples on their DDS topics at the recorded
// pace (foos/recording/recording.h), for viewers, agents and a second recorder.
#pragma once

#include "command.h"

namespace foos::cli {

Command add_replay_command(CLI::App& foos);

}  // namespace foos::cli

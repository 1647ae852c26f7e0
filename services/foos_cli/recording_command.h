// `foos recording convert OLD NEW`: a FOOSREC1 (protobuf) recording to the FOOSREC2 format, and
// `foos recording info FILE`: what a recording holds (header, chunks, samples per topic) and
// whether it is whole (foos/recording/recording.h, docs/spec.md section 6).
#pragma once

#include "command.h"

namespace foos::cli {

Command add_recording_convert_command(CLI::App& recording);
Command add_recording_info_command(CLI::App& recording);

}  // namespace foos::cli

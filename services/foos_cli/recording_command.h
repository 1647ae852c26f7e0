// `foos recording convert OLD NEW`: a FOOSREC1 (protobuf) recording to the FOOSREC2 format, and
// `foos recording info FILE`: what a recording holds (header, chunks, samples per topic) and
// whether it is whole (foos/recording/recording.h, docs/spec.md section 6).
#pragma once

#include "command.h"
#include "foos/recording/recording.h"

namespace foos::cli {

// --salvage, for the commands that read a recording: the reader's mode.
inline recording::RecordingReader::Mode read_mode(bool salvage) {
  return salvage ? recording::RecordingReader::Mode::kSalvage
                 : recording::RecordingReader::Mode::kStrict;
}
// Each damage a salvaging reader skipped, on stderr as "COMMAND: salvaged: ...; read on at byte
// N": a salvaged read is not an error, but it is said.
void print_salvaged(const char* command, const recording::RecordingReader& reader);

Command add_recording_convert_command(CLI::App& recording);
Command add_recording_info_command(CLI::App& recording);

}  // namespace foos::cli

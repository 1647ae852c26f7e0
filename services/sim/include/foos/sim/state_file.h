// foos-sim's state file: what a restarted simulator resumes from (SimTable::Saved), as text
// with a format line and a CRC-32 last, replaced atomically. A kill leaves the last whole file;
// a file that is cut, damaged or of another format is refused naming the path and what is
// wrong, never half read.
#pragma once

#include <optional>
#include <string>

#include "foos/sim/sim_table.h"

namespace foos::sim {

inline constexpr const char* kStateFormat = "foos-sim state 1";

std::string encode(const SimTable::Saved& saved);
// Throws std::invalid_argument naming the line or field (`where` starts the message: the path).
SimTable::Saved decode_saved(const std::string& text, const std::string& where);

// Writes the file atomically (its rename; no disk flush: it is written every second of table
// time and on every goal, and guards against a killed process, not a power cut).
void save_state_file(const std::string& path, const SimTable::Saved& saved);
// The saved table, nothing when there is no file; throws std::invalid_argument for a file
// that cannot be read or decoded, naming the path.
std::optional<SimTable::Saved> load_state_file(const std::string& path);

}  // namespace foos::sim

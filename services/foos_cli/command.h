// What every `foos` subcommand gives main(): its CLI11 app, and what to run once it was the one
// on the command line.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace foos::cli {

struct Command {
  CLI::App* app = nullptr;   // owned by the parent app
  std::function<int()> run;  // returns the process's exit code
};

// Exit codes shared by the subcommands.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;    // the command ran and could not finish (I/O, ...)
inline constexpr int kExitBadInput = 2;  // the command line or a config file was refused

}  // namespace foos::cli

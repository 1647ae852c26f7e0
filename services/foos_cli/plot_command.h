// `foos plot lines|dist|bars OUT.png --series FILE.csv[:LABEL[:COLUMN]] ...`: results plots
// from CSV logs (training progress, foos eval episodes, summaries).
#pragma once

#include "command.h"

namespace foos::cli {
Command add_plot_command(CLI::App& foos);
}

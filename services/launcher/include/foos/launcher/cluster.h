// Cluster files (deploy/clusters/*.yaml): the processes `foos up` starts, read strictly, with every
// ${VAR} resolved at load so that a typo is refused before anything runs.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "foos/config/yaml_config.h"

namespace foos::launcher {

enum class RestartPolicy { kNever, kOnFailure, kAlways };
const char* to_string(RestartPolicy policy);  // as in the file: never, on-failure, always

// An ordered list of NAME=VALUE pairs; the file's order is kept so that it reads back the same.
using EnvList = std::vector<std::pair<std::string, std::string>>;

struct ProcessSpec {
  std::string name;                  // [A-Za-z0-9_.-]+, unique in the cluster
  std::vector<std::string> command;  // argv after substitution; command[0] is looked up in PATH
                                     // when it has no '/'
  EnvList env;                       // on top of the launcher's environment and the cluster's env
  RestartPolicy restart = RestartPolicy::kOnFailure;
  int max_restarts = -1;  // restarts in a row (the count resets with the backoff); -1: no limit
  bool main = false;      // its exit ends the cluster, with its status
  std::vector<std::string> depends_on;  // earlier processes that must be running before it starts
  double start_delay_s = 0;  // wait after the previous process (and the dependencies) started
};

struct Cluster {
  std::string name;
  std::string file;  // where it was read from, for messages
  EnvList env;       // for every process
  std::vector<ProcessSpec> processes;
};

// Where a ${VAR} gets its value, strongest first: `overrides` (--set, --realtime), the launcher's
// environment (when `from_environment`), the cluster file's `vars:`, then `defaults`.
struct Vars {
  std::map<std::string, std::string> overrides;
  std::map<std::string, std::string> defaults;
  bool from_environment = true;
};

// The path of the running executable (/proc/self/exe).
std::filesystem::path current_executable();

// The built-in defaults: FOOS_BIN (the folder of `executable`), FOOS_ROOT (the source tree of the
// build folder holding FOOS_BIN, else the current folder), OUT=out, CLOCK=lockstep.
std::map<std::string, std::string> default_vars(const std::filesystem::path& executable);

// Reads and checks a cluster file; a refused file throws config::ConfigError naming the file and
// key path ("match.yaml: cluster.processes[2].restart: must be one of ...").
Cluster load_cluster(const std::string& file, const Vars& vars);
// The same from text, `name` standing for the file in messages (tests).
Cluster load_cluster_string(const std::string& text, const std::string& name, const Vars& vars);

// Keeps only the named processes (several hosts each run a part of one cluster file). A
// dependency on a process left out is dropped: it runs elsewhere. Unknown names throw
// std::invalid_argument.
Cluster select_processes(const Cluster& cluster, const std::vector<std::string>& names);

// Replaces ${NAME} and ${NAME:-fallback} through `lookup`; "$$" is a literal '$' and any other
// '$' is kept as it is (so shell snippets like "$1" or "$(...)" pass through). An unknown name or
// an unclosed "${" throws std::invalid_argument with the reason.
std::string substitute(const std::string& text,
                       const std::function<const std::string*(const std::string&)>& lookup);

}  // namespace foos::launcher

#include "up_command.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "foos/launcher/launcher.h"

namespace foos::cli {

namespace {

struct UpOptions {
  std::string file;
  bool realtime = false;
  std::vector<std::string> sets;
  std::vector<std::string> only;
  double grace_s = 3.0;
  bool quiet = false;
  bool dry_run = false;
  // --secure: run with DDS Security, identities from this folder (made when it has none).
  std::optional<std::string> security_dir;
};

// As a shell would need it, so that a --dry-run line can be pasted.
std::string shell_quote(const std::string& s) {
  const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string_view("_-./:=,+@%").find(c) != std::string_view::npos;
  });
  if (plain) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

void print_cluster(const launcher::Cluster& cluster) {
  std::printf("cluster %s (%s)\n", cluster.name.c_str(), cluster.file.c_str());
  for (const auto& [name, value] : cluster.env)
    std::printf("  env %s=%s\n", name.c_str(), shell_quote(value).c_str());
  for (const launcher::ProcessSpec& p : cluster.processes) {
    std::string line;
    for (const auto& [name, value] : p.env) line += name + "=" + shell_quote(value) + " ";
    for (const auto& a : p.command) line += shell_quote(a) + " ";
    line.pop_back();
    std::printf("%s: %s\n", p.name.c_str(), line.c_str());
    std::string how = std::string("restart ") + launcher::to_string(p.restart);
    if (p.max_restarts >= 0) how += ", max_restarts " + std::to_string(p.max_restarts);
    if (p.main) how = "main (its exit ends the cluster)";
    if (!p.depends_on.empty()) {
      how += ", depends on";
      for (const auto& d : p.depends_on) how += " " + d;
    }
    if (p.start_delay_s > 0)
      how += ", start delay " + config::format_number(p.start_delay_s) + " s";
    std::printf("  %s\n", how.c_str());
  }
}

launcher::Vars make_vars(const UpOptions& options) {
  launcher::Vars vars;
  vars.defaults = launcher::default_vars(launcher::current_executable());
  for (const std::string& s : options.sets) {
    const size_t eq = s.find('=');
    const std::string name = s.substr(0, eq);
    const bool valid = eq != std::string::npos && !name.empty() &&
                       !std::isdigit(static_cast<unsigned char>(name[0])) &&
                       std::all_of(name.begin(), name.end(), [](char c) {
                         return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                       });
    if (!valid) throw std::invalid_argument("--set " + s + ": expected NAME=VALUE");
    vars.overrides[name] = s.substr(eq + 1);
  }
  if (options.realtime) vars.overrides["CLOCK"] = "realtime";
  return vars;
}

// --secure's folder: as given, or OUT/security (OUT: --set, the environment, else "out").
std::string security_dir_of(const UpOptions& options) {
  if (options.security_dir && !options.security_dir->empty()) return *options.security_dir;
  std::string out = "out";
  if (const char* e = std::getenv("OUT"); e && *e) out = e;
  for (const std::string& s : options.sets)
    if (s.rfind("OUT=", 0) == 0) out = s.substr(4);
  return out + "/security";
}

// Every process of the cluster runs with DDS Security from `dir` (FOOS_SECURITY_DIR), whose
// identities deploy/security/make-certs.sh makes first, or brings up to date (it keeps what
// is current), when the folder has no CA or the CA is make-certs.sh's own (its key is there).
// A folder with a CA certificate but not its key is someone's own PKI: left as it is.
void secure(launcher::Cluster& cluster, const std::string& dir, bool make) {
  const std::filesystem::path abs = std::filesystem::absolute(dir);
  const bool own_pki =
      std::filesystem::exists(abs / "ca.pem") && !std::filesystem::exists(abs / "ca.key");
  if (make && !own_pki) {
    const std::string root = launcher::default_vars(launcher::current_executable()).at("FOOS_ROOT");
    const std::string cmd = shell_quote(root + "/deploy/security/make-certs.sh") + " " +
                            shell_quote(abs.string()) + " > /dev/null";
    std::fflush(nullptr);
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("--secure: " + cmd + " failed");
  }
  cluster.env.emplace_back("FOOS_SECURITY_DIR", abs.string());
}

bool colour_for(int fd) {
  return ::isatty(fd) && !std::getenv("NO_COLOR");
}

int run(const UpOptions& options) {
  launcher::Cluster cluster;
  try {
    cluster = launcher::load_cluster(options.file, make_vars(options));
    if (!options.only.empty()) cluster = launcher::select_processes(cluster, options.only);
  } catch (const std::exception& e) {  // ConfigError, a bad --set or --only
    std::fprintf(stderr, "foos up: %s\n", e.what());
    return kExitBadInput;
  }
  try {
    if (options.security_dir) secure(cluster, security_dir_of(options), !options.dry_run);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "foos up: %s\n", e.what());
    return kExitFailed;
  }
  if (options.dry_run) {
    print_cluster(cluster);
    return kExitOk;
  }
  try {
    launcher::LauncherOptions lo;
    lo.grace_s = options.grace_s;
    lo.quiet = options.quiet;
    lo.colour_out = colour_for(STDOUT_FILENO);
    lo.colour_err = colour_for(STDERR_FILENO);
    std::fflush(nullptr);  // the launcher writes to the descriptors directly
    launcher::Launcher up(std::move(cluster), lo);
    launcher::StopOnSignals on_signals(up);
    return up.run().exit_code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "foos up: %s\n", e.what());
    return kExitFailed;
  }
}

}  // namespace

Command add_up_command(CLI::App& foos) {
  // Shared with the callback, which runs after parsing, when this function has returned.
  auto options = std::make_shared<UpOptions>();
  CLI::App* app = foos.add_subcommand(
      "up",
      "Start the processes of a cluster file, each line of their output behind its name; "
      "restart the crashed ones; Ctrl-C stops them all (see deploy/README.md)");
  app->add_option("cluster", options->file, "Cluster YAML file (deploy/clusters/)")->required();
  app->add_flag("--realtime", options->realtime,
                "Set ${CLOCK} to realtime (paced by the wall clock) instead of lockstep");
  app->add_option("--set", options->sets,
                  "Set a ${NAME} of the cluster file, over the environment and the file's vars; "
                  "repeat for several")
      ->type_name("NAME=VALUE")
      ->allow_extra_args(false);
  app->add_option("--only", options->only,
                  "Start only these processes (comma separated), e.g. this host's part")
      ->type_name("NAME,...")
      ->delimiter(',')
      ->allow_extra_args(false);
  app->add_option("--grace-s", options->grace_s,
                  "Seconds between SIGTERM and SIGKILL when stopping")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app->add_flag("--quiet,-q", options->quiet,
                "Only the processes' output and errors: no start, exit or summary lines");
  app->add_option_function<std::string>(
         "--secure", [options](const std::string& dir) { options->security_dir = dir; },
         "Run every process with DDS Security (docs/threat-model.md), its identities from DIR "
         "(--secure=DIR; default OUT/security), which deploy/security/make-certs.sh fills first "
         "if it has "
         "no CA; without it the bus is open and every process says UNSECURED")
      ->type_name("[DIR]")
      ->expected(0, 1)
      ->default_str("");
  app->add_flag("--dry-run", options->dry_run,
                "Print the processes with every ${NAME} resolved, and start nothing");
  return {app, [options] { return run(*options); }};
}

}  // namespace foos::cli

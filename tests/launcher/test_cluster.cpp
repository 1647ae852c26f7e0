// Cluster files: what is read, what is refused (with the key path), and ${VAR} substitution.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "foos/launcher/cluster.h"

namespace foos::launcher {
namespace {

Vars hermetic(std::map<std::string, std::string> overrides = {}) {
  Vars v;
  v.from_environment = false;
  v.defaults = {{"FOOS_BIN", "/opt/foos/bin"},
                {"FOOS_ROOT", "/opt/foos"},
                {"OUT", "out"},
                {"CLOCK", "lockstep"}};
  v.overrides = std::move(overrides);
  return v;
}

Cluster load(const std::string& text, const Vars& vars = hermetic()) {
  return load_cluster_string(text, "match.yaml", vars);
}

// The message of the ConfigError that loading `text` throws ("" if it loads).
std::string refusal(const std::string& text, const Vars& vars = hermetic()) {
  try {
    load(text, vars);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

const char* const kTwo = R"(
cluster:
  name: match
  vars: {TABLE_ID: table-1, LOG: "${OUT}/logs"}
  env: {FASTDDS_DEFAULT_PROFILES_FILE: "${FOOS_ROOT}/deploy/dds/localhost.xml"}
  processes:
    - name: sim
      command: ["${FOOS_BIN}/foos-sim", "--table-id", "${TABLE_ID}", "--clock", "${CLOCK}"]
    - name: referee
      command: [sh, -c, "echo ${LOG}"]
      env: {LEVEL: 3}
      main: true
      depends_on: [sim]
      start_delay_s: 0.5
)";

TEST(ClusterFile, ReadsProcessesWithDefaultsAndResolvedVars) {
  const Cluster c = load(kTwo);
  EXPECT_EQ(c.name, "match");
  EXPECT_EQ(c.file, "match.yaml");
  ASSERT_EQ(c.env.size(), 1u);
  EXPECT_EQ(c.env[0].second, "/opt/foos/deploy/dds/localhost.xml");
  ASSERT_EQ(c.processes.size(), 2u);
  const ProcessSpec& sim = c.processes[0];
  EXPECT_EQ(sim.command, (std::vector<std::string>{"/opt/foos/bin/foos-sim", "--table-id",
                                                   "table-1", "--clock", "lockstep"}));
  EXPECT_EQ(sim.restart, RestartPolicy::kOnFailure);
  EXPECT_EQ(sim.max_restarts, -1);
  EXPECT_FALSE(sim.main);
  EXPECT_EQ(sim.start_delay_s, 0.0);
  const ProcessSpec& ref = c.processes[1];
  EXPECT_EQ(ref.command[2], "echo out/logs");  // a var built from a default
  EXPECT_EQ(ref.env, (EnvList{{"LEVEL", "3"}}));
  EXPECT_TRUE(ref.main);
  EXPECT_EQ(ref.depends_on, std::vector<std::string>{"sim"});
  EXPECT_EQ(ref.start_delay_s, 0.5);
}

TEST(ClusterFile, NameDefaultsToTheFileStem) {
  const Cluster c = load("cluster:\n  processes:\n    - {name: a, command: [true]}\n");
  EXPECT_EQ(c.name, "match");
}

TEST(ClusterFile, SetBeatsEnvironmentBeatsFileVarsBeatsDefaults) {
  const char* text = R"(
cluster:
  vars: {A: file, B: file, C: file}
  processes:
    - {name: p, command: [echo, "${A}", "${B}", "${C}", "${OUT}"]}
)";
  ::setenv("B", "environment", 1);
  ::setenv("A", "environment", 1);
  Vars v = hermetic({{"A", "set"}});
  v.from_environment = true;
  const Cluster c = load(text, v);
  ::unsetenv("A");
  ::unsetenv("B");
  EXPECT_EQ(c.processes[0].command,
            (std::vector<std::string>{"echo", "set", "environment", "file", "out"}));
}

TEST(ClusterFile, RealtimeIsJustTheClockVar) {
  const Cluster c = load(kTwo, hermetic({{"CLOCK", "realtime"}}));
  EXPECT_EQ(c.processes[0].command.back(), "realtime");
}

TEST(Substitute, FallbacksEscapesAndShellDollarsPassThrough) {
  const std::string x = "1";
  const std::string empty;
  auto lookup = [&](const std::string& n) -> const std::string* {
    return n == "X" ? &x : n == "E" ? &empty : nullptr;
  };
  EXPECT_EQ(substitute("a${X}b", lookup), "a1b");
  EXPECT_EQ(substitute("${Y:-none}/${X:-none}/${E:-empty}", lookup), "none/1/empty");
  EXPECT_EQ(substitute("$$X $${X} $1 $(date) $", lookup), "$X ${X} $1 $(date) $");
  EXPECT_THROW(substitute("${Y}", lookup), std::invalid_argument);
  EXPECT_THROW(substitute("${X", lookup), std::invalid_argument);
  EXPECT_THROW(substitute("${1X}", lookup), std::invalid_argument);
}

TEST(ClusterFile, UnknownVariableIsRefusedWithItsKeyPath) {
  EXPECT_EQ(refusal("cluster:\n  processes:\n    - {name: a, command: [echo, \"${NOPE}\"]}\n"),
            "match.yaml: cluster.processes[0].command[1]: unknown variable ${NOPE} (give it with "
            "--set NOPE=VALUE, in the environment or in cluster.vars)");
  EXPECT_EQ(refusal("cluster:\n  env: {A: \"${NOPE}\"}\n  processes:\n    - {name: a, command: "
                    "[echo]}\n")
                .substr(0, 38),
            "match.yaml: cluster.env.A: unknown var");
}

TEST(ClusterFile, BadRestartPolicyIsRefusedWithTheChoices) {
  const char* text = R"(
cluster:
  processes:
    - {name: a, command: [echo]}
    - {name: b, command: [echo]}
    - {name: c, command: [echo], restart: sometimes}
)";
  EXPECT_EQ(refusal(text),
            "match.yaml: cluster.processes[2].restart: must be one of never, on-failure, always; "
            "got 'sometimes'");
}

TEST(ClusterFile, UnknownKeysAreRefusedWithASuggestion) {
  EXPECT_EQ(refusal("cluster:\n  processes:\n    - {name: a, comand: [echo]}\n"),
            "match.yaml: cluster.processes[0].comand: unknown key (did you mean 'command'?)");
  EXPECT_EQ(refusal("cluster:\n  processes:\n    - {name: a}\n"),
            "match.yaml: cluster.processes[0].command: is required (a list: program and "
            "arguments)");
  EXPECT_EQ(refusal("cluster:\n  processes:\n    - {name: a, command: [echo], restarts: never}\n"),
            "match.yaml: cluster.processes[0].restarts: unknown key (did you mean 'restart'?)");
  EXPECT_EQ(refusal("cluster:\n  processes:\n    - {name: a, command: [echo], depend_on: [x]}\n"),
            "match.yaml: cluster.processes[0].depend_on: unknown key (did you mean 'depends_on'?)");
  EXPECT_EQ(refusal("cluster:\n  proceses: []\n"),
            "match.yaml: cluster.proceses: unknown key (did you mean 'processes'?)");
  EXPECT_EQ(refusal("cluster:\n  processes: []\n"),
            "match.yaml: cluster.processes: must list at least one process");
  EXPECT_EQ(refusal("cluster:\n  processes: [{name: a, command: [echo]}]\n  vars2: {}\n"),
            "match.yaml: cluster.vars2: unknown key (did you mean 'vars'?)");
  EXPECT_EQ(refusal("clusters:\n  processes: []\n"),
            "match.yaml: clusters: unknown key (did you mean 'cluster'?)");
  EXPECT_EQ(refusal("# nothing\n"),
            "match.yaml: cluster: is required (a map with name, processes, ...)");
}

TEST(ClusterFile, WrongTypesAreRefused) {
  auto p = [](const std::string& fields) {
    return "cluster:\n  processes:\n    - {name: a, " + fields + "}\n";
  };
  EXPECT_EQ(refusal(p("command: echo hi")),
            "match.yaml: cluster.processes[0].command: must be a list of strings");
  EXPECT_EQ(refusal(p("command: [echo, [x]]")),
            "match.yaml: cluster.processes[0].command[1]: must be a string");
  EXPECT_EQ(refusal(p("command: []")),
            "match.yaml: cluster.processes[0].command: must start with the program to run");
  EXPECT_EQ(refusal(p("command: [echo], env: [A]")),
            "match.yaml: cluster.processes[0].env: must be a map of keys");
  EXPECT_EQ(refusal(p("command: [echo], env: {1A: x}")).substr(0, 50),
            "match.yaml: cluster.processes[0].env.1A: must be a");
  EXPECT_EQ(refusal(p("command: [echo], start_delay_s: -1")),
            "match.yaml: cluster.processes[0].start_delay_s: must be >= 0, got -1");
  EXPECT_EQ(refusal(p("command: [echo], max_restarts: 1.5")),
            "match.yaml: cluster.processes[0].max_restarts: must be a whole number, got 1.5");
  EXPECT_EQ(refusal(p("command: [echo], main: maybe")),
            "match.yaml: cluster.processes[0].main: must be true or false, got 'maybe'");
  EXPECT_EQ(refusal("cluster:\n  processes:\n    - {command: [echo]}\n"),
            "match.yaml: cluster.processes[0].name: is required (a string)");
  EXPECT_EQ(refusal("cluster:\n  processes:\n    - {name: 'a b', command: [echo]}\n"),
            "match.yaml: cluster.processes[0].name: must be letters, digits, '_', '-' or '.'; "
            "got 'a b'");
}

TEST(ClusterFile, DuplicateNamesAreRefused) {
  const char* text = R"(
cluster:
  processes:
    - {name: sim, command: [echo]}
    - {name: ref, command: [echo]}
    - {name: sim, command: [echo]}
)";
  EXPECT_EQ(refusal(text),
            "match.yaml: cluster.processes[2].name: 'sim' is already the name of processes[0]");
}

TEST(ClusterFile, DependenciesMustBeEarlierProcesses) {
  const char* later = R"(
cluster:
  processes:
    - {name: a, command: [echo], depends_on: [b]}
    - {name: b, command: [echo]}
)";
  EXPECT_EQ(refusal(later),
            "match.yaml: cluster.processes[0].depends_on[0]: 'b' comes later in the file; "
            "processes start in file order");
  EXPECT_EQ(refusal("cluster:\n  processes:\n    - {name: a, command: [echo], depends_on: [x]}\n"),
            "match.yaml: cluster.processes[0].depends_on[0]: no process is named 'x'");
}

TEST(ClusterFile, OneMainProcessNeverRestartedAlways) {
  const char* two = R"(
cluster:
  processes:
    - {name: a, command: [echo], main: true}
    - {name: b, command: [echo], main: true}
)";
  EXPECT_EQ(refusal(two),
            "match.yaml: cluster.processes[1].main: only one process may be main; "
            "cluster.processes[0] already is");
  EXPECT_EQ(refusal("cluster:\n  processes:\n    - {name: a, command: [echo], main: true, "
                    "restart: always}\n"),
            "match.yaml: cluster.processes[0].restart: a main process cannot be restarted always: "
            "its clean exit ends the cluster");
  EXPECT_EQ(refusal("cluster:\n  processes:\n    - {name: a, command: [echo], main: true, "
                    "restart: on-failure}\n"),
            "");
  EXPECT_EQ(refusal("cluster:\n  processes:\n    - {name: a, command: [echo], main: true, "
                    "restart: never}\n"),
            "");
}

TEST(ClusterFile, SelectProcessesDropsDependenciesOnTheOthers) {
  const Cluster c = select_processes(load(kTwo), {"referee"});
  ASSERT_EQ(c.processes.size(), 1u);
  EXPECT_EQ(c.processes[0].name, "referee");
  EXPECT_TRUE(c.processes[0].depends_on.empty());
  EXPECT_THROW(select_processes(load(kTwo), {"nobody"}), std::invalid_argument);
}

TEST(ClusterFile, DefaultVarsFindTheSourceTreeFromTheBuiltBinary) {
  const auto vars = default_vars(FOOS_CLI);  // <build>/bin/foos
  EXPECT_EQ(vars.at("FOOS_BIN"), std::filesystem::path(FOOS_CLI).parent_path().string());
  EXPECT_EQ(std::filesystem::canonical(vars.at("FOOS_ROOT")),
            std::filesystem::canonical(FOOS_SOURCE_DIR));
  EXPECT_EQ(vars.at("OUT"), "out");
  EXPECT_EQ(vars.at("CLOCK"), "lockstep");
  // Not in a build tree: the current folder.
  EXPECT_EQ(default_vars("/usr/bin/foos").at("FOOS_ROOT"),
            std::filesystem::current_path().string());
}

}  // namespace
}  // namespace foos::launcher

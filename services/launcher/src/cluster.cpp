#include "foos/launcher/cluster.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <system_error>

namespace foos::launcher {

namespace fs = std::filesystem;
using config::ConfigError;
using config::Node;

const char* to_string(RestartPolicy policy) {
  switch (policy) {
    case RestartPolicy::kNever:
      return "never";
    case RestartPolicy::kOnFailure:
      return "on-failure";
    case RestartPolicy::kAlways:
      return "always";
  }
  return "?";
}

namespace {

bool is_var_name(const std::string& s) {
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

bool is_process_name(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

// The value of CMAKE_HOME_DIRECTORY in a CMakeCache.txt: the source tree that build is of.
std::optional<fs::path> cmake_source_dir(const fs::path& cache) {
  std::ifstream in(cache);
  const std::string key = "CMAKE_HOME_DIRECTORY:INTERNAL=";
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key, 0) == 0) return fs::path(line.substr(key.size()));
  return std::nullopt;
}

// config::Node has no reader for lists of strings. The Node that checks a map's other keys gets a
// copy in which those keys are null: reading them there marks them known, so finish() neither
// refuses them nor forgets them when it suggests a spelling.
Node without_keys(const Node& node, const std::vector<std::string>& keys) {
  YAML::Node copy(YAML::NodeType::Map);
  for (const auto& kv : node.raw()) {
    const std::string key = kv.first.Scalar();
    if (std::find(keys.begin(), keys.end(), key) != keys.end())
      copy[key] = YAML::Node(YAML::NodeType::Null);
    else
      copy[key] = kv.second;
  }
  Node rest(copy, node.path(), std::make_shared<const std::string>(node.file()));
  for (const auto& key : keys) (void)rest.string(key, "");
  return rest;
}

class Resolver {
 public:
  explicit Resolver(const Vars& vars) : vars_(vars), values_(vars.defaults) {}

  const std::string* find(const std::string& name) const {
    if (auto it = vars_.overrides.find(name); it != vars_.overrides.end()) return &it->second;
    if (vars_.from_environment) {
      if (auto it = environment_.find(name); it != environment_.end()) return &it->second;
      if (const char* v = std::getenv(name.c_str())) {
        // Kept so that the pointer handed out stays valid.
        return &environment_.emplace(name, v).first->second;
      }
    }
    if (auto it = values_.find(name); it != values_.end()) return &it->second;
    return nullptr;
  }

  // A `vars:` entry: a default, so it only counts when neither --set nor the environment has it.
  void define(const std::string& name, const std::string& value) { values_[name] = value; }
  bool overridden(const std::string& name) const {
    return vars_.overrides.count(name) || (vars_.from_environment && std::getenv(name.c_str()));
  }

  std::string apply(const Node& node, const std::string& key, const std::string& text) const {
    try {
      return substitute(text, [this](const std::string& n) { return find(n); });
    } catch (const std::invalid_argument& e) {
      node.fail(key, e.what());
    }
  }

 private:
  const Vars& vars_;
  std::map<std::string, std::string> values_;
  mutable std::map<std::string, std::string> environment_;
};

std::vector<std::string> read_strings(const Node& node, const std::string& key,
                                      const Resolver& resolver) {
  const YAML::Node v = node.raw()[key];
  std::vector<std::string> out;
  if (!v || v.IsNull()) return out;
  if (!v.IsSequence()) node.fail(key, "must be a list of strings");
  for (size_t i = 0; i < v.size(); ++i) {
    const std::string k = key + "[" + std::to_string(i) + "]";
    if (!v[i].IsScalar()) node.fail(k, "must be a string");
    out.push_back(resolver.apply(node, k, v[i].Scalar()));
  }
  return out;
}

EnvList read_env(const Node& parent, const std::string& key, const Resolver& resolver) {
  const Node map = parent.child(key);
  EnvList out;
  for (const auto& kv : map.raw()) {
    const std::string name = kv.first.Scalar();
    if (!is_var_name(name))
      map.fail(name, "must be an environment variable name ([A-Za-z_][A-Za-z0-9_]*)");
    out.emplace_back(name, resolver.apply(map, name, map.require_string(name)));
  }
  return out;
}

Cluster read_cluster(const Node& root, const Vars& vars) {
  Resolver resolver(vars);
  // Unknown keys are refused before missing ones: a misspelt key is then named as such.
  const Node c = root.child("cluster");
  root.finish();
  if (!root.has("cluster")) root.fail("cluster", "is required (a map with name, processes, ...)");

  Cluster cluster;
  cluster.file = root.file();
  cluster.name = c.string("name", fs::path(root.file()).stem().string());

  // In file order, so that a var may use the ones above it.
  const Node vars_node = c.child("vars");
  for (const auto& kv : vars_node.raw()) {
    const std::string name = kv.first.Scalar();
    if (!is_var_name(name))
      vars_node.fail(name, "must be a variable name ([A-Za-z_][A-Za-z0-9_]*)");
    const std::string text = vars_node.require_string(name);
    if (!resolver.overridden(name)) resolver.define(name, resolver.apply(vars_node, name, text));
  }
  cluster.env = read_env(c, "env", resolver);

  const std::vector<Node> items = c.items("processes");
  c.finish();
  if (items.empty()) c.fail("processes", "must list at least one process");

  const Node* main_node = nullptr;
  for (size_t i = 0; i < items.size(); ++i) {
    const Node& raw = items[i];
    const Node p = without_keys(raw, {"command", "depends_on"});
    ProcessSpec spec;
    spec.name = p.string("name", "");
    spec.command = read_strings(raw, "command", resolver);
    spec.env = read_env(p, "env", resolver);
    spec.main = p.boolean("main", false);
    const bool restart_given = p.has("restart");
    const std::string restart =
        p.choice("restart", "on-failure", {"never", "on-failure", "always"});
    spec.restart = restart == "never"    ? RestartPolicy::kNever
                   : restart == "always" ? RestartPolicy::kAlways
                                         : RestartPolicy::kOnFailure;
    spec.max_restarts = p.integer("max_restarts", -1, config::non_negative());
    spec.start_delay_s = p.number("start_delay_s", 0.0, config::non_negative());
    spec.depends_on = read_strings(raw, "depends_on", resolver);
    p.finish();

    if (!p.has("name")) p.fail("name", "is required (a string)");
    if (!is_process_name(spec.name))
      p.fail("name", "must be letters, digits, '_', '-' or '.'; got '" + spec.name + "'");
    for (size_t j = 0; j < i; ++j)
      if (cluster.processes[j].name == spec.name)
        p.fail("name",
               "'" + spec.name + "' is already the name of processes[" + std::to_string(j) + "]");
    if (!raw.has("command")) p.fail("command", "is required (a list: program and arguments)");
    if (spec.command.empty() || spec.command[0].empty())
      p.fail("command", "must start with the program to run");
    if (spec.main) {
      if (main_node)
        p.fail("main", "only one process may be main; " + main_node->path() + " already is");
      main_node = &items[i];
      // A main process ends the cluster when it ends for good: by default at its first exit;
      // with on-failure a crash restarts it (a referee resumes its match) and a clean exit
      // ends the cluster. `always` would never let the cluster end.
      if (!restart_given) spec.restart = RestartPolicy::kNever;
      if (spec.restart == RestartPolicy::kAlways)
        p.fail("restart", "a main process cannot be restarted always: its clean exit ends the cluster");
    }
    for (size_t d = 0; d < spec.depends_on.size(); ++d) {
      const std::string& dep = spec.depends_on[d];
      const auto earlier = std::find_if(cluster.processes.begin(), cluster.processes.end(),
                                        [&](const ProcessSpec& s) { return s.name == dep; });
      if (earlier == cluster.processes.end()) {
        const bool later = std::any_of(items.begin() + i, items.end(), [&](const Node& n) {
          return n.raw()["name"] && n.raw()["name"].IsScalar() && n.raw()["name"].Scalar() == dep;
        });
        p.fail("depends_on[" + std::to_string(d) + "]",
               later ? "'" + dep + "' comes later in the file; processes start in file order"
                     : "no process is named '" + dep + "'");
      }
    }
    cluster.processes.push_back(std::move(spec));
  }
  return cluster;
}

}  // namespace

std::string substitute(const std::string& text,
                       const std::function<const std::string*(const std::string&)>& lookup) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c != '$' || i + 1 >= text.size()) {
      out += c;
      continue;
    }
    if (text[i + 1] == '$') {
      out += '$';
      ++i;
      continue;
    }
    if (text[i + 1] != '{') {
      out += c;
      continue;
    }
    const size_t close = text.find('}', i + 2);
    if (close == std::string::npos) throw std::invalid_argument("unclosed '${' in '" + text + "'");
    const std::string inner = text.substr(i + 2, close - i - 2);
    const size_t sep = inner.find(":-");
    const std::string name = inner.substr(0, sep);
    if (!is_var_name(name))
      throw std::invalid_argument("'${" + inner +
                                  "}' is not a variable (${NAME} or ${NAME:-default})");
    if (const std::string* value = lookup(name);
        value && !(sep != std::string::npos && value->empty()))
      out += *value;
    else if (sep != std::string::npos)
      out += inner.substr(sep + 2);
    else
      throw std::invalid_argument("unknown variable ${" + name + "} (give it with --set " + name +
                                  "=VALUE, in the environment or in cluster.vars)");
    i = close;
  }
  return out;
}

fs::path current_executable() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : p;
}

std::map<std::string, std::string> default_vars(const fs::path& executable) {
  std::error_code ec;
  const fs::path bin =
      executable.has_parent_path() ? executable.parent_path() : fs::current_path(ec);
  fs::path root = fs::current_path(ec);
  // build/bin/foos: the build folder is bin's parent and names its source tree in its cache.
  const fs::path build = bin.parent_path();
  if (fs::exists(build / "CMakeCache.txt", ec)) {
    if (auto src = cmake_source_dir(build / "CMakeCache.txt"); src && fs::is_directory(*src, ec))
      root = *src;
    else
      root = build.parent_path();
  }
  return {{"FOOS_BIN", bin.string()},
          {"FOOS_ROOT", root.string()},
          {"OUT", "out"},
          {"CLOCK", "lockstep"}};
}

Cluster load_cluster(const std::string& file, const Vars& vars) {
  return read_cluster(Node::load_file(file), vars);
}

Cluster load_cluster_string(const std::string& text, const std::string& name, const Vars& vars) {
  return read_cluster(Node::load_string(text, name), vars);
}

Cluster select_processes(const Cluster& cluster, const std::vector<std::string>& names) {
  for (const auto& n : names)
    if (std::none_of(cluster.processes.begin(), cluster.processes.end(),
                     [&](const ProcessSpec& p) { return p.name == n; })) {
      std::string known;
      for (const auto& p : cluster.processes) known += (known.empty() ? "" : ", ") + p.name;
      throw std::invalid_argument("no process '" + n + "' in cluster " + cluster.name +
                                  " (it has " + known + ")");
    }
  Cluster out = cluster;
  out.processes.clear();
  for (const auto& p : cluster.processes) {
    if (std::find(names.begin(), names.end(), p.name) == names.end()) continue;
    ProcessSpec kept = p;
    std::erase_if(kept.depends_on, [&](const std::string& d) {
      return std::find(names.begin(), names.end(), d) == names.end();
    });
    out.processes.push_back(std::move(kept));
  }
  return out;
}

}  // namespace foos::launcher

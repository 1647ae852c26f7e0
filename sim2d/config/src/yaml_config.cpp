#include "foos/config/yaml_config.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>

namespace foos::config {

std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

NumberCheck positive() {
  return [](double v) -> std::optional<std::string> {
    if (v > 0) return std::nullopt;
    return "must be > 0";
  };
}
NumberCheck non_negative() {
  return [](double v) -> std::optional<std::string> {
    if (v >= 0) return std::nullopt;
    return "must be >= 0";
  };
}
NumberCheck at_least(double lo) {
  return [lo](double v) -> std::optional<std::string> {
    if (v >= lo) return std::nullopt;
    return "must be >= " + format_number(lo);
  };
}
NumberCheck at_most(double hi) {
  return [hi](double v) -> std::optional<std::string> {
    if (v <= hi) return std::nullopt;
    return "must be <= " + format_number(hi);
  };
}
NumberCheck in_range(double lo, double hi) {
  return [lo, hi](double v) -> std::optional<std::string> {
    if (v >= lo && v <= hi) return std::nullopt;
    return "must be in [" + format_number(lo) + ", " + format_number(hi) + "]";
  };
}
NumberCheck all_of(std::vector<NumberCheck> checks) {
  return [checks = std::move(checks)](double v) -> std::optional<std::string> {
    for (const auto& c : checks)
      if (auto r = c(v)) return r;
    return std::nullopt;
  };
}

namespace {

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t prev = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t cur = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return row[b.size()];
}

std::string with_file(const std::string& file, const std::string& msg) {
  return file.empty() ? msg : file + ": " + msg;
}

}  // namespace

Node Node::load_file(const std::string& file, const std::string& root_path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw ConfigError(file + ": cannot open the file");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(file + ": line " + std::to_string(e.mark.line + 1) + ", column " +
                      std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw ConfigError(file + ": the top level must be a map of keys");
  return Node(root, root_path, std::make_shared<const std::string>(file));
}

Node Node::load_string(const std::string& text, const std::string& name,
                       const std::string& root_path) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name + ": line " + std::to_string(e.mark.line + 1) + ", column " +
                      std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw ConfigError(name + ": the top level must be a map of keys");
  return Node(root, root_path, std::make_shared<const std::string>(name));
}

Node::Node(YAML::Node node, std::string path, std::shared_ptr<const std::string> file)
    : node_(std::move(node)),
      path_(std::move(path)),
      file_(std::move(file)),
      used_(std::make_shared<std::vector<std::string>>()) {}

std::string Node::file_dir() const {
  if (file_->empty()) return "";
  std::filesystem::path p(*file_);
  return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

std::string Node::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void Node::fail(const std::string& key, const std::string& reason) const {
  throw ConfigError(with_file(*file_, key_path(key) + ": " + reason));
}

void Node::fail_here(const std::string& reason) const {
  throw ConfigError(with_file(*file_, (path_.empty() ? "(top level)" : path_) + ": " + reason));
}

bool Node::has(const std::string& key) const {
  return node_.IsMap() && node_[key] && !node_[key].IsNull();
}

YAML::Node Node::get(const std::string& key) const {
  used_->push_back(key);
  if (!node_.IsMap()) return YAML::Node();
  YAML::Node v = node_[key];
  return v;
}

double Node::to_number(const YAML::Node& value, const std::string& key) const {
  if (!value.IsScalar()) fail(key, "must be a number");
  const std::string s = value.Scalar();
  double v = 0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  std::string lower;
  for (char ch : s) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (lower == ".nan" || lower == ".inf" || lower == "-.inf" || lower == "+.inf" ||
      lower == "nan" || lower == "inf" || lower == "-inf")
    fail(key, "must be a finite number, got " + s);
  if (!s.empty() && *b == '+') ++b;
  auto [ptr, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || ptr != e || s.empty()) fail(key, "must be a number, got '" + s + "'");
  if (!std::isfinite(v)) fail(key, "must be a finite number, got " + s);
  return v;
}

void Node::check_number(const std::string& key, double v, const NumberCheck& check) const {
  if (!check) return;
  if (auto reason = check(v)) fail(key, *reason + ", got " + format_number(v));
}

double Node::number(const std::string& key, double fallback, const NumberCheck& check) const {
  YAML::Node v = get(key);
  if (!v || v.IsNull()) return fallback;
  double x = to_number(v, key);
  check_number(key, x, check);
  return x;
}

double Node::require_number(const std::string& key, const NumberCheck& check) const {
  YAML::Node v = get(key);
  if (!v || v.IsNull()) fail(key, "is required (a number)");
  double x = to_number(v, key);
  check_number(key, x, check);
  return x;
}

int Node::integer(const std::string& key, int fallback, const NumberCheck& check) const {
  if (!has(key)) {
    used_->push_back(key);
    return fallback;
  }
  return require_integer(key, check);
}

int Node::require_integer(const std::string& key, const NumberCheck& check) const {
  YAML::Node v = get(key);
  if (!v || v.IsNull()) fail(key, "is required (a whole number)");
  double x = to_number(v, key);
  if (x != std::floor(x) || std::abs(x) > 2e9)
    fail(key, "must be a whole number, got " + format_number(x));
  check_number(key, x, check);
  return static_cast<int>(x);
}

bool Node::boolean(const std::string& key, bool fallback) const {
  YAML::Node v = get(key);
  if (!v || v.IsNull()) return fallback;
  if (!v.IsScalar()) fail(key, "must be true or false");
  const std::string& s = v.Scalar();
  if (s == "true" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "no" || s == "off") return false;
  fail(key, "must be true or false, got '" + s + "'");
}

std::string Node::string(const std::string& key, const std::string& fallback) const {
  YAML::Node v = get(key);
  if (!v || v.IsNull()) return fallback;
  if (!v.IsScalar()) fail(key, "must be a string");
  return v.Scalar();
}

std::string Node::require_string(const std::string& key) const {
  YAML::Node v = get(key);
  if (!v || v.IsNull()) fail(key, "is required (a string)");
  if (!v.IsScalar()) fail(key, "must be a string");
  return v.Scalar();
}

std::string Node::choice(const std::string& key, const std::string& fallback,
                         const std::vector<std::string>& choices) const {
  std::string s = string(key, fallback);
  if (std::find(choices.begin(), choices.end(), s) != choices.end()) return s;
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  fail(key, "must be one of " + list + "; got '" + s + "'");
}

std::vector<double> Node::numbers(const std::string& key, const NumberCheck& check) const {
  YAML::Node v = get(key);
  std::vector<double> out;
  if (!v || v.IsNull()) return out;
  if (!v.IsSequence()) fail(key, "must be a list of numbers");
  for (size_t i = 0; i < v.size(); ++i) {
    std::string k = key + "[" + std::to_string(i) + "]";
    double x = to_number(v[i], k);
    check_number(k, x, check);
    out.push_back(x);
  }
  return out;
}

Node Node::child(const std::string& key) const {
  YAML::Node v = get(key);
  if (!v || v.IsNull()) return Node(YAML::Node(YAML::NodeType::Map), key_path(key), file_);
  if (!v.IsMap()) fail(key, "must be a map of keys");
  return Node(v, key_path(key), file_);
}

std::vector<Node> Node::items(const std::string& key) const {
  YAML::Node v = get(key);
  std::vector<Node> out;
  if (!v || v.IsNull()) return out;
  if (!v.IsSequence()) fail(key, "must be a list");
  for (size_t i = 0; i < v.size(); ++i) {
    std::string k = key_path(key) + "[" + std::to_string(i) + "]";
    if (!v[i].IsMap()) throw ConfigError(with_file(*file_, k + ": must be a map of keys"));
    out.emplace_back(v[i], k, file_);
  }
  return out;
}

void Node::finish() const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    if (std::find(used_->begin(), used_->end(), key) != used_->end()) continue;
    std::string best;
    size_t best_d = 3;
    for (const auto& u : *used_) {
      size_t d = edit_distance(key, u);
      if (d < best_d) best_d = d, best = u;
    }
    std::string reason = "unknown key";
    if (!best.empty()) reason += " (did you mean '" + best + "'?)";
    fail(key, reason);
  }
}

}  // namespace foos::config

// Strict YAML reading for config files: every key known, every value checked, and every error
// names the file, the key path and the reason ("table.rods[2].travel_m: must be > 0, got -0.1").
#pragma once

#include <yaml-cpp/yaml.h>

#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace foos::config {

// Thrown for a config that is refused; what() is the full message with file and key path.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A check on a number: returns the reason it is refused ("must be > 0"), or nothing.
using NumberCheck = std::function<std::optional<std::string>(double)>;
NumberCheck positive();
NumberCheck non_negative();
NumberCheck at_least(double lo);
NumberCheck at_most(double hi);
NumberCheck in_range(double lo, double hi);  // closed interval
NumberCheck all_of(std::vector<NumberCheck> checks);

// Formats a number the shortest way that reads back exactly (0.1, not 0.10000000000000001).
std::string format_number(double v);

// One map in a config file, with the path that leads to it. Reading a key marks it used;
// finish() refuses any key that was never read, with a suggestion for a likely misspelling.
class Node {
 public:
  // Parses a file; a syntax error is a ConfigError with the file and line.
  static Node load_file(const std::string& file, const std::string& root_path = "");
  static Node load_string(const std::string& text, const std::string& name,
                          const std::string& root_path = "");
  Node(YAML::Node node, std::string path, std::shared_ptr<const std::string> file);

  const std::string& path() const { return path_; }
  const std::string& file() const { return *file_; }
  // The folder of the file, for resolving relative paths it names ("" when not from a file).
  std::string file_dir() const;
  bool has(const std::string& key) const;
  bool is_map() const { return node_.IsMap(); }
  bool is_null() const { return !node_ || node_.IsNull(); }

  double number(const std::string& key, double fallback, const NumberCheck& check = {}) const;
  double require_number(const std::string& key, const NumberCheck& check = {}) const;
  int integer(const std::string& key, int fallback, const NumberCheck& check = {}) const;
  int require_integer(const std::string& key, const NumberCheck& check = {}) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  std::string require_string(const std::string& key) const;
  // A string that must be one of `choices`.
  std::string choice(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& choices) const;
  // A list of numbers ([1, 2, 3]); empty when absent.
  std::vector<double> numbers(const std::string& key, const NumberCheck& check = {}) const;

  // A nested map; absent → an empty map node at that path.
  Node child(const std::string& key) const;
  // The elements of a list of maps, each with its path `key[i]`; absent → empty.
  std::vector<Node> items(const std::string& key) const;

  // Refuses every key of this map that was never read.
  void finish() const;
  [[noreturn]] void fail(const std::string& key, const std::string& reason) const;
  [[noreturn]] void fail_here(const std::string& reason) const;

  const YAML::Node& raw() const { return node_; }

 private:
  std::string key_path(const std::string& key) const;
  YAML::Node get(const std::string& key) const;
  double to_number(const YAML::Node& value, const std::string& key) const;
  void check_number(const std::string& key, double v, const NumberCheck& check) const;

  YAML::Node node_;
  std::string path_;
  std::shared_ptr<const std::string> file_;
  std::shared_ptr<std::vector<std::string>> used_;
};

}  // namespace foos::config

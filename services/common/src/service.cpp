#include "foos/service/service.h"

#include <iostream>

#include "foos/bus/bus.h"
#include "foos/bus/guard.h"
#include "foos/config/yaml_config.h"

namespace foos::service {

void add_common_options(CLI::App& app, CommonOptions& o) {
  app.add_option("--table-id", o.table_id, "table (match) this process serves")
      ->capture_default_str();
  app.add_option("--table", o.table_file, "table config YAML (default: docs/spec.md's table)");
  app.add_option("--seed", o.seed, "seed of the per-figure mechanical errors")
      ->capture_default_str();
  app.add_option("--dds-profile", o.dds_profile, "Fast DDS XML profile file (see deploy/dds/)");
  app.add_option("--tick-steps", o.tick_steps, "physics steps per lockstep tick")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--decision-ticks", o.decision_ticks, "ticks per agent decision")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
}

void add_side_option(CLI::App& app, std::string& side) {
  app.add_option("--side", side, "home or away")
      ->check(CLI::IsMember({"home", "away"}))
      ->required();
}

sim2d::TableModel load_model(const CommonOptions& o) {
  const sim2d::TableConfig config = o.table_file.empty() ? sim2d::TableConfig::defaults()
                                                         : sim2d::load_table_config(o.table_file);
  return sim2d::build_model(config, o.seed);
}

int run_service(const std::string& name, int argc, char** argv, CLI::App& app,
                const std::function<int()>& body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end with 0; a bad argument is a configuration error (2), which the
    // launcher does not restart (launcher.h).
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  bus::Shutdown::install();
  try {
    return body();
  } catch (const config::ConfigError& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return 1;
  }
}

void log(const std::string& service, const std::string& line) {
  std::cout << service << ": " << line << std::endl;
}

void DropCounter::drop(const char* kind, const std::string& detail) {
  std::lock_guard lock(mutex_);
  const uint64_t n = ++counts_[kind];
  last_reason_ = detail.empty() ? std::string(kind) : std::string(kind) + ": " + detail;
  const auto now = std::chrono::steady_clock::now();
  auto& last = last_logged_[kind];
  if (n == 1 || now - last > std::chrono::seconds(1)) {
    last = now;
    std::cerr << service_ << ": dropped (" << n << "x so far): " << last_reason_ << std::endl;
  }
}

uint64_t DropCounter::own_dropped_count() const {
  std::lock_guard lock(mutex_);
  uint64_t n = 0;
  for (const auto& [r, c] : counts_) n += c;
  return n;
}

uint64_t DropCounter::dropped_count() const {
  return own_dropped_count() + bus::guard_dropped_total();
}

std::string DropCounter::last_reason() const {
  {
    std::lock_guard lock(mutex_);
    if (!last_reason_.empty()) return last_reason_;
  }
  return bus::guard_last_drop();
}

std::map<std::string, uint64_t> DropCounter::by_kind() const {
  std::lock_guard lock(mutex_);
  return counts_;
}

}  // namespace foos::service

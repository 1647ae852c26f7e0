// What every Foos service shares: the common command-line options, the table model they agree
// on, a log line format, and the count of dropped input with its reasons.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <mutex>
#include <string>

#include "foos/sim2d/table_model.h"

namespace foos::service {

struct CommonOptions {
  std::string table_id = "table-1";
  std::string table_file;   // empty: the default table
  uint64_t seed = 0;        // mechanical-error draws; the simulator and agents must agree
  std::string dds_profile;  // empty: FASTDDS_DEFAULT_PROFILES_FILE or Fast DDS defaults
  // Physics steps per lockstep tick: 10 ms, a 100 Hz control loop. Each tick is a DDS round
  // trip in lockstep, so this sets how fast lockstep runs; the rods' PID settles well at it.
  int tick_steps = 10;
  int decision_ticks = 2;  // ticks per agent decision (20 ms, 50 Hz: Star-Kick's cycle)
};
void add_common_options(CLI::App& app, CommonOptions& options);
// --side: home or away, required (a side's control and players).
void add_side_option(CLI::App& app, std::string& side);
// The model from the table file (or the default) and seed; a bad file throws ConfigError.
sim2d::TableModel load_model(const CommonOptions& options);

// Runs a service's main: installs the shutdown handler, runs `body`, turns exceptions into a
// message "<name>: <what>" and exit status 2 (config) or 1 (anything else).
int run_service(const std::string& name, int argc, char** argv, CLI::App& app,
                const std::function<int()>& body);

void log(const std::string& service, const std::string& line);

// Input that was not obeyed: counted per reason kind (a string literal, so the counts stay
// bounded however many different values arrive), logged with its detail (the values) at most
// once a second per kind. Samples refused on arrival are the bus guards' (bus/guard.h); this is
// what a service refuses of an accepted sample (a tick it did not ask for, a command its
// control cannot obey).
class DropCounter {
 public:
  explicit DropCounter(std::string service) : service_(std::move(service)) {}
  void received() { ++received_; }
  void drop(const char* kind, const std::string& detail = "");
  uint64_t received_count() const { return received_; }
  // Every drop of the process: this counter's and its bus guards' (refused on arrival).
  uint64_t dropped_count() const;
  uint64_t own_dropped_count() const;  // this counter's only
  std::string last_reason() const;     // "kind: detail" of the last drop, or the guards' last
  std::map<std::string, uint64_t> by_kind() const;

 private:
  std::string service_;
  mutable std::mutex mutex_;
  std::map<std::string, uint64_t> counts_;
  std::map<std::string, std::chrono::steady_clock::time_point> last_logged_;
  std::string last_reason_;
  std::atomic<uint64_t> received_{0};
};

}  // namespace foos::service

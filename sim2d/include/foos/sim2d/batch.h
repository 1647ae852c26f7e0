// N independent tables stepped together on a thread pool, for training (EnvPool style): table i
// has its own model, built with seed + i, and its own state.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "foos/sim2d/step.h"

namespace foos::sim2d {

class TableBatch {
 public:
  // threads = 0: one per hardware core.
  TableBatch(const TableConfig& config, int tables, uint64_t seed, int threads = 0);
  ~TableBatch();
  TableBatch(const TableBatch&) = delete;
  TableBatch& operator=(const TableBatch&) = delete;

  int size() const { return static_cast<int>(states_.size()); }
  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  const TableModel& model(int i) const { return models_[i]; }
  TableState& state(int i) { return states_[i]; }
  const TableState& state(int i) const { return states_[i]; }
  MotorCommands& commands(int i) { return commands_[i]; }
  // Events of table i from the last call to step().
  const std::vector<Event>& events(int i) const { return events_[i]; }

  // Steps every table `steps` times with its current commands.
  void step(int steps = 1);
  // Runs fn(i) for every table on the pool (e.g. a policy writing commands, a reset).
  void for_each(const std::function<void(int)>& fn);

  // Memory a table takes: its model, state, commands and event buffer (heap included).
  size_t bytes_per_table() const;

 private:
  void worker_loop(int worker);
  void run(const std::function<void(int)>& fn);

  std::vector<TableModel> models_;
  std::vector<TableState> states_;
  std::vector<MotorCommands> commands_;
  std::vector<std::vector<Event>> events_;

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int)>* job_ = nullptr;
  uint64_t generation_ = 0;
  int busy_ = 0;
  bool stopping_ = false;
};

}  // namespace foos::sim2d

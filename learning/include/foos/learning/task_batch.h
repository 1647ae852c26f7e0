// N copies of a task stepped together on a thread pool (EnvPool style): one call takes every
// table's action and gives back every observation, reward and end; a finished episode is reset
// at once (seed + a per-table counter) and its return and length are reported.
#pragma once

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "foos/learning/task.h"

namespace foos::learning {

// A fixed pool that runs fn(i) for i in [0, n) and waits; the calling thread works too.
class ParallelFor {
 public:
  explicit ParallelFor(int threads);  // 0: one per hardware core
  ~ParallelFor();
  ParallelFor(const ParallelFor&) = delete;
  ParallelFor& operator=(const ParallelFor&) = delete;
  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  void run(int n, const std::function<void(int)>& fn);

 private:
  void work(int self);
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int)>* fn_ = nullptr;
  int n_ = 0, next_ = 0, busy_ = 0;
  uint64_t generation_ = 0;
  bool stopping_ = false;
};

struct EpisodeEnd {
  int table;
  double episode_return;
  int length;
  bool truncated;
  std::vector<double> metrics;  // Task::metrics() at the end
};

class TaskBatch {
 public:
  using Factory = std::function<std::unique_ptr<Task>(int table)>;
  TaskBatch(int tables, const Factory& make, uint64_t seed, int threads = 0);

  int size() const { return static_cast<int>(tasks_.size()); }
  int observation_size() const { return obs_size_; }
  Task& task(int i) { return *tasks_[i]; }

  // Resets every table; observations into obs (size() x observation_size(), row-major).
  void reset(std::vector<float>& obs);
  // One decision step of every table. rewards, terminal, truncated get size() entries; obs is
  // the observation after the step, or, for a table whose episode just ended, the first one of
  // its next episode (the ended one's last is in final_obs()). Episodes that ended are
  // appended to `ended`.
  void step(const std::vector<Action>& actions, std::vector<float>& obs,
            std::vector<float>& rewards, std::vector<uint8_t>& terminal,
            std::vector<uint8_t>& truncated, std::vector<EpisodeEnd>& ended);
  // The last observation of the episodes that ended in the last step (row i valid where
  // terminal or truncated), for bootstrapping the value of truncated ones.
  const std::vector<float>& final_obs() const { return final_obs_; }
  // Every table's Task::set_lesson (takes effect at each table's next reset).
  void set_lesson(int lesson);

 private:
  std::vector<std::unique_ptr<Task>> tasks_;
  ParallelFor pool_;
  uint64_t seed_;
  int obs_size_;
  std::vector<uint64_t> episodes_;  // per table, for its reset seeds
  std::vector<double> returns_;
  std::vector<int> lengths_;
  std::vector<float> final_obs_;
  std::vector<std::vector<double>> metrics_;
};

}  // namespace foos::learning

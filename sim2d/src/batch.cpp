#include "foos/sim2d/batch.h"

#include <algorithm>

namespace foos::sim2d {

TableBatch::TableBatch(const TableConfig& config, int tables, uint64_t seed, int threads) {
  models_.reserve(tables);
  for (int i = 0; i < tables; ++i) models_.push_back(build_model(config, seed + i));
  for (int i = 0; i < tables; ++i) states_.push_back(initial_state(models_[i]));
  commands_.assign(tables, hold_all());
  events_.resize(tables);
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::clamp(threads, 1, std::max(1, tables));
  for (int w = 1; w < threads; ++w) workers_.emplace_back([this, w] { worker_loop(w); });
}

TableBatch::~TableBatch() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

// Tables are split in contiguous blocks, one per thread: worker w takes block w, the calling
// thread block 0, so a table is always stepped by the same thread (and its Box2D scratch).
void TableBatch::run(const std::function<void(int)>& fn) {
  const int n = threads();
  {
    std::lock_guard lock(mutex_);
    job_ = &fn;
    busy_ = n - 1;
    ++generation_;
  }
  wake_.notify_all();
  const int per = (size() + n - 1) / n;
  for (int i = 0; i < std::min(per, size()); ++i) fn(i);
  std::unique_lock lock(mutex_);
  done_.wait(lock, [this] { return busy_ == 0; });
  job_ = nullptr;
}

void TableBatch::worker_loop(int worker) {
  uint64_t seen = 0;
  for (;;) {
    const std::function<void(int)>* job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
      job = job_;
    }
    const int n = threads();
    const int per = (size() + n - 1) / n;
    for (int i = worker * per; i < std::min((worker + 1) * per, size()); ++i) (*job)(i);
    {
      std::lock_guard lock(mutex_);
      --busy_;
    }
    done_.notify_one();
  }
}

void TableBatch::step(int steps) {
  run([this, steps](int i) {
    events_[i].clear();
    for (int k = 0; k < steps; ++k) sim2d::step(models_[i], states_[i], commands_[i], &events_[i]);
  });
}

void TableBatch::for_each(const std::function<void(int)>& fn) {
  run(fn);
}

size_t TableBatch::bytes_per_table() const {
  const TableModel& m = models_.front();
  size_t heap = m.figures.capacity() * sizeof(FigureModel) +
                m.config.rods.capacity() * sizeof(RodConfig) +
                m.config.figure_errors.capacity() * sizeof(FigureError);
  for (const RodConfig& r : m.config.rods) heap += r.id.capacity() + 1;
  size_t events = 0;
  for (const auto& e : events_) events += e.capacity() * sizeof(Event);
  return sizeof(TableModel) + heap + sizeof(TableState) + sizeof(MotorCommands) +
         sizeof(std::vector<Event>) + events / events_.size();
}

}  // namespace foos::sim2d

#include "foos/learning/task_batch.h"

#include <stdexcept>

namespace foos::learning {

ParallelFor::ParallelFor(int threads) {
  if (threads <= 0) threads = std::max(1u, std::thread::hardware_concurrency());
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { work(i); });
}

ParallelFor::~ParallelFor() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& w : workers_) w.join();
}

void ParallelFor::run(int n, const std::function<void(int)>& fn) {
  {
    std::lock_guard lock(mutex_);
    fn_ = &fn;
    n_ = n;
    next_ = 0;
    busy_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  wake_.notify_all();
  // The calling thread takes items too.
  for (;;) {
    int i;
    {
      std::lock_guard lock(mutex_);
      if (next_ >= n_) break;
      i = next_++;
    }
    fn(i);
  }
  std::unique_lock lock(mutex_);
  done_.wait(lock, [&] { return busy_ == 0; });
  fn_ = nullptr;
}

void ParallelFor::work(int) {
  uint64_t seen = 0;
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stopping_ || generation_ != seen; });
    if (stopping_) return;
    seen = generation_;
    while (next_ < n_) {
      const int i = next_++;
      lock.unlock();
      (*fn_)(i);
      lock.lock();
    }
    if (--busy_ == 0) done_.notify_all();
  }
}

TaskBatch::TaskBatch(int tables, const Factory& make, uint64_t seed, int threads)
    : pool_(threads), seed_(seed) {
  if (tables < 1) throw std::invalid_argument("TaskBatch: tables must be >= 1");
  for (int i = 0; i < tables; ++i) tasks_.push_back(make(i));
  obs_size_ = tasks_[0]->observation_size();
  for (const auto& t : tasks_)
    if (t->observation_size() != obs_size_)
      throw std::invalid_argument("TaskBatch: the tables' observation sizes differ");
  episodes_.assign(tables, 0);
  returns_.assign(tables, 0.0);
  lengths_.assign(tables, 0);
  final_obs_.assign(static_cast<size_t>(tables) * obs_size_, 0.0f);
}

namespace {
// A distinct seed per (batch seed, table, episode).
uint64_t episode_seed(uint64_t seed, int table, uint64_t episode) {
  uint64_t z =
      seed + 0x9E3779B97F4A7C15ull * (static_cast<uint64_t>(table) * 1000003ull + episode + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
}  // namespace

void TaskBatch::reset(std::vector<float>& obs) {
  obs.resize(static_cast<size_t>(size()) * obs_size_);
  pool_.run(size(), [&](int i) {
    tasks_[i]->reset(episode_seed(seed_, i, episodes_[i]));
    tasks_[i]->observe(obs.data() + static_cast<size_t>(i) * obs_size_);
    returns_[i] = 0;
    lengths_[i] = 0;
  });
}

void TaskBatch::step(const std::vector<Action>& actions, std::vector<float>& obs,
                     std::vector<float>& rewards, std::vector<uint8_t>& terminal,
                     std::vector<uint8_t>& truncated, std::vector<EpisodeEnd>& ended) {
  if (static_cast<int>(actions.size()) != size())
    throw std::invalid_argument("TaskBatch::step: one action per table");
  const size_t n = static_cast<size_t>(size());
  obs.resize(n * obs_size_);
  rewards.resize(n);
  terminal.resize(n);
  truncated.resize(n);
  std::vector<uint8_t> finished(n, 0);
  metrics_.resize(n);
  pool_.run(size(), [&](int i) {
    Task& t = *tasks_[i];
    const StepResult r = t.step(actions[i]);
    rewards[i] = static_cast<float>(r.reward);
    terminal[i] = r.terminal;
    truncated[i] = r.truncated;
    returns_[i] += r.reward;
    ++lengths_[i];
    float* o = obs.data() + static_cast<size_t>(i) * obs_size_;
    if (r.terminal || r.truncated) {
      t.observe(final_obs_.data() + static_cast<size_t>(i) * obs_size_);
      finished[i] = 1;
      metrics_[i] = t.metrics();
      t.reset(episode_seed(seed_, i, ++episodes_[i]));
    }
    t.observe(o);
  });
  for (size_t i = 0; i < n; ++i)
    if (finished[i]) {
      ended.push_back({static_cast<int>(i), returns_[i], lengths_[i], truncated[i] != 0,
                       std::move(metrics_[i])});
      returns_[i] = 0;
      lengths_[i] = 0;
    }
}

void TaskBatch::set_lesson(int lesson) {
  for (auto& t : tasks_) t->set_lesson(lesson);
}

}  // namespace foos::learning

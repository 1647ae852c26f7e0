#include "foos/learning/curriculum.h"

#include <algorithm>
#include <numeric>

namespace foos::learning {

Curriculum::Curriculum(std::vector<Lesson> lessons, int64_t max_steps, int start)
    : lessons_(std::move(lessons)), max_steps_(std::max<int64_t>(1, max_steps)) {
  if (!lessons_.empty()) index_ = std::clamp(start, 0, size() - 1);
}

void Curriculum::add_episode(double episode_return) {
  if (empty()) return;
  ++episodes_in_lesson_;
  window_.push_back(episode_return);
  const size_t cap = static_cast<size_t>(std::max(1, lesson().min_lesson_length));
  while (window_.size() > cap) window_.pop_front();
}

bool Curriculum::update(int64_t steps) {
  if (last()) return false;
  const Lesson& l = lesson();
  if (episodes_in_lesson_ < l.min_lesson_length) return false;
  bool advance = false;
  if (l.measure == "progress") {
    measure_ = static_cast<double>(steps) / static_cast<double>(max_steps_);
    advance = measure_ > l.threshold;
  } else {
    if (window_.empty()) return false;
    double m = std::accumulate(window_.begin(), window_.end(), 0.0) / window_.size();
    if (l.signal_smoothing) {
      m = 0.25 * smoothing_ + 0.75 * m;
      smoothing_ = m;
    }
    measure_ = m;
    advance = m > l.threshold;
  }
  if (!advance) return false;
  ++index_;
  window_.clear();
  episodes_in_lesson_ = 0;
  return true;
}

}  // namespace foos::learning

// A curriculum over the task's lessons (paper 001, 5.2) with ML-Agents' semantics: lesson i's
// completion criteria gate the move to lesson i + 1; the reward measure is the mean return of
// the last min_lesson_length episodes played in the current lesson (the window empties at each
// change), the progress measure is steps / max_steps; either needs min_lesson_length episodes in
// the lesson first, and moves on when the measure is strictly above the threshold.
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

#include "foos/learning/hyperparameters.h"

namespace foos::learning {

class Curriculum {
 public:
  // `lessons` as Hyperparameters::curriculum (may be empty: one implicit lesson, never moves);
  // `start` the lesson index to begin at (a resumed run's), clamped to the last one.
  Curriculum(std::vector<Lesson> lessons, int64_t max_steps, int start = 0);

  bool empty() const { return lessons_.empty(); }
  int size() const { return static_cast<int>(lessons_.size()); }
  int index() const { return index_; }  // position in the list
  // The lesson being played; only valid when !empty().
  const Lesson& lesson() const { return lessons_[index_]; }
  // Task::set_lesson's argument for the current lesson (`fallback` when empty).
  int value(int fallback = 0) const { return empty() ? fallback : lesson().value; }
  bool last() const { return empty() || index_ + 1 >= size(); }

  // One finished episode of the current lesson.
  void add_episode(double episode_return);
  // Checks the current lesson's criteria at `steps` decision steps; moves to the next lesson and
  // returns true when they hold (at most one lesson per call). The new lesson starts with an
  // empty episode window.
  bool update(int64_t steps);

  int episodes_in_lesson() const { return episodes_in_lesson_; }
  // The last value compared with the threshold (mean, smoothed or not, or progress).
  double measure() const { return measure_; }

 private:
  std::vector<Lesson> lessons_;
  int64_t max_steps_;
  int index_ = 0;
  std::deque<double> window_;  // the last min_lesson_length returns of this lesson
  int episodes_in_lesson_ = 0;
  double smoothing_ = 0;  // ML-Agents' smoothed reward, 0 at the start of the run
  double measure_ = 0;
};

}  // namespace foos::learning

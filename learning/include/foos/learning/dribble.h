// Dribbling (paper 001, 4.3 and 5.2): tick-tacks on the midfield rod plus long lateral passes
// to a requested pair of adjacent figures given as input.
#pragma once

#include <random>

#include "foos/learning/shaping.h"
#include "foos/learning/task.h"

namespace foos::learning {

// Observation: the own midfield's frames (ball x, y; rod lateral, angle) over three decision
// steps, then the requested pair as a one-hot of kPairs (pair p = side-frame figures p and
// p + 1, figures numbered from the side frame's -y, i.e. the agent's right). Actions: one rod.
// Rewards: +1 per contact alternating between the two figures of the requested pair, +3 when
// a figure of the requested pair touches the ball after one outside it did (a completed
// dribble); with shaping, the movement penalty. Ends: the ball leaves the rod's reach or the
// field; truncated after max_steps (800). Lessons: 0 the pair never changes, 1 it changes once,
// retarget_delay_s after the first dribble, 2 it changes retarget_delay_s after every dribble.
class DribbleTask : public RodTask {
 public:
  static constexpr int kPairs = 4;  // of the midfield's 5 figures
  static constexpr int kLessons = 3;
  struct Config {
    int side = 0;
    ActionSpace action_space = ActionSpace::Discrete;
    DiscretePower discrete_power;  // of the discrete choices (observation.h)
    int max_steps = 800;
    int decision_steps = 20;  // physics steps per decision (20 ms)
    double reach_margin_m = 0.01;
    bool reward_shaping = false;  // the movement penalty
    int lesson = 0;
    double retarget_delay_s = 0.5;  // the paper's "small delay" before the next pair
  };
  DribbleTask(const sim2d::TableModel& model, const Config& config);

  std::string name() const override { return "dribble"; }
  double reach_margin_m() const override { return config_.reach_margin_m; }
  std::vector<float> extra_inputs() const override;
  int lessons() const override { return kLessons; }
  void set_lesson(int lesson) override;
  int lesson() const override { return lesson_; }
  std::vector<std::string> metric_names() const override {
    return {"tick_tacks", "target_tick_tacks", "dribbles"};
  }
  std::vector<double> metrics() const override {
    return {double(tick_tacks_), double(target_tick_tacks_), double(dribbles_)};
  }
  void reset(uint64_t seed) override;
  StepResult step(const Action& action) override;

  // The requested pair (side frame); set_target also clears a pending change.
  int target() const { return target_; }
  void set_target(int pair);
  int tick_tacks() const { return tick_tacks_; }
  int target_tick_tacks() const { return target_tick_tacks_; }
  int dribbles() const { return dribbles_; }
  int target_changes() const { return target_changes_; }
  // The reward of a contact by side-frame figure `figure` (0..4); updates the counters, the
  // last figure and, after a dribble, schedules the lesson's next target.
  double contact_reward(int figure);
  // The side-frame figure index of a table-frame one on this rod.
  int side_figure(int table_figure) const;

 private:
  bool in_target(int figure) const { return figure == target_ || figure == target_ + 1; }
  int draw_target_away_from(int pair);

  Config config_;
  int rod_;
  int figures_;
  int lesson_;         // asked for by set_lesson
  int active_lesson_;  // played since the last reset
  int target_ = 0;
  int last_figure_ = -1;
  bool dribble_pending_ = true;  // the current pair has not been reached yet
  double retarget_at_s_ = -1;    // < 0: no change pending
  int tick_tacks_ = 0, target_tick_tacks_ = 0, dribbles_ = 0, target_changes_ = 0;
  std::mt19937_64 rng_;
};

}  // namespace foos::learning

// The paper-001 tasks as reinforcement-learning environments on one in-process table: the
// agent controls some of one side's rods through the control library, decides every 20 ms of
// table time (20 physics steps), and sees positions only (ball x, y; each controlled rod's
// lateral position and angle) over its three last decision steps, in its side frame.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "foos/control/table_loop.h"
#include "foos/learning/observation.h"
#include "foos/learning/shaping.h"
#include "foos/sim2d/step.h"
#include "foos/sim2d/table_model.h"

namespace foos::learning {

struct StepResult {
  double reward = 0;
  bool terminal = false;   // the episode ended (the ball left the rod's reach, ...)
  bool truncated = false;  // the step limit interrupted it
};

class Task {
 public:
  virtual ~Task() = default;
  virtual std::string name() const = 0;
  virtual int observation_size() const = 0;
  virtual int controlled_rods() const = 0;
  virtual void reset(uint64_t seed) = 0;
  virtual StepResult step(const Action& action) = 0;
  // The observation of the current state, observation_size() floats.
  virtual void observe(float* out) const = 0;
  virtual const sim2d::TableState& state() const = 0;
  virtual const sim2d::TableModel& model() const = 0;
  virtual ActionSpace action_space() const = 0;
  // The power level of a discrete action's non-hold choices (full power unless configured).
  virtual DiscretePower discrete_power() const { return {}; }
  // The side the agent plays and what it observes: observe() writes the layout's frames (from
  // control::view_of the state) then the task's extra inputs, so that foos-agent can build the
  // same observation from DDS samples.
  virtual int side() const = 0;
  virtual ObservationLayout layout() const = 0;
  // The roles of the own rods the agent commands, in action order.
  virtual std::vector<control::Role> controlled_roles() const = 0;
  // The task's extra inputs for the current episode (layout().extra values).
  virtual std::vector<float> extra_inputs() const { return {}; }
  // Decisions after which an episode is truncated (0: none).
  virtual int max_decisions() const { return 0; }
  // Whether an episode played on a table the task does not own (foos-agent on DDS) is over,
  // from what an agent sees: its side-frame view and the table's events since its last
  // decision. The step limit (max_decisions) is the caller's to count.
  // By default: once no ball is in play.
  virtual bool episode_over(const control::PlayerView& view,
                            const std::vector<sim2d::Event>& /*events*/) const {
    return !view.ball.visible;
  }

  // Curriculum (paper 001, 4.4): lessons 0 .. lessons()-1; set_lesson takes effect at the next
  // reset(). Tasks without lessons have one.
  virtual int lessons() const { return 1; }
  virtual void set_lesson(int /*lesson*/) {}
  virtual int lesson() const { return 0; }

  // What an episode achieved beyond its return (tick-tacks, dribbles, pass outcome, ...), read
  // when it ends, before the next reset(): names are fixed per task, values one per name.
  virtual std::vector<std::string> metric_names() const { return {}; }
  virtual std::vector<double> metrics() const { return {}; }
};

// What the tasks on one in-process table share: the table and its loop (control::TableLoop,
// every rod's controller at 1 kHz), the agent's side and action space, the controlled rods
// (and any other rod the task drives), the observation history of the controlled rods'
// layout, the movement penalty and the decision count. A decision is start_decision, then
// physics steps (controllers -> motors -> the table's step -> events()), then end_decision.
class RodTask : public Task {
 public:
  int observation_size() const override { return history_.layout().size(); }
  int controlled_rods() const override { return static_cast<int>(roles_.size()); }
  ActionSpace action_space() const override { return action_space_; }
  DiscretePower discrete_power() const override { return discrete_power_; }
  // Throws std::invalid_argument (validate(DiscretePower)) for a level outside (0, 1].
  void set_discrete_power(const DiscretePower& power);
  int side() const override { return side_; }
  ObservationLayout layout() const override { return history_.layout(); }
  std::vector<control::Role> controlled_roles() const override { return roles_; }
  int max_decisions() const override { return max_steps_; }
  // The ball out of play, stuck (at rest out of every figure's reach), or along x behind the
  // rearmost or beyond the foremost controlled rod by more than the model's reach plus
  // reach_margin_m(): the terminal rule of decide_on_rod, seen from the view.
  bool episode_over(const control::PlayerView& view,
                    const std::vector<sim2d::Event>& events) const override;
  virtual double reach_margin_m() const { return 0.01; }
  // The layout's frames, then extra_inputs().
  void observe(float* out) const override;
  const sim2d::TableState& state() const override { return state_; }
  const sim2d::TableModel& model() const override { return model_; }

  // For hand-built situations (tests, scenarios): change the state, then restart the
  // observation history from it.
  sim2d::TableState& mutable_state() { return state_; }
  void restart_history();
  int steps() const { return steps_; }  // decisions in this episode

 protected:
  // Throws std::invalid_argument, its message starting with `name`, for a side other than 0 and
  // 1 or max_steps or decision_steps below 1. `roles` are the own rods the actions command.
  RodTask(const std::string& name, const sim2d::TableModel& model, int side,
          ActionSpace action_space, int max_steps, int decision_steps,
          std::vector<control::Role> roles, const ObservationLayout& layout);

  // Drives table rod `rod` too (not one of the controlled ones); its index among the driven
  // rods, which are first the controlled ones in action order, then these.
  int drive(int rod);
  // Driven rod k's controller (table frame).
  control::RodController& controller(int k) { return loop_.rod(driven_[k]); }
  void reset_controller(int k);  // a fresh controller for driven rod k
  // An episode starts from state_: fresh controllers, motors holding, no decisions yet, the
  // history restarted.
  void start_episode();

  // The controlled rods' commands (side frame) of `action`; throws std::invalid_argument for a
  // malformed one (rod_command_of).
  std::vector<control::RodCommand> side_commands(const Action& action) const;
  // A decision starts: the commands to their rods' controllers from now; the movement penalty
  // of `action` with shaping, else 0.
  double start_decision(const std::vector<control::RodCommand>& commands, const Action& action,
                        bool shaping);
  // One physics step: every driven rod's controller output to its motors, then the table's
  // step; events() are that step's.
  void physics_step();
  const std::vector<sim2d::Event>& events() const { return events_; }
  // The ball out of play, or farther along x from table rod `rod` than the model's reach plus
  // margin_m.
  bool ball_out_of_reach(int rod, double margin_m) const;
  // A decision ends: counted, its state pushed to the history. Whether it was the episode's
  // max_steps-th.
  bool end_decision();
  // The whole decision of a task played on table rod `rod`: start_decision, then decision_steps
  // physics steps, each followed by after_step(reward), which adds what the step earned; the
  // episode ends when the ball leaves the rod's reach (ball_out_of_reach, terminal) or after
  // max_steps decisions (truncated).
  template <class AfterStep>
  StepResult decide_on_rod(const Action& action, bool shaping, int rod, double margin_m,
                           AfterStep after_step) {
    StepResult result;
    result.reward += start_decision(side_commands(action), action, shaping);
    for (int i = 0; i < decision_steps_; ++i) {
      physics_step();
      after_step(result.reward);
      if (ball_out_of_reach(rod, margin_m)) {
        result.terminal = true;
        break;
      }
    }
    result.truncated = end_decision() && !result.terminal;
    return result;
  }

  sim2d::TableModel model_;
  sim2d::TableState state_;

 private:
  int side_;
  ActionSpace action_space_;
  DiscretePower discrete_power_;
  int max_steps_, decision_steps_;
  std::vector<control::Role> roles_;
  std::vector<int> driven_;  // table rod indices
  control::TableLoop loop_;
  std::vector<sim2d::Event> events_;
  PositionHistory history_;
  MovementPenalty movement_;
  int steps_ = 0;
};

// Tick-tacking (paper 001, 4.2) on the midfield rod of `side`: the ball is placed anywhere along
// the rod within reach of a figure, the rod at a random position and angle; +1 per contact with
// a figure adjacent to the one that touched the ball last; at most 500 decision steps; the
// episode ends when the ball leaves the rod's reach.
class TickTackTask : public RodTask {
 public:
  struct Config {
    int side = 0;
    ActionSpace action_space = ActionSpace::Discrete;
    DiscretePower discrete_power;  // of the discrete choices (observation.h)
    int max_steps = 500;
    int decision_steps = 20;  // physics steps per decision (20 ms)
    // The ball is within reach while |ball x - rod x| stays below this (metres): a little
    // more than a figure can touch (TableModel::reach_x_m).
    double reach_margin_m = 0.01;
    bool reward_shaping = false;  // the movement penalty (shaping.h)
  };
  TickTackTask(const sim2d::TableModel& model, const Config& config);

  std::string name() const override { return "tick_tack"; }
  double reach_margin_m() const override { return config_.reach_margin_m; }
  std::vector<std::string> metric_names() const override { return {"tick_tacks"}; }
  std::vector<double> metrics() const override { return {static_cast<double>(tick_tacks_)}; }
  void reset(uint64_t seed) override;
  StepResult step(const Action& action) override;

  int tick_tacks() const { return tick_tacks_; }
  // The reward of one contact: +1 when `figure` (index along the rod) is adjacent to the last
  // figure that touched the ball, else 0. Updates the last figure.
  double contact_reward(int figure);

 private:
  Config config_;
  int rod_;
  int last_figure_ = -1;
  int tick_tacks_ = 0;
  std::mt19937_64 rng_;
};

}  // namespace foos::learning

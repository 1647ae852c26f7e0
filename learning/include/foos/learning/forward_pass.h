// Forward passing (paper 001, 4.4 and 5.2): the own midfield (passer) shoots the ball through
// the opponent's midfield, driven by one of the paper's rule-based policies, to the own attack
// (receiver), which must keep it. An episode is a finite state machine whose transitions
// carry the rewards; diagram() draws the very table step() runs on.
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "foos/control/policy_paper.h"
#include "foos/learning/pass_rewards.h"
#include "foos/learning/shaping.h"
#include "foos/learning/task.h"

namespace foos::learning {

// Observation: frames of the own midfield, own attack and opponent midfield (ball x, y; each
// rod's lateral, angle), three decision steps, no extra inputs. Actions: two rods, passer then
// receiver. Rewards: the transitions' (transitions()); with shaping also the movement penalty
// of both rods and, while the receiver holds the ball, the stillness reward. Ends: a terminal
// state or max_steps (800) decisions (truncated, "timeout").
class ForwardPassTask : public RodTask {
 public:
  enum class State { Start, Passed, Received, Caught, Blocked, MissedCatch, Lost, Timeout };
  // What the physics shows, checked after every physics step in this order; the first one with
  // a transition from the current state fires.
  enum class Signal {
    OpponentTouch,  // a figure of the opponent rod touched the ball
    OutOfPlay,      // the ball left the field or went into a goal
    BallBehind,     // the ball is behind the passer's reach (toward the own goal)
    AtReceiver,     // the ball is within the receiver's reach
    LeftReceiver,   // it is not (any more)
    Held,           // within the receiver's reach for catch_hold_s without a break
    BallAhead,      // the ball is ahead of the passer's reach
    BallDead,       // slower than dead_speed_mps for dead_time_s
    StepLimit,      // max_steps decisions (checked after the last one)
  };
  struct Transition {
    State from;
    Signal signal;
    State to;
    double reward;
  };
  // The machine: every transition with its reward (pass_rewards.h).
  static std::vector<Transition> transitions(const PassRewards& rewards = {});
  // transitions() as Graphviz DOT (render with `dot -Tsvg`): terminal states dashed, the
  // initial state dotted, as the paper's Fig. 5.
  static std::string diagram(const PassRewards& rewards = {});
  static const char* to_string(State state);
  static const char* to_string(Signal signal);
  static bool terminal(State state);

  static constexpr int kLessons = 5;
  // The paper's simulator is Unity, whose default fixed physics step is 0.02 s (the paper does
  // not change or state it): its catch of "100 simulation steps" is 2.0 s of table time, 2000
  // of our 1 ms physics steps, 100 of our 20 ms decision steps.
  static constexpr double kPaperPhysicsStep_s = 0.02;
  static constexpr double kPaperCatchSteps = 100;

  struct Config {
    int side = 0;
    ActionSpace action_space = ActionSpace::Discrete;
    DiscretePower discrete_power;  // of the discrete choices (observation.h)
    int max_steps = 800;
    int decision_steps = 20;
    double reach_margin_m = 0.01;  // beyond TableModel::reach_x_m: a rod's zone along x
    bool reward_shaping = false;
    PassRewards rewards;  // of the state machine's transitions
    // Lesson 4's opponent: "oscillating", "tracking", "biased_random", "deceptive", or "all"
    // (one of the four drawn per episode).
    std::string opponent = "all";
    int lesson = 0;
    double catch_hold_s = kPaperCatchSteps * kPaperPhysicsStep_s;
    double dead_speed_mps = 0.02;  // a ball this slow between the rods is dead ...
    double dead_time_s = 0.5;      // ... after this long
  };
  ForwardPassTask(const sim2d::TableModel& model, const Config& config);

  std::string name() const override { return "forward_pass"; }
  double reach_margin_m() const override { return config_.reach_margin_m; }
  // Lessons (paper 5.2, its 1-5): 0 no opponent (its figures raised horizontal), 1 a stationary
  // opponent with a figure in the way of the straight pass, 2 a stationary opponent at a random
  // position and angle, 3 the oscillating opponent, 4 Config::opponent.
  int lessons() const override { return kLessons; }
  void set_lesson(int lesson) override;
  int lesson() const override { return lesson_; }
  std::vector<std::string> metric_names() const override;
  std::vector<double> metrics() const override;
  void reset(uint64_t seed) override;
  StepResult step(const Action& action) override;

  // For hand-built situations (with RodTask's mutable_state and restart_history).
  State pass_state() const { return fsm_; }
  void set_pass_state(State s);
  // The opponent rod's policy this episode: "none" (raised), "fixed", or a paper policy's name.
  const std::string& opponent_name() const { return opponent_name_; }
  // Replaces this episode's opponent by a rod held at a side-frame (of the opponent) lateral
  // fraction and angle, placed there.
  void set_fixed_opponent(double lateral_fraction, double angle_rad);
  int passes() const { return passes_; }
  const PassRewards& rewards() const { return config_.rewards; }
  int passer_rod() const { return passer_; }
  int receiver_rod() const { return receiver_; }
  int opponent_rod() const { return opponent_; }

 private:
  // Fires `signal` when it has a transition from the current state; returns its reward.
  bool fire(Signal signal, double& reward);
  void place_opponent(double lateral_fraction, double angle_rad);
  // The opponent rod's policy of a player spec (control::PlayerRegistry); throws
  // std::invalid_argument for a bad spec.
  std::unique_ptr<control::RodPolicy> opponent_policy(const std::string& spec) const;
  double side_x(double table_x) const { return sim2d::side_sign(config_.side) * table_x; }

  Config config_;
  int passer_, receiver_, opponent_;
  int opponent_driven_;  // the opponent rod's index among RodTask's driven rods
  int lesson_, active_lesson_;
  std::vector<std::string> lesson4_;  // the opponents (player specs) lesson 4 draws from
  control::PlayerGeometry opponent_geometry_;
  std::unique_ptr<control::RodPolicy> policy_;
  std::string opponent_name_ = "none";
  std::vector<Transition> transitions_;  // transitions(config_.rewards)
  State fsm_ = State::Start;
  double received_at_s_ = 0;
  double slow_since_s_ = -1;  // < 0: the ball is not slow
  int passes_ = 0;
  double arrival_speed_mps_ = 0;  // the ball's speed as it reached the receiver
  bool missed_through_ = false;   // the missed catch left ahead of the receiver (under or past it)
  bool caught_pinned_ = false;    // a receiver's figure pinned the ball as the catch completed
  // metrics: sums over physics steps (rod speeds) and decision steps (ball after the catch)
  double passer_lateral_sum_ = 0, passer_angular_sum_ = 0;
  double receiver_lateral_sum_ = 0, receiver_angular_sum_ = 0;
  int physics_steps_ = 0;
  double ball_after_catch_sum_ = 0;
  int after_catch_steps_ = 0;
  std::mt19937_64 rng_;
};

}  // namespace foos::learning

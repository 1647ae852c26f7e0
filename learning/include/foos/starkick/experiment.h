// The paper's experiment (Fig. 8 to 12): trial after trial a pass, a lock by the lock learner,
// and when it locked a slide-kick by the imitation learner, both learning in one process; the
// reward 1 for a goal, 0.5 for a kick that missed, 0 otherwise.
#pragma once

#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "foos/starkick/lock_action.h"
#include "foos/starkick/slide_kick.h"

namespace foos::starkick {

struct ExperimentConfig {
  RigConfig rig;
  LockActionConfig lock;
  LockLearnerConfig lock_learner;
  SlideKickConfig slide_kick;
  double settle_s = 0.05;            // after the lock is seen, before the slide-kick starts
  double feedback_period_s = 0.010;  // the encoder samples the imitation learner gets
  double kicked_speed_mps = 1.0;     // our figure sent the ball off at least this fast: kicked
  double evaluate_s = 1.2;           // from the slide-kick's start until the outcome counts
  bool learn = true;                 // false: both learners keep their initial guesses (a baseline)
  // Another stream of passes on the same table (the seed fixes the figure's errors): to
  // evaluate fixed parameters on passes they were not learned from.
  uint64_t pass_stream = 0;
};

struct TrialRecord {
  int trial = 0;
  double pass_speed_mps = 0;
  double a_w_rad = 0, x_w_m = 0;  // the lock parameters this trial used
  LockFeedback lock;
  bool truly_pinned = false;          // ground truth, logs only
  bool slide_kick = false;            // performed (the lock was seen)
  double d_lateral = 0, d_angle = 0;  // eq. 3 of this trial's slide-kick
  bool kicked = false, goal = false;
  double reward = 0;
  SlideKickFeedback feedback;  // the performed slide-kick, normalised
};

// Learned state of both learners (saved between sessions).
struct LearnedState {
  LockState lock;
  SlideKickState slide_kick;
  std::string demonstration_description;
};

class TrialMachine;

class Experiment {
 public:
  // seed: the table's mechanical errors, the passes and the sensor noise. `resume`: continue
  // from a saved session (same demonstration) instead of the initial guesses.
  Experiment(const ExperimentConfig& config, const Demonstration& demo, uint64_t seed,
             const std::optional<LearnedState>& resume = std::nullopt);
  ~Experiment();
  Experiment(const Experiment&) = delete;  // the trial machine holds the learners
  Experiment& operator=(const Experiment&) = delete;

  TrialRecord run_trial();
  LearnedState learned() const;
  const TableRig& rig() const { return rig_; }
  const LockLearner& lock_learner() const { return lock_; }
  const SlideKickLearner& slide_kick_learner() const { return slide_; }

 private:
  ExperimentConfig config_;
  TableRig rig_;
  LockLearner lock_;
  SlideKickLearner slide_;
  std::unique_ptr<TrialMachine> machine_;  // the one trial state machine (trial.h)
  std::mt19937_64 rng_;
  int trials_ = 0;
};

// One seed's session, as `foos starkick` runs it per seed: `trials` trials learning from
// `resume` (or the initial guesses); then, with evaluate > 0 and learning on, the session's
// first and its learned parameters each on `evaluate` fresh passes of the same table
// (pass_stream 1) without learning.
struct SeedRun {
  uint64_t seed = 0;
  double angle_error_rad = 0, x_error_m = 0;  // the active figure's drawn mechanical errors
  std::vector<TrialRecord> trials;
  LearnedState learned;
  struct Evaluation {
    double a_w_rad = 0, x_w_m = 0, lock_rate = 0, reward = 0;
  };
  std::optional<Evaluation> first, final;
};
SeedRun run_seed(const ExperimentConfig& config, const Demonstration& demo, uint64_t seed,
                 int trials, int evaluate,
                 const std::optional<LearnedState>& resume = std::nullopt);

// Statistics of the figures over seeds. Mean of v[i - half .. i + half] clipped to the range
// (the paper's 9-trial smoothing: half 4).
std::vector<double> smooth(const std::vector<double>& v, int half);
// Mean and sample standard deviation of element i over the rows that have it.
void mean_sd(const std::vector<std::vector<double>>& rows, size_t i, double& mean, double& sd);
// Mean over every row's elements from..to-1.
double window_mean(const std::vector<std::vector<double>>& rows, size_t from, size_t to);

// The initial lock guess for a rig's model (figure length and thickness, ball diameter).
std::pair<double, double> initial_lock_guess(const sim2d::TableModel& model);

// Where the right lock parameters of one figure lie: over a grid of (a_w, x_w), the lock rate
// over `speeds`; the "right" parameters are the centroid of the grid points within 5% of the
// best rate, weighted by how high |a_l| they lock (the paper's "optimally locked").
struct RightLockParameters {
  double a_w_rad = 0, x_w_m = 0;
  double best_rate = 0;
};
RightLockParameters right_lock_parameters(TableRig& rig, const LockActionConfig& config,
                                          const std::vector<double>& speeds,
                                          double a_step_rad = 0.04, double x_step_m = 0.005);

}  // namespace foos::starkick

// A Star-Kick learning session against a table in another process (foos-starkick on DDS): the
// learners, the one trial machine (trial.h), the pass speeds and the session's bookkeeping
// (trials played, locks, goals, when it is done, the learned state saved after every trial),
// without a transport. Its owner feeds it each decision tick's view of the table and sends
// what it answers: a rod command, or the table to reset to for the next trial (and holds until
// the reset is in, then calls table_ready).
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <string>

#include "foos/control/rod_command.h"
#include "foos/sim2d/table_model.h"
#include "foos/starkick/experiment.h"
#include "foos/starkick/trial.h"

namespace foos::starkick {

struct SessionOptions {
  int trials = 20;         // then done; 0: until stopped
  uint64_t seed = 1;       // the lock learner's search
  uint64_t pass_seed = 1;  // the pass speeds
  std::string state_file;  // continued from (the caller loads it), saved after each trial
};

// A pass speed from the pass distribution, truncated to its range (redrawn up to 1000 times,
// then its mean).
double draw_pass_speed(const PassConfig& pass, std::mt19937_64& rng);

class Session {
 public:
  // The active rod is home.attack's middle figure (TableRig's default). `resume`: a learned
  // state to continue from (same demonstration), or the initial guesses for `model`.
  Session(const ExperimentConfig& config, const sim2d::TableModel& model, const Demonstration& demo,
          const SessionOptions& options, const std::optional<LearnedState>& resume);
  Session(const Session&) = delete;  // the trial machine holds the learners
  Session& operator=(const Session&) = delete;

  // Between trials (and before the first): the next trial's table, with the trial's
  // parameters drawn. Then hold until the reset is in and call table_ready.
  bool wants_reset() const;
  sim2d::TableState next_trial();
  bool resetting() const { return machine_.phase() == TrialMachine::Phase::Resetting; }
  void table_ready(double time_s) { machine_.table_ready(time_s); }

  struct Step {
    std::optional<control::RodCommand> command;  // none: the last command stays in force
    const TrialRecord* finished = nullptr;       // the trial that ended on this step
    std::string save_error;                      // the learned state could not be saved
  };
  // One decision tick of a running trial.
  Step step(const TrialInput& input);

  bool done() const { return options_.trials > 0 && played() >= options_.trials; }
  int played() const { return trial_ - first_trial_; }  // this session's trials
  int trial() const { return trial_; }                  // all trials, earlier sessions' too
  int locks() const { return locks_; }
  int goals() const { return goals_; }
  const LockLearner& lock() const { return lock_; }
  LearnedState learned() const;

 private:
  ExperimentConfig config_;
  sim2d::TableModel model_;
  std::string demo_description_;
  SessionOptions options_;
  LockLearner lock_;
  SlideKickLearner slide_;
  int trial_ = 0, first_trial_ = 0, locks_ = 0, goals_ = 0;
  std::mt19937_64 rng_;
  TrialMachine machine_;  // holds lock_ and slide_
};

// The CSV of foos-starkick's trials: one row a trial with the tick and table time it ended.
std::string session_csv_header();
std::string session_csv_row(const TrialRecord& r, uint64_t tick, double time_s);

}  // namespace foos::starkick

// What foos-agent decides each decision tick, without the bus: a trained policy (PolicyRunner)
// on its task's controlled rods, with the task's observation history, and (reset_episodes) the
// task's episodes on a simulated table: the first decision, the episode's time up or the
// task's own end (Task::episode_over) ask for a reset to the task's episode start for seed
// episode_seed + k; the caller sends it and holds until the table says it is in
// (reset_arrived). Tested in tests/learning/test_policy_agent.cpp; foos-agent binds it to the
// topics (services/agent/main.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "foos/control/players.h"
#include "foos/learning/policy_runner.h"
#include "foos/learning/task.h"

namespace foos::learning {

struct PolicyAgentConfig {
  bool stochastic = false;  // sample the actions instead of the most likely ones
  bool reset_episodes = false;
  uint64_t episode_seed = 1000;
  double episode_s = 0;      // table time per episode; 0: the task's max_decisions() decisions
  std::vector<float> extra;  // the task's extra inputs; empty: the task's own per episode
  double decision_period_s = control::kDecisionPeriod_s;
};

class PolicyAgent {
 public:
  // Throws std::invalid_argument when the policy does not fit the task (its observations,
  // rods or action space) or `extra` has the wrong size, naming both.
  PolicyAgent(PolicyRunner runner, std::unique_ptr<Task> task, const PolicyAgentConfig& config);

  struct Decision {
    std::vector<control::RodCommand> commands;  // one per controlled role; hold unless acted
    std::optional<Action> action;               // what the policy chose, when it acted
    std::optional<sim2d::TableState> reset;     // reset the table to this, then hold
    std::string refused;                        // why the policy did not act, if it refused
  };
  // A decision tick: the side's view of a finite table state at table time `time_s` and the
  // simulator's events since the last one.
  Decision decide(double time_s, const control::PlayerView& view,
                  const std::vector<sim2d::Event>& events);
  // A decision tick that holds: a state that could not be used (not finite: the history then
  // starts afresh), or a reset not yet in.
  Decision hold(bool fresh_history);
  // The reset asked for is in the table, at table time `time_s`: the episode counts from it.
  void reset_arrived(double time_s) { episode_start_s_ = time_s; }

  const PolicyRunner& runner() const { return runner_; }
  const Task& task() const { return *task_; }
  const std::vector<control::Role>& roles() const { return roles_; }
  // The last observation the policy saw (runner().observation_size() floats).
  const std::vector<float>& observation() const { return obs_; }
  double episode_s() const { return episode_s_; }
  uint64_t decisions() const { return decisions_; }  // the policy acted
  uint64_t episodes() const { return episodes_; }    // resets asked for

 private:
  bool episode_over(double time_s, const control::PlayerView& view,
                    const std::vector<sim2d::Event>& events) const;

  PolicyRunner runner_;
  std::unique_ptr<Task> task_;
  PolicyAgentConfig config_;
  std::vector<control::Role> roles_;
  PositionHistory history_;
  std::vector<float> extra_, obs_;
  double episode_s_;
  bool fresh_history_ = true;
  bool episode_started_ = false;
  double episode_start_s_ = 0;
  uint64_t decisions_ = 0, episodes_ = 0;
};

}  // namespace foos::learning

// A trained policy as a player: "policy:PATH" in every place that takes a player spec
// (control/player_registry.h). The policy plays its task's controlled rods (the task it was
// trained on, from its file), greedy, from the same observation the task builds (its layout's
// frames of the view, then the task's extra inputs); its other rods hold.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "foos/control/player_registry.h"
#include "foos/learning/policy_runner.h"
#include "foos/learning/task.h"

namespace foos::learning {

class PolicyPlayer : public control::Player {
 public:
  // Throws std::invalid_argument naming the path for a file that does not load or a policy
  // that does not fit its task.
  PolicyPlayer(const std::string& path, const sim2d::TableModel& model, int side);
  void reset(uint64_t seed) override;
  std::array<control::RodCommand, control::kRodsPerSide> decide(
      const control::PlayerView& view) override;
  std::string name() const override { return "policy:" + path_; }

 private:
  std::string path_;
  PolicyRunner runner_;
  std::unique_ptr<Task> task_;
  std::vector<control::Role> roles_;
  PositionHistory history_;
  std::vector<float> extra_, obs_;
  bool fresh_ = true;
};

// control::PlayerRegistry::instance() with "policy:PATH" registered: what the programs and
// the tasks that link the learning library make their players from.
control::PlayerRegistry& player_registry();

}  // namespace foos::learning

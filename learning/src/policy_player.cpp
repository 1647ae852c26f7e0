#include "foos/learning/policy_player.h"

#include <mutex>
#include <stdexcept>

#include "foos/learning/task_factory.h"

namespace foos::learning {

namespace {

std::unique_ptr<Task> task_of(const PolicyRunner& runner, const sim2d::TableModel& model, int side,
                              const std::string& path) {
  std::unique_ptr<Task> task = make_task(task_settings_of(runner.policy()), model, side);
  if (task->observation_size() != runner.observation_size() ||
      task->controlled_rods() != runner.rods())
    throw std::invalid_argument(path + ": the policy does not fit its task " + task->name() +
                                " (observation " + std::to_string(runner.observation_size()) +
                                " vs " + std::to_string(task->observation_size()) + ", rods " +
                                std::to_string(runner.rods()) + " vs " +
                                std::to_string(task->controlled_rods()) + ")");
  return task;
}

}  // namespace

PolicyPlayer::PolicyPlayer(const std::string& path, const sim2d::TableModel& model, int side)
    : path_(path),
      runner_(PolicyRunner::load(path)),
      task_(task_of(runner_, model, side, path)),
      roles_(task_->controlled_roles()),
      history_(task_->layout()),
      obs_(runner_.observation_size()) {}

void PolicyPlayer::reset(uint64_t seed) {
  runner_.seed(seed);
  task_->reset(seed);
  extra_ = task_->extra_inputs();
  fresh_ = true;
}

std::array<control::RodCommand, control::kRodsPerSide> PolicyPlayer::decide(
    const control::PlayerView& view) {
  std::array<control::RodCommand, control::kRodsPerSide> out{};
  if (fresh_)
    history_.restart(view);
  else
    history_.push(view);
  fresh_ = false;
  if (extra_.size() != static_cast<size_t>(task_->layout().extra)) extra_ = task_->extra_inputs();
  history_.write(obs_.data(), extra_.empty() ? nullptr : extra_.data());
  try {
    const Action a = runner_.act(obs_, /*greedy=*/true);
    for (size_t k = 0; k < roles_.size(); ++k)
      out[static_cast<int>(roles_[k])] =
          rod_command_of(runner_.action_space(), a, static_cast<int>(k),
                         static_cast<int>(roles_.size()), runner_.policy().discrete_power);
  } catch (const std::invalid_argument&) {
    fresh_ = true;  // a view the policy cannot act on (not finite): hold, start afresh
  }
  return out;
}

control::PlayerRegistry& player_registry() {
  static std::once_flag once;
  std::call_once(once, [] {
    control::PlayerRegistry::instance().add_path(
        "policy", "a trained policy file (foos train's policy.pb) on its task's rods",
        [](const control::PlayerContext& c,
           const std::string& path) -> std::unique_ptr<control::Player> {
          return std::make_unique<PolicyPlayer>(path, *c.model, c.side);
        });
  });
  return control::PlayerRegistry::instance();
}

}  // namespace foos::learning

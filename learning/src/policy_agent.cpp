#include "foos/learning/policy_agent.h"

#include <stdexcept>

namespace foos::learning {

namespace {

std::unique_ptr<Task> checked(std::unique_ptr<Task> task, const PolicyRunner& runner,
                              const PolicyAgentConfig& c) {
  if (!task) throw std::invalid_argument("PolicyAgent: no task");
  if (runner.observation_size() != task->observation_size() ||
      runner.rods() != static_cast<int>(task->controlled_roles().size()) ||
      runner.action_space() != task->action_space())
    throw std::invalid_argument("the policy takes " + std::to_string(runner.observation_size()) +
                                " observations for " + std::to_string(runner.rods()) +
                                " rods, the task " + task->name() + " gives " +
                                std::to_string(task->observation_size()) + " for " +
                                std::to_string(task->controlled_roles().size()));
  if (!c.extra.empty() && static_cast<int>(c.extra.size()) != task->layout().extra)
    throw std::invalid_argument("--extra: the task " + task->name() + " takes " +
                                std::to_string(task->layout().extra) + " extra inputs, got " +
                                std::to_string(c.extra.size()));
  return task;
}

}  // namespace

PolicyAgent::PolicyAgent(PolicyRunner runner, std::unique_ptr<Task> task,
                         const PolicyAgentConfig& config)
    : runner_(std::move(runner)),
      task_(checked(std::move(task), runner_, config)),
      config_(config),
      roles_(task_->controlled_roles()),
      history_(task_->layout()),
      episode_s_(config.episode_s > 0         ? config.episode_s
                 : task_->max_decisions() > 0 ? task_->max_decisions() * config.decision_period_s
                                              : 1e300) {
  task_->reset(config.episode_seed);
  extra_ = config.extra.empty() ? task_->extra_inputs() : config.extra;
  obs_.resize(runner_.observation_size());
}

PolicyAgent::Decision PolicyAgent::hold(bool fresh_history) {
  if (fresh_history) fresh_history_ = true;
  Decision d;
  d.commands.assign(roles_.size(), control::RodCommand{});
  return d;
}

// The first decision, the episode's time up, or the task's own end (for the rod tasks the ball
// out of play, stuck, or out of the controlled rods' reach along x).
bool PolicyAgent::episode_over(double time_s, const control::PlayerView& view,
                               const std::vector<sim2d::Event>& events) const {
  if (!episode_started_) return true;
  if (time_s - episode_start_s_ >= episode_s_ - 1e-9) return true;
  return task_->episode_over(view, events);
}

PolicyAgent::Decision PolicyAgent::decide(double time_s, const control::PlayerView& view,
                                          const std::vector<sim2d::Event>& events) {
  Decision d = hold(false);
  if (config_.reset_episodes && episode_over(time_s, view, events)) {
    // The task's episode start for the next seed; hold while the table resets.
    task_->reset(config_.episode_seed + episodes_);
    if (config_.extra.empty()) extra_ = task_->extra_inputs();
    ++episodes_;
    episode_started_ = true;
    fresh_history_ = true;
    d.reset = task_->state();
    return d;
  }
  if (fresh_history_)
    history_.restart(view);
  else
    history_.push(view);
  fresh_history_ = false;
  history_.write(obs_.data(), extra_.data());
  try {
    const Action a = runner_.act(obs_, !config_.stochastic);
    for (size_t k = 0; k < roles_.size(); ++k)
      d.commands[k] =
          rod_command_of(runner_.action_space(), a, static_cast<int>(k),
                         static_cast<int>(roles_.size()), runner_.policy().discrete_power);
    d.action = a;
  } catch (const std::invalid_argument& e) {
    d = hold(true);
    d.refused = e.what();
  }
  ++decisions_;
  return d;
}

}  // namespace foos::learning

#include "task_command.h"

#include <cstdio>
#include <iostream>
#include <memory>

#include "foos/learning/forward_pass.h"
#include "foos/learning/hyperparameters.h"
#include "foos/learning/task_factory.h"
#include "foos/sim2d/table_config.h"

namespace foos::cli {

namespace {

struct TaskOptions {
  std::string name;
  std::string action_space = "discrete";
  bool diagram = false;
  std::string config;  // a training file whose foos.pass_rewards the diagram shows
};

const char* role_name(control::Role r) {
  static const char* names[] = {"goalie", "defense", "midfield", "attack"};
  return names[static_cast<int>(r)];
}

int run_task(const TaskOptions& o) {
  if (o.diagram) {
    if (o.name != "forward_pass") {
      std::cerr << "foos task: only forward_pass has a state machine diagram\n";
      return kExitBadInput;
    }
    learning::PassRewards rewards;
    if (!o.config.empty()) {
      try {
        rewards = learning::load_hyperparameters(o.config).pass_rewards;
      } catch (const std::exception& e) {
        std::cerr << "foos task: " << e.what() << "\n";
        return kExitBadInput;
      }
    }
    std::fputs(learning::ForwardPassTask::diagram(rewards).c_str(), stdout);
    return kExitOk;
  }
  learning::Hyperparameters hp;
  hp.task = o.name;
  hp.action_space = o.action_space == "discrete" ? learning::ActionSpace::Discrete
                                                 : learning::ActionSpace::Continuous;
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  const std::unique_ptr<learning::Task> task = learning::make_task(hp, model, 0);
  const learning::ObservationLayout layout = task->layout();
  std::printf("task %s (%s actions)\n", task->name().c_str(), o.action_space.c_str());
  std::printf("observation: %d floats = %d decision steps x (ball x, y", task->observation_size(),
              learning::ObservationLayout::kHistory);
  for (const learning::ObservedRod& r : layout.rods)
    std::printf("; %s %s lateral, angle", r.opponent ? "opponent" : "own", role_name(r.role));
  std::printf(")%s, side frame, oldest first\n",
              layout.extra ? (" + " + std::to_string(layout.extra) + " task inputs").c_str() : "");
  std::printf("actions:");
  for (control::Role r : task->controlled_roles())
    std::printf(" [%s: %s]", role_name(r),
                o.action_space == "discrete"
                    ? "lateral and rotation, each -1 / hold / +1"
                    : "lateral target in [-1, 1] of the travel, rotation target in [0, 1]");
  std::printf("\nlessons: %d\nmetrics:", task->lessons());
  for (const std::string& m : task->metric_names()) std::printf(" %s", m.c_str());
  std::printf("\n");
  return kExitOk;
}

}  // namespace

Command add_task_command(CLI::App& foos) {
  auto o = std::make_shared<TaskOptions>();
  Command c;
  c.app = foos.add_subcommand("task", "what a learning task observes, does, and measures");
  c.app->add_option("name", o->name, "tick_tack, dribble or forward_pass")
      ->required()
      ->check(CLI::IsMember(learning::task_names()));
  c.app->add_option("--action-space", o->action_space, "discrete or continuous")
      ->check(CLI::IsMember({"discrete", "continuous"}));
  c.app->add_flag("--diagram", o->diagram,
                  "print the episode state machine as Graphviz DOT (forward_pass; "
                  "`| dot -Tpng -o fsm.png`)");
  c.app->add_option("--config", o->config,
                    "with --diagram: the rewards of this training file (foos.pass_rewards)");
  c.run = [o] {
    try {
      return run_task(*o);
    } catch (const std::exception& e) {
      std::cerr << "foos task: " << e.what() << "\n";
      return kExitFailed;
    }
  };
  return c;
}

}  // namespace foos::cli

// foos-agent: a trained policy (learning/policies/*.pb, `foos train`'s policy.pb) playing on
// DDS, on a simulated or a real table. Reads the table (ground truth table_state; with --ball
// vision the ball from the tracker's `foos/ball`, the rods from table_state, as foos-opponent
// does), keeps the policy task's observation history (the same PositionHistory the in-process
// tasks fill), decides every decision tick (20 ms) with PolicyRunner, and publishes rod
// commands for the task's controlled rods of its side. In lockstep it registers as a player so
// its control waits for every decision.
//
// Bad input never reaches the policy: a table state with a non-finite number is dropped (the
// rods it drives hold for that decision, so a lockstep control is never left waiting), counted
// and logged; a policy file that does not load ends the process with status 2 and the file's
// name. With --reset-episodes it also plays episodes on a simulated table: it resets the
// table (sim_control reset) to the task's own episode start for seed --episode-seed + k, and
// again when the ball leaves play, leaves the controlled rods' reach or --episode-s passed.
// Its rods hold from the reset until the simulator's Reset event for it comes back in a table
// state (sim_control and table_state are different topics: a reset sent before foos-sim's
// reader matched this agent's writer is lost, so it is sent again every 0.5 s of table time;
// `foos-sim --wait-players 1` keeps the table from starting before the agent registered).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>

#include "foos/bus/bus.h"
#include "foos/config/yaml_config.h"
#include "foos/control/players.h"
#include "foos/learning/policy_agent.h"
#include "foos/learning/policy_runner.h"
#include "foos/learning/task_factory.h"
#include "foos/service/announcer.h"
#include "foos/service/convert.h"
#include "foos/service/player_input.h"
#include "foos/service/service.h"
#include "foos/service/table_reset.h"

using namespace foos;

namespace {

struct Options {
  service::CommonOptions common;
  std::string side = "home";
  std::string policy;          // the policy file
  std::string ball = "truth";  // truth: table_state's ball; vision: foos/ball
  double ball_wait_s = 0.5;
  bool stochastic = false;  // sample the actions instead of the most likely ones
  uint64_t policy_seed = 1;
  std::string opponent = "all";  // tasks with a rule-based opponent
  int lesson = 0;
  std::vector<float> extra;  // the task's extra inputs (e.g. the dribble's target); empty:
                             // the task's own for the episode
  bool reset_episodes = false;
  uint64_t episode_seed = 1000;
  double episode_s = 0;          // 0: the task's own (tick-tack's 500 decisions of 20 ms: 10 s)
  std::string log_actions;       // CSV of every decision: tick, observation, action
  int wait_command_readers = 0;  // register only once this many command readers matched
};

struct ConfigFailure : config::ConfigError {
  using config::ConfigError::ConfigError;
};

class Agent {
 public:
  explicit Agent(const Options& o)
      : o_(o),
        side_(o.side == "home" ? 0 : 1),
        name_("foos-agent." + o.side),
        model_(service::load_model(o.common)),
        agent_(make_agent(o, model_, side_)),
        drops_(name_),
        participant_(name_, o.common.dds_profile),
        command_writer_(participant_, bus::rod_command_topic(side_)),
        control_writer_(participant_, bus::kSimControlTopic),
        ack_writer_(participant_, bus::kPlayerAckTopic),
        diagnostics_writer_(participant_, bus::kDiagnosticsTopic),
        input_(participant_, o.common, o.ball, o.ball_wait_s, mutex_,
               [this](const msg::TableState& m) { decide(m); }) {
    const double period = decision_period_s(o, model_);
    if (std::abs(period - control::kDecisionPeriod_s) > 1e-9)
      service::log(name_, "warning: decisions every " + std::to_string(period) +
                              " s, the policy was trained at " +
                              std::to_string(control::kDecisionPeriod_s) + " s");
    if (!o.log_actions.empty()) {
      actions_log_.open(o.log_actions);
      if (!actions_log_) throw std::runtime_error(o.log_actions + ": cannot write");
      actions_log_ << "tick,time_s";
      for (int i = 0; i < agent_.runner().observation_size(); ++i) actions_log_ << ",obs" << i;
      for (int i = 0; i < 2 * agent_.runner().rods(); ++i) actions_log_ << ",action" << i;
      actions_log_ << "\n";
    }
  }

  int run() {
    std::string rods;
    for (control::Role r : agent_.roles())
      rods += (rods.empty() ? "" : ", ") + sim2d::rod_id(side_ * 4 + static_cast<int>(r));
    service::log(name_, "playing " + o_.policy + " (" + agent_.runner().policy().task + ", " +
                            learning::describe_actions(agent_.runner().action_space(),
                                                       agent_.runner().policy().discrete_power) +
                            ", " + (o_.stochastic ? "stochastic" : "greedy") + ") on " + rods +
                            " from " + "the " + input_.ball_name() +
                            (o_.reset_episodes ? ", resetting episodes" : ""));
    auto last_diag = std::chrono::steady_clock::now();
    service::Announcer announcer;
    bool ready = false;  // enough readers of its commands (--wait-command-readers)
    const auto start = std::chrono::steady_clock::now();
    while (!bus::Shutdown::wait_for(std::chrono::milliseconds(5))) {
      const auto now = std::chrono::steady_clock::now();
      if (std::string stalled;
          service::command_readers_stalled(participant_.secured(), ready, command_writer_.matched(),
                                           o_.wait_command_readers, start, stalled)) {
        service::log(name_, stalled);
        return 1;
      }
      if (service::registration_due(command_writer_.matched(), o_.wait_command_readers,
                                    control_writer_.matched(), announcer, ready))
        control_writer_.write(registration());
      std::lock_guard lock(mutex_);
      if (now - last_diag > std::chrono::seconds(1)) {
        diagnostics_writer_.write(
            service::diagnostics(o_.common.table_id, name_, last_time_s_, drops_, 0));
        last_diag = now;
      }
      input_.poll(now);
    }
    msg::SimControl bye = registration();
    bye.kind(static_cast<uint8_t>(lockstep::Kind::Unregister));
    control_writer_.write(bye);
    std::lock_guard lock(mutex_);
    input_.stop();
    diagnostics_writer_.write(
        service::diagnostics(o_.common.table_id, name_, last_time_s_, drops_, 0));
    service::log(name_, "stopped after " + std::to_string(agent_.decisions()) + " decisions, " +
                            std::to_string(drops_.dropped_count()) + " dropped, " +
                            std::to_string(agent_.episodes()) + " episodes reset" +
                            (reset_.resends()
                                 ? " (" + std::to_string(reset_.resends()) + " resets sent again)"
                                 : std::string()) +
                            input_.waits_timed_out());
    return 0;
  }

 private:
  static double decision_period_s(const Options& o, const sim2d::TableModel& model) {
    return o.common.decision_ticks * o.common.tick_steps * model.step_s;
  }

  // The policy file, its task (with --opponent and --lesson) and the episode settings; a
  // policy that does not load or fit its task is a configuration error naming the file.
  static learning::PolicyAgent make_agent(const Options& o, const sim2d::TableModel& model,
                                          int side) {
    std::optional<learning::PolicyRunner> runner;
    try {
      runner.emplace(learning::PolicyRunner::load(o.policy, o.policy_seed));
    } catch (const std::exception& e) {
      // load_policy's and the runner's messages start with the path.
      throw ConfigFailure(std::string("cannot use the policy: ") + e.what());
    }
    learning::Hyperparameters hp = learning::task_settings_of(runner->policy());
    hp.opponent = o.opponent;
    hp.lesson = o.lesson;
    std::unique_ptr<learning::Task> t;
    try {
      t = learning::make_task(hp, model, side);
    } catch (const std::exception& e) {
      throw ConfigFailure(o.policy + ": task \"" + hp.task + "\": " + e.what());
    }
    if (o.lesson < 0 || o.lesson >= t->lessons())
      throw ConfigFailure("--lesson " + std::to_string(o.lesson) + ": the task " + t->name() +
                          " has lessons 0.." + std::to_string(t->lessons() - 1));
    t->set_lesson(o.lesson);
    learning::PolicyAgentConfig c;
    c.stochastic = o.stochastic;
    c.reset_episodes = o.reset_episodes;
    c.episode_seed = o.episode_seed;
    c.episode_s = o.episode_s;
    c.extra = o.extra;
    c.decision_period_s = decision_period_s(o, model);
    try {
      return learning::PolicyAgent(std::move(*runner), std::move(t), c);
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      throw ConfigFailure(what.rfind("--extra", 0) == 0 ? what : o.policy + ": " + what);
    }
  }

  // mutex_ held. Always answers the tick (hold when nothing else), so that a lockstep control
  // is never left waiting for this agent.
  void decide(const msg::TableState& m) {
    drops_.received();
    last_time_s_ = m.time_s();
    std::string what;
    const msg::BallEstimate* ball = input_.seen_ball();
    if (ball && !(std::isfinite(ball->x_m()) && std::isfinite(ball->y_m())))
      ball = nullptr;  // an estimate without a place is no ball
    control::PlayerView view = service::view_of(m, side_);
    input_.use_ball(view, ball, side_);
    if (o_.reset_episodes && reset_.pending()) {
      // Hold until the simulator says the reset is in (TableReset sends it again meanwhile).
      double t0 = 0;
      if (!reset_.arrived(m, &t0, &what)) {
        if (!what.empty()) service::log(name_, what);
        return publish(m, agent_.hold(false));
      }
      agent_.reset_arrived(t0);
    }
    const learning::PolicyAgent::Decision d =
        agent_.decide(m.time_s(), view, service::events_of(m));
    if (d.reset)
      reset_.send(service::reset_message(registration(), *d.reset, m.tick(), m.epoch()),
                  m.time_s());
    if (!d.refused.empty())
      drops_.drop("refused by the policy",
                  "tick " + std::to_string(m.tick()) + ": " + d.refused + "; holding");
    if (d.action) log_action(m, *d.action);
    publish(m, d);
  }

  void publish(const msg::TableState& answered, const learning::PolicyAgent::Decision& d) {
    msg::RodCommands out;
    out.table_id(o_.common.table_id);
    out.agent_id(name_);
    out.tick(answered.tick());
    out.epoch(answered.epoch());
    for (size_t k = 0; k < agent_.roles().size(); ++k)
      out.rods().push_back(service::encode(static_cast<int>(agent_.roles()[k]), d.commands[k]));
    command_writer_.write(out);
  }

  void log_action(const msg::TableState& m, const learning::Action& a) {
    if (!actions_log_.is_open()) return;
    char buf[32];
    actions_log_ << m.tick();
    std::snprintf(buf, sizeof buf, ",%.9g", m.time_s());
    actions_log_ << buf;
    for (float v : agent_.observation()) {
      std::snprintf(buf, sizeof buf, ",%.9g", v);
      actions_log_ << buf;
    }
    if (agent_.runner().action_space() == learning::ActionSpace::Discrete)
      for (int v : a.discrete) actions_log_ << "," << v;
    else
      for (float v : a.continuous) {
        std::snprintf(buf, sizeof buf, ",%.9g", v);
        actions_log_ << buf;
      }
    actions_log_ << "\n";
    actions_log_.flush();
  }

  msg::SimControl registration() const {
    return service::registration(o_.common.table_id, name_, lockstep::Role::Player, side_,
                                 o_.common.decision_ticks);
  }

  Options o_;
  int side_;
  std::string name_;
  sim2d::TableModel model_;
  learning::PolicyAgent agent_;  // mutex_
  std::ofstream actions_log_;
  service::DropCounter drops_;
  bus::Participant participant_;
  bus::Writer<msg::RodCommands, msg::RodCommandsPubSubType> command_writer_;
  service::SimControlWriter control_writer_;
  service::SimControlWriter ack_writer_;  // the resets' acks
  bus::Writer<msg::Diagnostics, msg::DiagnosticsPubSubType> diagnostics_writer_;
  service::TableReset reset_{ack_writer_};
  std::mutex mutex_;
  double last_time_s_ = 0;
  // Last: no callback runs before the rest exists or after it is gone.
  service::PlayerInput input_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"foos-agent: a trained policy playing on DDS"};
  Options o;
  service::add_common_options(app, o.common);
  service::add_side_option(app, o.side);
  app.add_option("--policy", o.policy, "policy file (foos train's policy.pb, learning/policies/)")
      ->required();
  service::add_ball_options(app, o.ball, o.ball_wait_s);
  service::add_wait_command_readers_option(app, o.wait_command_readers);
  app.add_flag("--stochastic", o.stochastic, "sample the actions (default: the most likely)");
  app.add_option("--policy-seed", o.policy_seed, "seed of the sampled actions")
      ->capture_default_str();
  app.add_option("--opponent", o.opponent,
                 "the forward pass's opponent: all (paper 001's four) or a player spec "
                 "(tracking:max_speed_mps=1.5; foos-opponent --help lists them)")
      ->capture_default_str();
  app.add_option("--lesson", o.lesson, "the task's lesson")->capture_default_str();
  app.add_option("--extra", o.extra,
                 "the task's extra inputs (e.g. the dribble's target), comma separated; "
                 "default: the task's own for each episode")
      ->delimiter(',');
  app.add_flag("--reset-episodes", o.reset_episodes,
               "simulated table: reset it to the task's episode start (sim_control) at the start "
               "and whenever an episode ends");
  app.add_option("--episode-seed", o.episode_seed,
                 "with --reset-episodes: episode k starts as the task's reset(seed + k)")
      ->capture_default_str();
  app.add_option("--episode-s", o.episode_s,
                 "with --reset-episodes: table time per episode (0: the task's own, its "
                 "decisions per episode times the decision period)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--log-actions", o.log_actions,
                 "CSV of every decision: tick, time, the observation and the action");
  return service::run_service("foos-agent", argc, argv, app, [&] { return Agent(o).run(); });
}

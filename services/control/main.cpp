// foos-control: one per side. Binds lockstep::SideControl (the side's SideController, which
// enforces travel and speed limits and holds a rod whose commands stop, and the roster of the
// side's players) to its topics: one control step per rod_feedback tick, answered once the
// side's registered players have sent their commands for it, so no command is ever missed.
#include <mutex>
#include <optional>
#include <vector>

#include "foos/bus/bus.h"
#include "foos/config/yaml_config.h"
#include "foos/control/controller_config.h"
#include "foos/lockstep/side_control.h"
#include "foos/service/convert.h"
#include "foos/service/service.h"
#include "foos/service/validate.h"

using namespace foos;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  service::CommonOptions common;
  std::string side = "home";
  std::string control_file;  // a YAML file with a `control:` map (control::load_controller_config)
  double player_timeout_s = 1.0;
};

class ControlService {
 public:
  explicit ControlService(const Options& o)
      : o_(o),
        side_(o.side == "home" ? 0 : 1),
        name_("foos-control." + o.side),
        model_(service::load_model(o.common)),
        control_(control::SideController(model_, side_, load_config(o.control_file)),
                 o.player_timeout_s),
        participant_(name_, o.common.dds_profile),
        motor_writer_(participant_, bus::motor_command_topic(side_)),
        control_writer_(participant_, bus::kSimControlTopic),
        diagnostics_writer_(participant_, bus::kDiagnosticsTopic),
        drops_(name_) {
    // Everything happens on the readers' threads, under mutex_: a tick is answered the moment
    // its last input (feedback, players' commands) arrives, without a hand-off to a loop.
    // Each reader takes only its table's valid samples (service::validate, in the bus guard).
    const std::string& table = o_.common.table_id;
    feedback_reader_.emplace(
        participant_, bus::kRodFeedbackTopic,
        [this](msg::RodFeedback&& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          control_.on_feedback(m.tick(), service::feedback_of(m), Clock::now(), m.epoch());
          answer();
        },
        false, service::checked<msg::RodFeedback>(table));
    command_reader_.emplace(
        participant_, bus::rod_command_topic(side_),
        [this](msg::RodCommands&& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          on_commands(m);
          answer();
        },
        false, service::checked<msg::RodCommands>(table));
    roster_reader_.emplace(
        participant_, bus::kSimControlTopic,
        [this](msg::SimControl&& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          const auto kind = lockstep::kind_of(m.kind());
          if (!kind || lockstep::role_of(m.role()) != lockstep::Role::Player || m.side() != side_)
            return;
          control_.on_player(m.agent_id(), *kind, m.period_ticks());
          answer();
        },
        false, service::checked<msg::SimControl>(table));
  }

  int run() {
    register_with_sim();
    auto last_diag = Clock::now();
    uint64_t answered_at_diag = 0;
    // This loop only keeps time: registration, diagnostics, and giving up on silent players.
    while (!bus::Shutdown::wait_for(std::chrono::milliseconds(5))) {
      bool due = false;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        for (const std::string& id : control_.give_up(Clock::now()))
          service::log(name_, "player " + id + " did not answer tick " +
                                  std::to_string(control_.pending_tick()) +
                                  ": no longer waiting for it");
        answer();
        if (const double since = std::chrono::duration<double>(Clock::now() - last_diag).count();
            since > 1.0) {
          publish_diagnostics(last_time_s_, (published_ - answered_at_diag) / since);
          last_diag = Clock::now();
          answered_at_diag = published_;
          due = true;
        }
      }
      if (due) register_with_sim();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopped_ = true;  // the readers live on until destruction: no motor command after the count
      publish_diagnostics(0, 0);
    }
    msg::SimControl bye = registration();
    bye.kind(static_cast<uint8_t>(lockstep::Kind::Unregister));
    control_writer_.write(bye);
    std::lock_guard<std::mutex> lock(mutex_);
    service::log(name_, "stopped; published " + std::to_string(published_) +
                            " motor commands, dropped " + std::to_string(drops_.dropped_count()) +
                            " commands");
    return 0;
  }

 private:
  static control::ControllerConfig load_config(const std::string& file) {
    if (file.empty()) return {};
    const config::Node root = config::Node::load_file(file);
    control::ControllerConfig c = control::load_controller_config(root.child("control"));
    root.finish();
    return c;
  }

  msg::SimControl registration() const {
    return service::registration(o_.common.table_id, name_, lockstep::Role::Control, side_, 1);
  }
  // Never with mutex_ held: Fast DDS delivers the sample at once to this process's own roster
  // reader, under that reader's lock, while its receive thread may hold the same reader lock
  // and wait for mutex_ in the roster callback (a deadlock seen in a match: both controls
  // stopped answering).
  void register_with_sim() { control_writer_.write(registration()); }

  void on_commands(const msg::RodCommands& m) {
    drops_.received();
    std::vector<lockstep::SideControl::RoleCommand> commands;
    for (const msg::RodCommand& rc : m.rods()) {
      service::DecodedRodCommand d = service::decode(rc);
      if (!d.error.empty()) {
        drops_.drop(service::kBadCommand, "rod_command from " + m.agent_id() + ": " + d.error);
        continue;
      }
      commands.push_back({static_cast<control::Role>(d.role), std::move(d.command)});
    }
    control_.on_commands(m.agent_id(), m.tick(), commands, m.epoch());
  }

  // Publishes the pending tick's motor commands once no player owes one (mutex_ held).
  void answer() {
    const std::optional<lockstep::SideControl::Answer> a = control_.try_answer();
    if (!a) return;
    for (const std::string& reason : a->refusals) drops_.drop("refused by the control", reason);
    last_time_s_ = a->time_s;
    if (stopped_) return;
    motor_writer_.write(
        service::motor_msg(o_.common.table_id, side_, a->tick, a->epoch, a->motors));
    ++published_;
  }

  void publish_diagnostics(double t, double rate_hz) {
    diagnostics_writer_.write(service::diagnostics(o_.common.table_id, name_, t, drops_, rate_hz,
                                                   control_.controller().watchdog_trips()));
  }

  Options o_;
  int side_;
  std::string name_;
  sim2d::TableModel model_;
  lockstep::SideControl control_;  // mutex_
  uint64_t published_ = 0;
  bool stopped_ = false;
  bus::Participant participant_;
  bus::Writer<msg::MotorCommand, msg::MotorCommandPubSubType> motor_writer_;
  bus::Writer<msg::SimControl, msg::SimControlPubSubType> control_writer_;
  bus::Writer<msg::Diagnostics, msg::DiagnosticsPubSubType> diagnostics_writer_;
  service::DropCounter drops_;
  // Guards control_ and the counts.
  std::mutex mutex_;
  double last_time_s_ = 0;
  // Last, so that no callback runs before the rest exists or after it is gone.
  std::optional<bus::Reader<msg::RodFeedback, msg::RodFeedbackPubSubType>> feedback_reader_;
  std::optional<bus::Reader<msg::RodCommands, msg::RodCommandsPubSubType>> command_reader_;
  std::optional<bus::Reader<msg::SimControl, msg::SimControlPubSubType>> roster_reader_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"foos-control: one side's rod control on DDS"};
  Options o;
  service::add_common_options(app, o.common);
  service::add_side_option(app, o.side);
  app.add_option("--control", o.control_file,
                 "YAML file with a control: map (PID gains, limits, watchdog)");
  app.add_option("--player-timeout-s", o.player_timeout_s, "wall time a lockstep player may take")
      ->check(CLI::PositiveNumber);
  return service::run_service("foos-control", argc, argv, app,
                              [&] { return ControlService(o).run(); });
}

// foos-control: one per side. Turns the side's rod commands (side frame) into motor commands
// with the control library, which enforces travel and speed limits and holds a rod whose
// commands stop (watchdog). Runs one control step per rod_feedback tick; in lockstep it waits
// for its side's registered players on their decision ticks, so no command is ever missed.
#include <array>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>

#include "foos/bus/bus.h"
#include "foos/config/yaml_config.h"
#include "foos/control/controller_config.h"
#include "foos/control/players.h"
#include "foos/control/rod_controller.h"
#include "foos/service/convert.h"
#include "foos/service/service.h"
#include "foos/sim2d/frames.h"

using namespace foos;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  service::CommonOptions common;
  std::string side = "home";
  std::string control_file;  // a YAML file with a `control:` map (control::load_controller_config)
  double player_timeout_s = 1.0;
};

class SideControl {
 public:
  explicit SideControl(const Options& o)
      : o_(o),
        side_(o.side == "home" ? 0 : 1),
        name_("foos-control." + o.side),
        model_(service::load_model(o.common)),
        participant_(name_, o.common.dds_profile),
        motor_writer_(participant_, bus::kMotorCommandTopic),
        control_writer_(participant_, bus::kSimControlTopic),
        diagnostics_writer_(participant_, bus::kDiagnosticsTopic),
        drops_(name_) {
    control::ControllerConfig base;
    if (!o.control_file.empty()) {
      const config::Node root = config::Node::load_file(o.control_file);
      base = control::load_controller_config(root.child("control"));
      root.finish();
    }
    for (int role = 0; role < 4; ++role) {
      control::ControllerConfig c = base;
      c.limits.travel_m =
          model_.rods[sim2d::rod_of(side_, static_cast<sim2d::Role>(role))].travel_m;
      controllers_.emplace_back(c);
    }
    // Everything happens on the readers' threads, under mutex_: a tick is answered the moment
    // its last input (feedback, players' commands) arrives, without a hand-off to a loop.
    feedback_reader_.emplace(participant_, bus::kRodFeedbackTopic, [this](msg::RodFeedback&& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      on_feedback(std::move(m));
    });
    command_reader_.emplace(participant_, bus::rod_command_topic(side_),
                            [this](msg::RodCommands&& m) {
                              std::lock_guard<std::mutex> lock(mutex_);
                              on_commands(m);
                              try_answer();
                            });
    roster_reader_.emplace(participant_, bus::kSimControlTopic, [this](msg::SimControl&& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      on_roster(m);
      try_answer();
    });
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
        give_up_on_silent_players();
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
    bye.kind(1);
    control_writer_.write(bye);
    std::lock_guard<std::mutex> lock(mutex_);
    service::log(name_, "stopped; published " + std::to_string(published_) +
                            " motor commands, dropped " + std::to_string(drops_.dropped_count()) +
                            " commands");
    return 0;
  }

 private:
  msg::SimControl registration() const {
    return service::registration(o_.common.table_id, name_, service::kControlAgent, side_, 1);
  }
  // Never with mutex_ held: Fast DDS delivers the sample at once to this process's own roster
  // reader, under that reader's lock, while its receive thread may hold the same reader lock
  // and wait for mutex_ in on_roster (a deadlock seen in a match: both controls stopped
  // answering).
  void register_with_sim() { control_writer_.write(registration()); }

  void give_up_on_silent_players() {
    if (!pending_feedback_ ||
        Clock::now() - pending_since_ <= std::chrono::duration<double>(o_.player_timeout_s))
      return;
    for (auto& [id, p] : players_)
      if (owes(p, pending_feedback_->tick())) {
        p.lost = true;
        service::log(name_, "player " + id + " did not answer tick " +
                                std::to_string(pending_feedback_->tick()) +
                                ": no longer waiting for it");
      }
    try_answer();
  }

  void on_roster(const msg::SimControl& m) {
    if (m.table_id() != o_.common.table_id || m.role() != service::kPlayerAgent ||
        m.side() != side_)
      return;
    if (m.kind() == 1)
      players_.erase(m.agent_id());
    else
      players_.try_emplace(m.agent_id(), Player{std::max<uint32_t>(1, m.period_ticks())});
  }

  struct Player {
    uint32_t period_ticks;
    uint64_t answered_tick = UINT64_MAX;
    bool lost = false;
  };
  // Lockstep: a registered player answers its decision ticks.
  static bool owes(const Player& p, uint64_t tick) {
    return !p.lost && tick % p.period_ticks == 0 &&
           (p.answered_tick == UINT64_MAX || p.answered_tick < tick);
  }

  void on_feedback(msg::RodFeedback&& fb) {
    if (fb.table_id() != o_.common.table_id)
      return drops_.drop("rod_feedback for table '" + fb.table_id() + "', not served here");
    // A newer tick while one is pending: the simulator went on without us; answer the newest.
    pending_feedback_ = std::move(fb);
    pending_since_ = Clock::now();
    try_answer();
  }

  // Answers the pending tick once every player that owes a command for it has sent it.
  void try_answer() {
    if (!pending_feedback_) return;
    for (const auto& [id, p] : players_)
      if (owes(p, pending_feedback_->tick())) return;
    const msg::RodFeedback fb = std::move(*pending_feedback_);
    pending_feedback_.reset();
    take_commands(fb.time_s());
    publish_motor(fb);
    last_time_s_ = fb.time_s();
  }

  void on_commands(const msg::RodCommands& m) {
    drops_.received();
    if (m.table_id() != o_.common.table_id)
      return drops_.drop("rod_command for table '" + m.table_id() + "', not served here");
    auto it = players_.find(m.agent_id());
    if (it != players_.end()) it->second.answered_tick = m.tick(), it->second.lost = false;
    for (const msg::RodCommand& rc : m.rods()) {
      service::DecodedRodCommand d = service::decode(rc);
      if (!d.error.empty()) {
        drops_.drop("rod_command from " + m.agent_id() + ": " + d.error);
        continue;
      }
      pending_[d.role] = control::command_to_table_frame(side_, d.command);
    }
  }

  void take_commands(double now_s) {
    for (auto& [role, c] : pending_) {
      const control::CommandResult r = controllers_[role].set_command(c, now_s);
      if (!r.ok) drops_.drop("rod " + std::to_string(role) + ": " + r.reason);
    }
    pending_.clear();
  }

  void publish_motor(const msg::RodFeedback& fb) {
    if (stopped_) return;
    msg::MotorCommand out;
    out.table_id(o_.common.table_id);
    out.side(static_cast<uint8_t>(side_));
    out.tick(fb.tick());
    for (int role = 0; role < 4; ++role) {
      const int rod = sim2d::rod_of(side_, static_cast<sim2d::Role>(role));
      const control::RodOutput y =
          controllers_[role].update({fb.time_s(), fb.lateral_m()[rod], fb.angle_rad()[rod]});
      auto axis = [](const control::AxisOutput& a) {
        msg::AxisDrive d;
        d.hold(a.hold);
        d.u(static_cast<float>(a.hold ? 0.0 : a.u));
        return d;
      };
      out.rods()[role].lateral(axis(y.lateral));
      out.rods()[role].rotary(axis(y.rotary));
    }
    motor_writer_.write(out);
    ++published_;
  }

  void publish_diagnostics(double t, double rate_hz) {
    uint64_t trips = 0;
    for (const auto& c : controllers_) trips += c.watchdog_trips();
    diagnostics_writer_.write(
        service::diagnostics(o_.common.table_id, name_, t, drops_, rate_hz, trips));
  }

  Options o_;
  int side_;
  std::string name_;
  sim2d::TableModel model_;
  std::vector<control::RodController> controllers_;
  std::map<int, control::RodCommand> pending_;
  std::map<std::string, Player> players_;
  uint64_t published_ = 0;
  bool stopped_ = false;
  bus::Participant participant_;
  bus::Writer<msg::MotorCommand, msg::MotorCommandPubSubType> motor_writer_;
  bus::Writer<msg::SimControl, msg::SimControlPubSubType> control_writer_;
  bus::Writer<msg::Diagnostics, msg::DiagnosticsPubSubType> diagnostics_writer_;
  service::DropCounter drops_;
  // Guards everything below and the controllers.
  std::mutex mutex_;
  std::optional<msg::RodFeedback> pending_feedback_;  // a tick not yet answered
  Clock::time_point pending_since_;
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
                              [&] { return SideControl(o).run(); });
}

// foos-opponent: a rule-based player on DDS. Reads the table (ground truth table_state; with
// --ball vision, the ball from the tracker's `foos/ball` instead, as a real table's agents do,
// and only the rods from table_state), decides at 50 Hz in its side frame, publishes rod
// commands. In lockstep it registers so its control waits for every decision; with --ball
// vision it also waits (up to --ball-wait-s) for the estimate of the same tick.
#include <memory>
#include <mutex>

#include "foos/bus/bus.h"
#include "foos/config/yaml_config.h"
#include "foos/control/players_classic.h"
#include "foos/control/policy_paper.h"
#include "foos/learning/policy_player.h"
#include "foos/service/announcer.h"
#include "foos/service/convert.h"
#include "foos/service/heartbeat.h"
#include "foos/service/player_input.h"
#include "foos/service/service.h"

using namespace foos;

namespace {

struct Options {
  service::CommonOptions common;
  std::string side = "away";
  std::string player = "classic";  // a player spec (control::PlayerRegistry)
  std::string skill = "strong";    // classic, unless the spec says skill=
  std::string rod = "midfield";    // one-rod policies, unless the spec says rod=
  uint64_t player_seed = 1;
  std::string ball = "truth";  // truth: table_state's ball; vision: foos/ball
  // Lockstep: wall time to wait for the tick's ball estimate. Generous: on a loaded machine the
  // vision took over 50 ms now and then; only a dead vision service makes it expire.
  double ball_wait_s = 0.5;
  int wait_command_readers = 0;  // register only once this many command readers matched
};

// A bad player spec is a configuration error (exit status 2), named with the option.
struct ConfigFailure : config::ConfigError {
  using config::ConfigError::ConfigError;
};

std::unique_ptr<control::Player> make_player(const Options& o, const sim2d::TableModel& model,
                                             int side) {
  const int role = sim2d::rod_index("home." + o.rod);
  if (role < 0)
    throw ConfigFailure("--rod '" + o.rod + "' is not goalie, defense, midfield or attack");
  std::string spec = o.player;
  if (spec == "classic") spec += ":skill=" + o.skill;  // --skill: the spec's default
  try {
    return learning::player_registry().make(spec, {&model, side, static_cast<sim2d::Role>(role)});
  } catch (const std::invalid_argument& e) {
    throw ConfigFailure(std::string("--player: ") + e.what());
  }
}

class Opponent {
 public:
  explicit Opponent(const Options& o)
      : o_(o),
        side_(o.side == "home" ? 0 : 1),
        name_("foos-opponent." + o.side),
        model_(service::load_model(o.common)),
        player_(make_player(o, model_, side_)),
        participant_(name_, o.common.dds_profile),
        command_writer_(participant_, bus::rod_command_topic(side_)),
        control_writer_(participant_, bus::kSimControlTopic),
        input_(participant_, o.common, o.ball, o.ball_wait_s, mutex_,
               [this](const msg::TableState& m) { decide(m); }) {
    player_->reset(o.player_seed);
  }

  int run() {
    service::log(
        name_, "playing " + player_->name() + " for " + o_.side + " on the " + input_.ball_name());
    // Announces every 2 s for late controls; a state left waiting for its ball estimate is
    // decided on the latest one after ball_wait_s.
    service::Announcer announcer;  // also at once when a sim_control reader matches
    bool ready = false;            // enough readers of its commands (--wait-command-readers)
    const auto start = std::chrono::steady_clock::now();
    while (!bus::Shutdown::wait_for(std::chrono::milliseconds(5))) {
      if (std::string stalled;
          service::command_readers_stalled(participant_.secured(), ready, command_writer_.matched(),
                                           o_.wait_command_readers, start, stalled)) {
        service::log(name_, stalled);
        return 1;
      }
      if (service::registration_due(command_writer_.matched(), o_.wait_command_readers,
                                    control_writer_.matched(), announcer, ready))
        announce();
      std::lock_guard lock(mutex_);
      input_.poll(std::chrono::steady_clock::now());
      heartbeat_.beat(last_time_s_, drops_);
    }
    heartbeat_.beat(last_time_s_, drops_, 0, /*now=*/true);
    msg::SimControl bye = registration();
    bye.kind(static_cast<uint8_t>(lockstep::Kind::Unregister));
    control_writer_.write(bye);
    std::lock_guard lock(mutex_);
    input_.stop();  // the reader lives on until destruction: nothing more is published
    service::log(name_, "stopped after " + std::to_string(decisions_) + " decisions" +
                            input_.waits_timed_out());
    return 0;
  }

 private:
  // mutex_ held.
  void decide(const msg::TableState& m) {
    drops_.received();
    last_time_s_ = m.time_s();
    control::PlayerView view = service::view_of(m, side_);
    input_.use_ball(view, input_.seen_ball(), side_);
    const auto commands = player_->decide(view);
    msg::RodCommands out;
    out.table_id(o_.common.table_id);
    out.agent_id(name_);
    out.tick(m.tick());
    out.epoch(m.epoch());
    for (int role = 0; role < sim2d::kRodsPerSide; ++role)
      out.rods().push_back(service::encode(role, commands[role]));
    command_writer_.write(out);
    ++decisions_;
  }

  msg::SimControl registration() const {
    return service::registration(o_.common.table_id, name_, lockstep::Role::Player, side_,
                                 o_.common.decision_ticks);
  }
  void announce() { control_writer_.write(registration()); }

  Options o_;
  int side_;
  std::string name_;
  sim2d::TableModel model_;
  std::unique_ptr<control::Player> player_;
  bus::Participant participant_;
  bus::Writer<msg::RodCommands, msg::RodCommandsPubSubType> command_writer_;
  bus::Writer<msg::SimControl, msg::SimControlPubSubType> control_writer_;
  service::DropCounter drops_{name_};
  service::DiagnosticsHeartbeat heartbeat_{participant_, o_.common.table_id, name_};
  double last_time_s_ = 0;  // mutex_
  std::mutex mutex_;
  uint64_t decisions_ = 0;
  // Last: no callback runs before the rest exists or after it is gone.
  service::PlayerInput input_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"foos-opponent: a rule-based player on DDS"};
  Options o;
  service::add_common_options(app, o.common);
  service::add_side_option(app, o.side);
  app.add_option("--player", o.player,
                 "a player: NAME or NAME:key=value,... (e.g. tracking:max_speed_mps=1.5), one "
                 "of\n" +
                     learning::player_registry().help())
      ->capture_default_str();
  app.add_option("--skill", o.skill, "classic player's skill: strong or weak (or classic:skill=)")
      ->check(CLI::IsMember({"strong", "weak"}))
      ->capture_default_str();
  app.add_option("--rod", o.rod, "the rod a one-rod policy drives (or its spec's rod=)")
      ->check(CLI::IsMember({"goalie", "defense", "midfield", "attack"}))
      ->capture_default_str();
  app.add_option("--player-seed", o.player_seed, "seed of the player's own randomness")
      ->capture_default_str();
  service::add_ball_options(app, o.ball, o.ball_wait_s);
  service::add_wait_command_readers_option(app, o.wait_command_readers);
  return service::run_service("foos-opponent", argc, argv, app, [&] { return Opponent(o).run(); });
}

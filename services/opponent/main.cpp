// foos-opponent: a rule-based player on DDS. Reads the table (ground truth table_state, or the
// ball estimate of `foos/ball` with --ball-topic, as a real table's agents do), decides at 50 Hz
// in its side frame, publishes rod commands. In lockstep it registers so its control waits for
// every decision.
#include <memory>
#include <mutex>

#include "foos/bus/bus.h"
#include "foos/control/players_classic.h"
#include "foos/control/policy_paper.h"
#include "foos/service/convert.h"
#include "foos/service/service.h"

using namespace foos;

namespace {

struct Options {
  service::CommonOptions common;
  std::string side = "away";
  std::string player = "classic";  // classic, or a paper policy on one rod
  std::string skill = "strong";    // classic: strong | weak
  std::string rod = "midfield";    // paper policies: the rod they drive
  uint64_t player_seed = 1;
};

std::unique_ptr<control::Player> make_player(const Options& o, const sim2d::TableModel& model,
                                             int side) {
  const control::PlayerGeometry g = control::player_geometry(model, side);
  if (o.player == "classic")
    return std::make_unique<control::ClassicPlayer>(g, control::classic_skill(o.skill));
  const int role = sim2d::rod_index("home." + o.rod);
  if (role < 0)
    throw std::invalid_argument("--rod '" + o.rod + "' is not goalie, defense, midfield or attack");
  return control::make_paper_opponent(control::parse_paper_policy(o.player), g,
                                      static_cast<sim2d::Role>(role));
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
        // Decides on the reader's own thread: one thread hand-off less on lockstep's critical path.
        state_reader_(participant_, bus::kTableStateTopic,
                      [this](msg::TableState&& m) { on_state(m); }) {
    player_->reset(o.player_seed);
  }

  int run() {
    service::log(name_, "playing " + player_->name() + " for " + o_.side);
    while (!bus::Shutdown::wait_for(std::chrono::seconds(2))) announce();  // for late controls
    msg::SimControl bye = registration();
    bye.kind(1);
    control_writer_.write(bye);
    std::lock_guard lock(mutex_);
    stopped_ = true;  // the reader lives on until destruction: nothing more is published
    service::log(name_, "stopped after " + std::to_string(decisions_) + " decisions");
    return 0;
  }

 private:
  void on_state(const msg::TableState& m) {
    if (m.table_id() != o_.common.table_id) return;  // another table's
    if (m.tick() % o_.common.decision_ticks != 0) return;
    std::lock_guard lock(mutex_);
    if (stopped_) return;
    const sim2d::TableState state = service::from_msg(model_, m);
    const auto commands = player_->decide(control::view_of(model_, state, side_));
    msg::RodCommands out;
    out.table_id(o_.common.table_id);
    out.agent_id(name_);
    out.tick(m.tick());
    for (int role = 0; role < sim2d::kRodsPerSide; ++role)
      out.rods().push_back(service::encode(role, commands[role]));
    command_writer_.write(out);
    ++decisions_;
  }

  msg::SimControl registration() const {
    return service::registration(o_.common.table_id, name_, service::kPlayerAgent, side_,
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
  std::mutex mutex_;
  uint64_t decisions_ = 0;
  bool stopped_ = false;
  bus::Reader<msg::TableState, msg::TableStatePubSubType> state_reader_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"foos-opponent: a rule-based player on DDS"};
  Options o;
  service::add_common_options(app, o.common);
  app.add_option("--side", o.side, "home or away")
      ->check(CLI::IsMember({"home", "away"}))
      ->required();
  app.add_option("--player", o.player, "classic, oscillating, tracking, biased_random or deceptive")
      ->check(CLI::IsMember({"classic", "oscillating", "tracking", "biased_random", "deceptive"}))
      ->capture_default_str();
  app.add_option("--skill", o.skill, "classic player's skill: strong or weak")
      ->check(CLI::IsMember({"strong", "weak"}))
      ->capture_default_str();
  app.add_option("--rod", o.rod, "the rod a paper policy drives")
      ->check(CLI::IsMember({"goalie", "defense", "midfield", "attack"}))
      ->capture_default_str();
  app.add_option("--player-seed", o.player_seed, "seed of the player's own randomness")
      ->capture_default_str();
  return service::run_service("foos-opponent", argc, argv, app, [&] { return Opponent(o).run(); });
}

// foos-opponent: a rule-based player on DDS. Reads the table (ground truth table_state; with
// --ball vision, the ball from the tracker's `foos/ball` instead, as a real table's agents do,
// and only the rods from table_state), decides at 50 Hz in its side frame, publishes rod
// commands. In lockstep it registers so its control waits for every decision; with --ball
// vision it also waits (up to --ball-wait-s) for the estimate of the same tick.
#include <memory>
#include <mutex>
#include <optional>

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
  std::string ball = "truth";  // truth: table_state's ball; vision: foos/ball
  // Lockstep: wall time to wait for the tick's ball estimate. Generous: on a loaded machine the
  // vision took over 50 ms now and then; only a dead vision service makes it expire.
  double ball_wait_s = 0.5;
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
    if (o.ball == "vision")
      ball_reader_.emplace(participant_, bus::kBallTopic,
                           [this](msg::BallEstimate&& m) { on_ball(m); });
  }

  int run() {
    service::log(name_, "playing " + player_->name() + " for " + o_.side + " on the " +
                            (o_.ball == "vision" ? "vision's ball estimate" : "true ball"));
    // Announces every 2 s for late controls; a state left waiting for its ball estimate is
    // decided on the latest one after ball_wait_s.
    // Also at once when a sim_control reader matches: a registration written before the
    // control's reader matched is lost (volatile topic).
    auto last_announce = std::chrono::steady_clock::now();
    int announced_to = control_writer_.matched();
    while (!bus::Shutdown::wait_for(std::chrono::milliseconds(5))) {
      if (std::chrono::steady_clock::now() - last_announce > std::chrono::seconds(2) ||
          control_writer_.matched() != announced_to) {
        announced_to = control_writer_.matched();
        announce();
        last_announce = std::chrono::steady_clock::now();
      }
      std::lock_guard lock(mutex_);
      if (waiting_ && std::chrono::steady_clock::now() - waiting_since_ >
                          std::chrono::duration<double>(o_.ball_wait_s)) {
        ++ball_waits_timed_out_;
        decide(*waiting_);
      }
    }
    msg::SimControl bye = registration();
    bye.kind(1);
    control_writer_.write(bye);
    std::lock_guard lock(mutex_);
    stopped_ = true;  // the reader lives on until destruction: nothing more is published
    service::log(name_, "stopped after " + std::to_string(decisions_) + " decisions" +
                            (o_.ball == "vision" ? ", " + std::to_string(ball_waits_timed_out_) +
                                                       " without their tick's ball estimate"
                                                 : std::string()));
    return 0;
  }

 private:
  void on_state(const msg::TableState& m) {
    if (m.table_id() != o_.common.table_id) return;  // another table's
    if (m.tick() % o_.common.decision_ticks != 0) return;
    std::lock_guard lock(mutex_);
    if (stopped_) return;
    if (o_.ball == "vision" && !(ball_ && ball_->tick() == m.tick())) {
      // The tracker's estimate of this tick is still on its way (or there is none: a real
      // camera's have tick 0, and then the latest is used at once).
      if (!ball_ || ball_->tick() != 0) {
        waiting_ = m;
        waiting_since_ = std::chrono::steady_clock::now();
        return;
      }
    }
    decide(m);
  }

  void on_ball(const msg::BallEstimate& b) {
    if (b.table_id() != o_.common.table_id) return;
    std::lock_guard lock(mutex_);
    if (stopped_) return;
    ball_ = b;
    if (waiting_ && waiting_->tick() == b.tick()) decide(*waiting_);
  }

  // mutex_ held.
  void decide(const msg::TableState& m) {
    waiting_.reset();
    sim2d::TableState state = service::from_msg(model_, m);
    if (o_.ball == "vision") {
      // Only the ball changes: the players' code is the same on truth and on vision.
      if (ball_ && !ball_->lost()) {
        state.ball.x_m = ball_->x_m();
        state.ball.y_m = ball_->y_m();
        state.ball.vx_mps = ball_->vx_mps();
        state.ball.vy_mps = ball_->vy_mps();
        state.ball.in_play = true;
        state.ball.pinned_by = -1;  // a camera does not tell who holds it
      } else {
        state.ball.in_play = false;  // not seen: as if there were no ball
      }
    }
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
  std::optional<msg::BallEstimate> ball_;   // the latest estimate
  std::optional<msg::TableState> waiting_;  // a decision tick waiting for its estimate
  std::chrono::steady_clock::time_point waiting_since_;
  uint64_t ball_waits_timed_out_ = 0;
  bus::Reader<msg::TableState, msg::TableStatePubSubType> state_reader_;
  std::optional<bus::Reader<msg::BallEstimate, msg::BallEstimatePubSubType>> ball_reader_;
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
  app.add_option("--ball", o.ball, "truth (table_state) or vision (the tracker's foos/ball)")
      ->check(CLI::IsMember({"truth", "vision"}))
      ->capture_default_str();
  app.add_option("--ball-wait-s", o.ball_wait_s,
                 "with --ball vision, how long a decision waits for its tick's estimate")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  return service::run_service("foos-opponent", argc, argv, app, [&] { return Opponent(o).run(); });
}

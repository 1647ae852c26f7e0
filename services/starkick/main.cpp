// foos-starkick: Star-Kick's lock and slide-kick learners (paper 000, docs/starkick.md) playing
// on DDS against foos-sim and foos-control, as `foos starkick` plays them in-process. Each trial
// it sets the table up itself (a sim_control reset with the state, as foos-agent's
// --reset-episodes does): every rod raised except home.attack, waiting in the ball's lane at the
// lock learner's a_w, and away.goalie upright in the lane; the ball passed from the midfield at a
// speed drawn from the pass distribution. It reads the ball (table_state's true ball, or with
// --ball vision the tracker's foos/ball) and the rod (table_state's encoder positions), turns the
// figure down with a rotary primitive when the ball model's prediction reaches x_w, classifies
// the ball's track (too fast, untouched, locked), and after a lock plays the slide-kick learner's
// primitives (control::Mode::Primitives on rod_command). Both learners update after every
// trial; a CSV row per trial is appended to --csv and the learned state is saved (protobuf,
// atomically) to --state, from which the next session continues.
//
// In lockstep it registers as a player of the home side, so its control waits for each of its
// decisions; it answers every decision tick (an empty rod_command when nothing changes). Bad
// input (a table_state with a non-finite number, a lost or non-finite ball estimate) is dropped,
// counted and logged; after a reset it holds until the simulator's Reset event for it comes
// back, sending it again every 0.5 s of table time (service::TableReset, as foos-agent does). After
// --trials trials it ends by itself (status 0); SIGINT ends it cleanly between ticks.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>

#include "foos/bus/bus.h"
#include "foos/config/yaml_config.h"
#include "foos/service/announcer.h"
#include "foos/service/convert.h"
#include "foos/service/service.h"
#include "foos/service/table_reset.h"
#include "foos/service/validate.h"
#include "foos/starkick/files.h"
#include "foos/starkick/session.h"

using namespace foos;
using namespace foos::starkick;

namespace {

constexpr int kSide = 0;  // home: its side frame is the table frame
constexpr int kRod = 3;   // home.attack (RigConfig's rod, the session's)

struct Options {
  service::CommonOptions common;
  std::string ball = "truth";
  int trials = 20;  // 0: until stopped
  std::string state_file;
  std::string demo_file = FOOS_DEFAULT_DEMO;
  std::string csv_file;
  uint64_t pass_seed = 1;
  bool learn = true;
};

struct ConfigFailure : config::ConfigError {
  using config::ConfigError::ConfigError;
};

class StarKick {
 public:
  explicit StarKick(const Options& o)
      : o_(o),
        name_("foos-starkick"),
        demo_(load_demo(o.demo_file)),
        resume_(load_state(o.state_file)),
        session_(experiment(o), service::load_model(o.common), demo_,
                 {o.trials, o.common.seed, o.pass_seed, o.state_file}, resume_),
        drops_(name_),
        participant_(name_, o.common.dds_profile),
        command_writer_(participant_, bus::rod_command_topic(kSide)),
        control_writer_(participant_, bus::kSimControlTopic),
        ack_writer_(participant_, bus::kPlayerAckTopic),
        diagnostics_writer_(participant_, bus::kDiagnosticsTopic),
        // Only this table's valid samples (service::validate, in the bus guard).
        state_reader_(
            participant_, bus::kTableStateTopic, [this](msg::TableState&& m) { on_state(m); },
            false, service::checked<msg::TableState>(o.common.table_id)) {
    if (resume_ && resume_->demonstration_description != demo_.description)
      service::log(name_, "warning: " + o.state_file + " was learned from another demonstration");
    for (const std::string& f : {o.csv_file, o.state_file})
      if (const auto dir = std::filesystem::path(f).parent_path(); !f.empty() && !dir.empty())
        std::filesystem::create_directories(dir);
    if (!o.csv_file.empty()) {
      const bool fresh =
          !std::filesystem::exists(o.csv_file) || std::filesystem::file_size(o.csv_file) == 0;
      csv_.open(o.csv_file, std::ios::app);
      if (!csv_) throw std::runtime_error(o.csv_file + ": cannot write");
      if (fresh) csv_ << session_csv_header() << '\n';
    }
    if (o.ball == "vision")
      ball_reader_.emplace(
          participant_, bus::kBallTopic, [this](msg::BallEstimate&& m) { on_ball(m); }, false,
          service::checked<msg::BallEstimate>(o.common.table_id));
  }

  int run() {
    service::log(name_, std::string(resume_ ? "continuing " + o_.state_file + " at trial " +
                                                  std::to_string(session_.trial() + 1)
                                            : "fresh start") +
                            ": " + parameters() + ", ball from " +
                            (o_.ball == "vision" ? "foos/ball" : "table_state") + ", " +
                            (o_.trials ? std::to_string(o_.trials) + " trials" : "until stopped") +
                            (o_.learn ? "" : ", not learning"));
    auto last_diag = std::chrono::steady_clock::now();
    service::Announcer announcer;
    while (!bus::Shutdown::wait_for(std::chrono::milliseconds(5))) {
      const auto now = std::chrono::steady_clock::now();
      if (announcer.due(control_writer_.matched(), now)) control_writer_.write(registration());
      if (now - last_diag > std::chrono::seconds(1)) {
        std::lock_guard lock(mutex_);
        diagnostics_writer_.write(
            service::diagnostics(o_.common.table_id, name_, last_time_s_, drops_, 0));
        last_diag = now;
      }
    }
    msg::SimControl bye = registration();
    bye.kind(static_cast<uint8_t>(lockstep::Kind::Unregister));
    control_writer_.write(bye);
    std::lock_guard lock(mutex_);
    stopped_ = true;
    diagnostics_writer_.write(
        service::diagnostics(o_.common.table_id, name_, last_time_s_, drops_, 0));
    service::log(name_, "stopped after " + std::to_string(session_.played()) + " trials (" +
                            std::to_string(session_.locks()) + " locked, " +
                            std::to_string(session_.goals()) + " goals), " +
                            std::to_string(drops_.dropped_count()) + " dropped" +
                            (o_.state_file.empty() ? "" : "; learned state in " + o_.state_file));
    return 0;
  }

 private:
  static ExperimentConfig experiment(const Options& o) {
    ExperimentConfig c;
    c.learn = o.learn;
    return c;
  }
  static Demonstration load_demo(const std::string& path) {
    try {
      return load_demonstration(path);
    } catch (const std::exception& e) {
      throw ConfigFailure(std::string("cannot use the demonstration: ") + e.what());
    }
  }
  static std::optional<LearnedState> load_state(const std::string& path) {
    if (path.empty() || !std::filesystem::exists(path)) return std::nullopt;
    try {
      return load_learned_state(path);
    } catch (const std::exception& e) {
      throw ConfigFailure(std::string("cannot continue from the learned state: ") + e.what());
    }
  }
  std::string parameters() const {
    return "a_w " + std::to_string(session_.lock().a_w()) + " rad, x_w " +
           std::to_string(session_.lock().x_w() * 1000) + " mm";
  }

  msg::SimControl registration() const {
    return service::registration(o_.common.table_id, name_, lockstep::Role::Player, kSide,
                                 o_.common.decision_ticks);
  }

  void on_ball(const msg::BallEstimate& b) {
    std::lock_guard lock(mutex_);
    ball_ = b;
  }

  // The ball model's estimate now: the true ball, or the tracker's newest estimate.
  BallEstimate ball_estimate(const msg::TableState& m) {
    BallEstimate e;
    if (o_.ball == "vision") {
      if (!ball_ || ball_->lost()) return e;  // not lost: finite (service::validate)
      e.visible = true;
      e.capture_time_s = ball_->estimate_time_s();
      e.x_m = ball_->x_m(), e.y_m = ball_->y_m();
      e.vx_mps = ball_->vx_mps(), e.vy_mps = ball_->vy_mps();
      return e;
    }
    if (!m.ball().in_play()) return e;
    e.visible = true;
    e.capture_time_s = m.time_s();
    e.x_m = m.ball().x_m(), e.y_m = m.ball().y_m();
    e.vx_mps = m.ball().vx_mps(), e.vy_mps = m.ball().vy_mps();
    return e;
  }

  void on_state(const msg::TableState& m) {
    if (m.tick() % o_.common.decision_ticks != 0) return;
    std::lock_guard lock(mutex_);
    if (stopped_ || session_.done()) return;
    drops_.received();
    last_time_s_ = m.time_s();
    std::string what;
    if (session_.resetting()) {
      // Hold until the simulator says the reset is in (TableReset sends it again meanwhile).
      double t0 = 0;
      if (!reset_.arrived(m, &t0, &what)) {
        if (!what.empty()) service::log(name_, what);
        return publish(m, control::RodCommand{});
      }
      session_.table_ready(t0);
      events_.clear();
    }
    for (const sim2d::Event& e : service::events_of(m)) events_.push_back(e);
    if (session_.wants_reset()) {
      // The next trial's table, as a sim_control reset with an ack of this tick, which the
      // simulator applies before it steps; hold meanwhile, nothing of the last trial runs on.
      reset_.send(
          service::reset_message(registration(), session_.next_trial(), m.tick(), m.epoch()),
          m.time_s());
      return publish(m, control::RodCommand{});
    }
    const auto& rod = m.rods()[kRod];
    const Session::Step step = session_.step({m.time_s(), ball_estimate(m),
                                              rod.lateral().position(), rod.rotary().position(),
                                              &events_, m.ball().in_play(), m.ball().pinned_by()});
    events_.clear();
    if (step.finished) end_trial(*step.finished, m, step.save_error);
    publish(m, step.command);
  }

  void end_trial(const TrialRecord& r, const msg::TableState& m, const std::string& save_error) {
    if (csv_.is_open()) csv_ << session_csv_row(r, m.tick(), m.time_s()) << '\n' << std::flush;
    service::log(name_, "trial " + std::to_string(r.trial) + ": pass " +
                            std::to_string(r.pass_speed_mps) + " m/s, " +
                            to_string(r.lock.outcome) +
                            (r.slide_kick ? (r.goal ? ", goal" : ", no goal") : "") + "; next " +
                            parameters());
    if (!save_error.empty()) service::log(name_, "cannot save the learned state: " + save_error);
    if (session_.done()) {
      service::log(name_, "done: " + std::to_string(o_.trials) + " trials");
      bus::Shutdown::request();
    }
  }

  // Always answers the tick, so a lockstep control is never left waiting: the rod's new
  // command, or no rod at all (the last command stays in force).
  void publish(const msg::TableState& answered, const std::optional<control::RodCommand>& command) {
    msg::RodCommands out;
    out.table_id(o_.common.table_id);
    out.agent_id(name_);
    out.tick(answered.tick());
    out.epoch(answered.epoch());
    if (command) out.rods().push_back(service::encode(kRod, *command));
    command_writer_.write(out);
  }

  Options o_;
  std::string name_;
  Demonstration demo_;
  std::optional<LearnedState> resume_;
  Session session_;  // mutex_
  std::ofstream csv_;
  service::DropCounter drops_;
  bus::Participant participant_;
  bus::Writer<msg::RodCommands, msg::RodCommandsPubSubType> command_writer_;
  service::SimControlWriter control_writer_;
  service::SimControlWriter ack_writer_;  // the resets' acks
  bus::Writer<msg::Diagnostics, msg::DiagnosticsPubSubType> diagnostics_writer_;
  service::TableReset reset_{ack_writer_};
  std::mutex mutex_;
  std::vector<sim2d::Event> events_;  // since the last step
  double last_time_s_ = 0;
  bool stopped_ = false;
  std::optional<msg::BallEstimate> ball_;
  // Last: no callback runs before the rest exists or after it is gone.
  bus::Reader<msg::TableState, msg::TableStatePubSubType> state_reader_;
  std::optional<bus::Reader<msg::BallEstimate, msg::BallEstimatePubSubType>> ball_reader_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"foos-starkick: Star-Kick's lock and slide-kick learners on DDS"};
  Options o;
  service::add_common_options(app, o.common);
  app.add_option("--ball", o.ball, "truth (table_state) or vision (the tracker's foos/ball)")
      ->check(CLI::IsMember({"truth", "vision"}))
      ->capture_default_str();
  app.add_option("--trials", o.trials, "trials to play, then stop (0: until stopped)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--state", o.state_file,
                 "learned state (protobuf): continued from when it exists, saved after each trial");
  app.add_option("--demo", o.demo_file, "the slide-kick demonstration (foos demo record)")
      ->capture_default_str();
  app.add_option("--csv", o.csv_file, "CSV of the trials, one row each (appended)");
  app.add_option("--pass-seed", o.pass_seed, "seed of the pass speeds")->capture_default_str();
  app.add_flag_callback(
      "--no-learning", [&] { o.learn = false; }, "keep the initial guesses (a baseline)");
  return service::run_service("foos-starkick", argc, argv, app, [&] { return StarKick(o).run(); });
}

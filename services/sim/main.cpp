// foos-sim: runs sim2d and serves it on DDS. Publishes table_state and rod_feedback each tick,
// takes motor_command and sim_control. Two clocks (docs/spec.md): realtime paces ticks to the wall
// clock; lockstep publishes tick k, waits until every registered agent answered tick k, then
// steps, so no agent ever misses a tick and the run goes as fast as the slowest participant.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include "foos/bus/bus.h"
#include "foos/lockstep/roster.h"
#include "foos/service/convert.h"
#include "foos/service/service.h"
#include "foos/sim2d/motor_inputs.h"
#include "foos/vision/sim_camera.h"

using namespace foos;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kName = "foos-sim";

using lockstep::Role;

struct Options {
  service::CommonOptions common;
  std::string clock = "lockstep";
  double lockstep_timeout_s = 1.0;
  double motor_watchdog_s = 0.05;
  double duration_s = 0;  // 0: until stopped
  bool serve_at_start = false;
  std::string camera_file;  // a simulated camera (vision/cameras/*.yaml); none if empty
  int wait_agents = 0;      // lockstep: do not start before this many controls/referees registered
  int wait_readers = 0;     // nor before this many table_state readers (players, recorder) matched
  int wait_players = 0;     // nor before this many players registered (an agent that resets)
};

class Simulator {
 public:
  explicit Simulator(const Options& o)
      : o_(o),
        model_(service::load_model(o.common)),
        state_(sim2d::initial_state(model_)),
        motors_(o.motor_watchdog_s),
        participant_(kName, o.common.dds_profile),
        state_writer_(participant_, bus::kTableStateTopic),
        feedback_writer_(participant_, bus::kRodFeedbackTopic),
        diagnostics_writer_(participant_, bus::kDiagnosticsTopic),
        drops_(kName),
        // Inputs are handled on the readers' threads, under mutex_, the moment they arrive; the
        // loop is woken once a tick, when the last answer is in, not once per sample (each
        // wake-up is tens of microseconds here, on lockstep's critical path).
        motor_reader_(participant_, bus::kMotorCommandTopic,
                      [this](msg::MotorCommand&& m) {
                        std::lock_guard lock(mutex_);
                        on_motor(m);
                        if (answered(waiting_tick_)) wake_.notify_one();
                      }),
        control_reader_(participant_, bus::kSimControlTopic, [this](msg::SimControl&& m) {
          std::lock_guard lock(mutex_);
          on_control(m, waiting_tick_);
          wake_.notify_one();  // also a registration, which the start waits for
        }) {
    if (!o.camera_file.empty()) {
      camera_.emplace(vision::load_sim_camera_config(o.camera_file), model_);
      camera_writer_.emplace(participant_, bus::kCameraFrameTopic);
      next_frame_s_ = 1.0 / camera_->config().fps;
    }
    if (o.serve_at_start) sim2d::place_ball(state_, 0.0, 0.0, 0.3, 1.0);
  }

  int run() {
    const bool lockstep = o_.clock == "lockstep";
    service::log(kName, "table " + o_.common.table_id + ", " + o_.clock + " clock, tick " +
                            std::to_string(o_.common.tick_steps) + " ms");
    const auto tick_period = std::chrono::duration<double>(o_.common.tick_steps * model_.step_s);
    wait_for_registrations();
    const auto t0 = Clock::now();
    auto last_diag = Clock::now();
    uint64_t tick = 0;
    while (!bus::Shutdown::requested()) {
      publish(tick);
      if (lockstep) {
        wait_for_answers(tick);
      } else {
        const auto due = t0 + std::chrono::duration_cast<Clock::duration>(tick_period * (tick + 1));
        while (Clock::now() < due && !bus::Shutdown::requested())
          bus::Shutdown::wait_for(
              std::min<Clock::duration>(due - Clock::now(), std::chrono::milliseconds(1)));
      }
      {
        std::lock_guard lock(mutex_);
        if (!paused_) advance();
        waiting_tick_ = ++tick;
      }
      if (Clock::now() - last_diag > std::chrono::seconds(1)) {
        publish_diagnostics(tick, std::chrono::duration<double>(Clock::now() - t0).count());
        last_diag = Clock::now();
      }
      if (o_.duration_s > 0 && time_s() >= o_.duration_s - 1e-9) break;
    }
    const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    publish_diagnostics(tick, wall_s);
    if (lockstep) log_lockstep_stats(tick, wall_s);
    service::log(kName, "stopped at t = " + std::to_string(time_s()) + " s after " +
                            std::to_string(tick) + " ticks; dropped " +
                            std::to_string(drops_.dropped_count()) + " commands");
    return 0;
  }

 private:
  double time_s() {
    std::lock_guard lock(mutex_);
    return state_.time_s;
  }

  void publish(uint64_t tick) {
    // Whatever is on the critical path of lockstep first: on decision ticks the players need
    // the table state, on the others the controls need only the feedback.
    msg::RodFeedback feedback;
    msg::TableState table;
    std::vector<msg::CameraFrame> frames;
    {
      std::lock_guard lock(mutex_);  // a reset or a placed ball changes the state
      feedback = service::feedback_msg(o_.common.table_id, tick, state_);
      table = service::to_msg(o_.common.table_id, tick, state_, events_);
      events_.clear();
      // The frames whose latency has passed: captured at least latency_s before now.
      while (!frames_.empty() && frames_.front().capture_time_s() + camera_->config().latency_s <=
                                     state_.time_s + 1e-9) {
        frames.push_back(std::move(frames_.front()));
        frames.back().tick(tick);
        frames_.pop_front();
      }
      frames_this_tick_ = !frames.empty();
    }
    // Frames first: in lockstep the vision's estimate for this tick is on the players' path.
    // The vision acks the tick after the last of them.
    if (!frames.empty()) frames.back().last_in_tick(true);
    for (const msg::CameraFrame& f : frames) camera_writer_->write(f);
    if (tick % o_.common.decision_ticks == 0) {
      write_until_sent(state_writer_, table, "table_state", tick);
      write_until_sent(feedback_writer_, feedback, "rod_feedback", tick);
    } else {
      write_until_sent(feedback_writer_, feedback, "rod_feedback", tick);
      write_until_sent(state_writer_, table, "table_state", tick);
    }
  }

  // A reliable keep-all writer whose history is full (a reader that stopped acknowledging:
  // killed, until its lease runs out, or too slow) blocks a write for a second and fails it.
  // In lockstep the sample is written again until it is sent, so that no reader (the recorder)
  // misses a tick; the table waits meanwhile, as lockstep waits for its slowest participant. In
  // real time a late sample is worth little: it is dropped.
  template <class W, class T>
  void write_until_sent(W& writer, const T& sample, const char* topic, uint64_t tick) {
    const bool again = o_.clock == "lockstep";
    for (int attempt = 0; !writer.write(sample); ++attempt) {
      if (attempt == 0)
        service::log(kName, std::string(topic) + " tick " + std::to_string(tick) +
                                ": write failed (a reader does not acknowledge: killed, or too "
                                "slow); " +
                                std::to_string(++failed_writes_) + " writes failed so far" +
                                (again ? ", writing it again" : ""));
      if (!again || bus::Shutdown::requested()) return;
    }
  }

  void wait_for_registrations() {
    auto waited = [&] { return roster_.waited_count(); };
    auto players = [&] { return roster_.count(Role::Player); };
    // And every registered agent's reader must have matched, or it misses the first ticks
    // (volatile topics) and lockstep loses it: controls read rod_feedback, players and
    // referees table_state.
    auto matched = [&] {
      const int controls = roster_.count(Role::Control);
      const int others = static_cast<int>(roster_.agents().size()) - controls;
      return feedback_writer_.matched() >= controls && state_writer_.matched() >= others;
    };
    auto ready = [&] {
      return waited() >= o_.wait_agents && players() >= o_.wait_players &&
             state_writer_.matched() >= o_.wait_readers && matched();
    };
    std::unique_lock lock(mutex_);
    if (ready()) return;
    service::log(kName, "waiting for " + std::to_string(o_.wait_agents) + " agents and " +
                            std::to_string(o_.wait_players) + " players to register and " +
                            std::to_string(o_.wait_readers) + " table_state readers");
    // Said again every 5 s, so that a cluster that cannot start (a crashed recorder, a player
    // that never came) shows what it lacks.
    auto said = Clock::now();
    while (!ready() && !bus::Shutdown::requested()) {
      wake_.wait_for(lock, std::chrono::milliseconds(50));
      if (Clock::now() - said > std::chrono::seconds(5) && !ready()) {
        service::log(kName, "still waiting: " + std::to_string(waited()) + " of " +
                                std::to_string(o_.wait_agents) + " agents and " +
                                std::to_string(players()) + " of " +
                                std::to_string(o_.wait_players) + " players registered, " +
                                std::to_string(state_writer_.matched()) + " of " +
                                std::to_string(o_.wait_readers) + " table_state readers");
        said = Clock::now();
      }
    }
  }

  // Whether every registered agent that answers `tick` has (mutex_ held). A sensor answers
  // only ticks with frames.
  bool answered(uint64_t tick) const { return roster_.answered(tick, frames_this_tick_); }

  // Lockstep: every registered agent that answers this tick must have; one that stays silent
  // for lockstep_timeout_s is marked lost (logged) so a crashed agent cannot stall the table.
  void wait_for_answers(uint64_t tick) {
    const auto started = Clock::now();
    const auto deadline = started + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(o_.lockstep_timeout_s));
    std::unique_lock lock(mutex_);
    // Slices of 5 ms, to notice a shutdown.
    while (!answered(tick) && !bus::Shutdown::requested()) {
      if (Clock::now() > deadline) {
        for (const std::string& id : roster_.give_up(tick, frames_this_tick_))
          service::log(kName, "agent " + id + " did not answer tick " + std::to_string(tick) +
                                  " in " + std::to_string(o_.lockstep_timeout_s) +
                                  " s: no longer waiting for it");
        break;
      }
      wake_.wait_until(lock, std::min(deadline, Clock::now() + std::chrono::milliseconds(5)));
    }
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - started).count();
    (tick % o_.common.decision_ticks == 0 ? decision_waits_us_ : tick_waits_us_).push_back(us);
  }
  void on_motor(const msg::MotorCommand& m) {
    drops_.received();
    if (m.table_id() != o_.common.table_id)
      return drops_.drop("motor_command for table '" + m.table_id() + "', not served here");
    std::string error;
    const std::optional<control::SideMotors> motors = service::decode_motors(m, &error);
    if (!motors) return drops_.drop(error);
    motors_.set_side(m.side(), *motors, state_.time_s);
    // A side's motor command is its control's answer.
    roster_.answer_all(Role::Control, m.side(), m.tick());
  }

  void on_control(const msg::SimControl& c, uint64_t tick) {
    drops_.received();
    if (c.table_id() != o_.common.table_id)
      return drops_.drop("sim_control for table '" + c.table_id() + "', not served here");
    const std::optional<lockstep::Kind> kind = lockstep::kind_of(c.kind());
    if (!kind) return drops_.drop("sim_control kind " + std::to_string(c.kind()) + " (0..4)");
    if (*kind == lockstep::Kind::Unregister) {
      roster_.remove(c.agent_id());
      return;
    }
    const std::optional<Role> role = lockstep::role_of(c.role());
    if (!role) return drops_.drop("sim_control role " + std::to_string(c.role()));
    // Any message of an agent registers it (the topic keeps only each agent's last message).
    if (roster_.add(c.agent_id(), *role, c.side(), c.period_ticks()))
      service::log(kName, "agent " + c.agent_id() + " registered");
    if (*kind == lockstep::Kind::Pause) paused_ = true;
    if (*kind == lockstep::Kind::Resume) paused_ = false;
    if (*kind != lockstep::Kind::Ack) return;
    switch (roster_.ack(c.agent_id(), c.tick(), tick)) {
      case lockstep::AckResult::Future:  // an ack of a tick this simulator did not publish
        return drops_.drop("sim_control ack of tick " + std::to_string(c.tick()) + " > current " +
                           std::to_string(tick));
      case lockstep::AckResult::Repeated:
      case lockstep::AckResult::Unknown:
        return;
      case lockstep::AckResult::Counted:
        break;
    }
    const std::optional<lockstep::Action> action = lockstep::action_of(c.action());
    if (!action)
      return drops_.drop("sim_control action " + std::to_string(c.action()) + " is unknown (0..3)");
    const bool places_ball = *action == lockstep::Action::PlaceBall ||
                             (*action == lockstep::Action::Reset && c.ball_in_play());
    const double r = model_.ball_radius_m;
    if (places_ball &&
        (!(std::isfinite(c.x_m()) && std::isfinite(c.y_m()) && std::isfinite(c.vx_mps()) &&
           std::isfinite(c.vy_mps())) ||
         std::abs(c.x_m()) > model_.half_length_m - r ||
         std::abs(c.y_m()) > model_.half_width_m - r || std::hypot(c.vx_mps(), c.vy_mps()) > 20.0))
      return drops_.drop("ball placed outside the field, not finite, or faster than 20 m/s");
    switch (*action) {
      case lockstep::Action::None:
        break;
      case lockstep::Action::PlaceBall:
        sim2d::place_ball(state_, c.x_m(), c.y_m(), c.vx_mps(), c.vy_mps());
        break;
      case lockstep::Action::RemoveBall:
        state_.ball.in_play = false;
        break;
      case lockstep::Action::Reset:
        reset_to(c);
        break;
    }
  }

  // An experiment's reset: a fresh table (score 0, rods at rest and holding) in the given
  // state. Table time and ticks go on, so agents and the recording keep one clock.
  void reset_to(const msg::SimControl& c) {
    for (int r = 0; r < sim2d::kRods; ++r)
      if (!std::isfinite(c.rod_lateral_m()[r]) || !std::isfinite(c.rod_angle_rad()[r]))
        return drops_.drop("reset with a non-finite position for " + sim2d::rod_id(r));
    const double t = state_.time_s;
    const uint64_t steps = state_.step_count;
    state_ = sim2d::initial_state(model_);
    state_.time_s = t;
    state_.step_count = steps;
    for (int r = 0; r < sim2d::kRods; ++r)
      sim2d::place_rod(model_, state_, r, c.rod_lateral_m()[r], c.rod_angle_rad()[r]);
    if (c.ball_in_play()) sim2d::place_ball(state_, c.x_m(), c.y_m(), c.vx_mps(), c.vy_mps());
    motors_.hold_all();
    // In the next table state, so that the agent knows its reset is in (its sim_control and
    // the table state are different topics, and its writer may not have matched us yet).
    events_.push_back({sim2d::EventType::Reset, t, -1, -1, -1, static_cast<double>(c.tick())});
    service::log(kName, "reset by " + c.agent_id());
  }

  void advance() {
    // A motor driver's own watchdog: a side whose control went silent holds its rods.
    motors_.expire(state_.time_s);
    for (int i = 0; i < o_.common.tick_steps; ++i) {
      sim2d::step(model_, state_, motors_.commands(), &events_);
      if (camera_ && state_.time_s >= next_frame_s_ - 1e-9) capture();
    }
  }

  // A frame whose exposure ends now (mutex_ held).
  void capture() {
    camera_->render(state_, image_);
    msg::CameraFrame f;
    f.table_id(o_.common.table_id);
    f.camera_id("sim");
    f.frame_index(frame_index_++);
    f.capture_time_s(state_.time_s);
    f.exposure_s(camera_->config().exposure_s);
    f.width(static_cast<uint16_t>(image_.cols));
    f.height(static_cast<uint16_t>(image_.rows));
    f.channels(static_cast<uint8_t>(image_.channels()));
    const size_t n = image_.total() * image_.elemSize();
    f.data().assign(image_.data, image_.data + n);
    frames_.push_back(std::move(f));
    next_frame_s_ += 1.0 / camera_->config().fps;
  }

  // What lockstep cost: the wall time from publishing a tick to its last answer, on decision
  // ticks (sim -> players -> controls -> sim) and on the others (sim -> controls -> sim).
  void log_lockstep_stats(uint64_t ticks, double wall_s) {
    auto pct = [](std::vector<double> v, double q) {
      if (v.empty()) return 0.0;
      std::sort(v.begin(), v.end());
      return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
    };
    char line[256];
    std::snprintf(
        line, sizeof line,
        "lockstep: %.0f ticks/s, %.0f decision ticks/s; wait per decision tick median %.1f us "
        "p99 %.1f us (n %zu); per other tick median %.1f us p99 %.1f us (n %zu)",
        ticks / wall_s, ticks / wall_s / o_.common.decision_ticks, pct(decision_waits_us_, 0.5),
        pct(decision_waits_us_, 0.99), decision_waits_us_.size(), pct(tick_waits_us_, 0.5),
        pct(tick_waits_us_, 0.99), tick_waits_us_.size());
    service::log(kName, line);
  }

  void publish_diagnostics(uint64_t tick, double wall_s) {
    diagnostics_writer_.write(service::diagnostics(o_.common.table_id, kName, time_s(), drops_,
                                                   wall_s > 0 ? tick / wall_s : 0));
  }

  Options o_;
  sim2d::TableModel model_;
  sim2d::TableState state_;
  sim2d::MotorInputs motors_;  // the drives: each side's last motor command, with the watchdog
  std::vector<sim2d::Event> events_;
  // The simulator waits for the controls (their motor command is the answer), the referee (its
  // ack) and the sensors (the vision service acks each tick with frames once it has published
  // what it saw); players answer their control, observers no one.
  lockstep::Roster roster_{{Role::Control, Role::Referee, Role::Sensor}};
  std::vector<double> decision_waits_us_, tick_waits_us_;
  bool paused_ = false;
  uint64_t failed_writes_ = 0;
  bus::Participant participant_;
  bus::Writer<msg::TableState, msg::TableStatePubSubType> state_writer_;
  bus::Writer<msg::RodFeedback, msg::RodFeedbackPubSubType> feedback_writer_;
  bus::Writer<msg::Diagnostics, msg::DiagnosticsPubSubType> diagnostics_writer_;
  // The simulated camera, if any: frames wait in frames_ until their latency has passed.
  std::optional<vision::SimCamera> camera_;
  std::optional<bus::Writer<msg::CameraFrame, msg::CameraFramePubSubType>> camera_writer_;
  std::deque<msg::CameraFrame> frames_;
  cv::Mat image_;
  double next_frame_s_ = 0;
  uint64_t frame_index_ = 0;
  bool frames_this_tick_ = false;  // mutex_
  service::DropCounter drops_;
  // Guards the table, the agents and the commands: the readers' threads handle their samples
  // at once; the loop publishes, waits and steps.
  std::mutex mutex_;
  std::condition_variable wake_;
  uint64_t waiting_tick_ = 0;  // the tick published last, whose answers count
  // Last: no callback runs before the rest exists or after it is gone.
  bus::Reader<msg::MotorCommand, msg::MotorCommandPubSubType> motor_reader_;
  bus::Reader<msg::SimControl, msg::SimControlPubSubType> control_reader_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"foos-sim: the simulated table on DDS"};
  Options o;
  service::add_common_options(app, o.common);
  app.add_option("--clock", o.clock, "lockstep (as fast as the slowest agent) or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  app.add_option("--lockstep-timeout-s", o.lockstep_timeout_s,
                 "wall time an agent may take to answer a tick")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--motor-watchdog-s", o.motor_watchdog_s,
                 "a side's rods hold after this long without motor commands")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--duration-s", o.duration_s, "stop after this much simulated time (0: never)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--wait-agents", o.wait_agents,
                 "start once this many controls and referees registered")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--wait-players", o.wait_players,
                 "start once this many players registered (a player's sim_control reaches the "
                 "simulator: an agent that resets episodes)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--wait-readers", o.wait_readers,
                 "start once this many table_state readers matched (observers)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--serve", o.serve_at_start,
               "put a ball in play at the start (else the referee serves)");
  app.add_option("--camera", o.camera_file,
                 "publish the frames of this simulated camera on foos/camera_frame "
                 "(vision/cameras/sim_below.yaml)")
      ->check(CLI::ExistingFile);
  return service::run_service(kName, argc, argv, app, [&] { return Simulator(o).run(); });
}

// foos-sim: the simulated table on DDS. Binds sim::SimTable (the physics, the drives'
// watchdog, the lockstep roster, sim_control's actions, the simulated camera) to its topics:
// publishes table_state, rod_feedback and camera frames each tick, takes motor_command and
// sim_control. Two clocks (docs/spec.md): realtime paces ticks to the wall clock; lockstep
// publishes tick k, waits until every registered agent answered tick k, then steps, so no
// agent ever misses a tick and the run goes as fast as the slowest participant.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>

#include "foos/bus/bus.h"
#include "foos/service/convert.h"
#include "foos/service/service.h"
#include "foos/sim/sim_table.h"

using namespace foos;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kName = "foos-sim";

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

sim::SimTableConfig table_config(const Options& o) {
  sim::SimTableConfig c;
  c.tick_steps = o.common.tick_steps;
  c.motor_watchdog_s = o.motor_watchdog_s;
  if (!o.camera_file.empty()) c.camera = vision::load_sim_camera_config(o.camera_file);
  c.serve_at_start = o.serve_at_start;
  c.state_ticks = o.common.decision_ticks;
  return c;
}

sim::ControlMessage control_message(const msg::SimControl& m) {
  sim::ControlMessage c;
  c.agent_id = m.agent_id();
  c.kind = m.kind(), c.role = m.role(), c.side = m.side();
  c.period_ticks = m.period_ticks();
  c.tick = m.tick();
  c.action = m.action();
  c.x_m = m.x_m(), c.y_m = m.y_m(), c.vx_mps = m.vx_mps(), c.vy_mps = m.vy_mps();
  c.ball_in_play = m.ball_in_play();
  for (int r = 0; r < sim2d::kRods; ++r)
    c.rod_lateral_m[r] = m.rod_lateral_m()[r], c.rod_angle_rad[r] = m.rod_angle_rad()[r];
  return c;
}

class Simulator {
 public:
  explicit Simulator(const Options& o)
      : o_(o),
        table_(service::load_model(o.common), table_config(o)),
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
                        advance_if_answered();
                      }),
        control_reader_(
            participant_, bus::kSimControlTopic,
            [this](msg::SimControl&& m) { on_control(m, sim::SimTable::Via::SimControl); }),
        ack_reader_(participant_, bus::kLockstepAckTopic, [this](msg::SimControl&& m) {
          on_control(m, sim::SimTable::Via::LockstepAck);
        }) {
    table_.on_drop = [this](const std::string& reason) { drops_.drop(reason); };
    table_.on_log = [](const std::string& line) { service::log(kName, line); };
    if (table_.camera()) {
      camera_writer_.emplace(participant_, bus::kCameraFrameTopic);
      if (const std::string w = bus::socket_buffer_warning(); !w.empty()) service::log(kName, w);
    }
  }

  int run() {
    const bool lockstep = o_.clock == "lockstep";
    service::log(kName, "table " + o_.common.table_id + ", " + o_.clock + " clock, tick " +
                            std::to_string(o_.common.tick_steps) + " ms, table_state every " +
                            std::to_string(o_.common.decision_ticks) + " ticks");
    const auto tick_period =
        std::chrono::duration<double>(o_.common.tick_steps * table_.model().step_s);
    wait_for_registrations();
    const auto t0 = Clock::now();
    auto last_diag = Clock::now();
    if (lockstep) {
      run_lockstep(t0);
    } else {
      while (!bus::Shutdown::requested()) {
        const uint64_t tick = publish();
        const auto due = t0 + std::chrono::duration_cast<Clock::duration>(tick_period * (tick + 1));
        while (Clock::now() < due && !bus::Shutdown::requested())
          bus::Shutdown::wait_for(
              std::min<Clock::duration>(due - Clock::now(), std::chrono::milliseconds(1)));
        {
          std::lock_guard lock(mutex_);
          table_.end_tick();
        }
        if (Clock::now() - last_diag > std::chrono::seconds(1)) {
          publish_diagnostics(std::chrono::duration<double>(Clock::now() - t0).count());
          last_diag = Clock::now();
        }
        if (o_.duration_s > 0 && time_s() >= o_.duration_s - 1e-9) break;
      }
    }
    const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    publish_diagnostics(wall_s);
    if (lockstep) log_lockstep_stats(wall_s);
    service::log(kName, "stopped at t = " + std::to_string(time_s()) + " s after " +
                            std::to_string(published_ticks_) + " ticks, " +
                            std::to_string(states_) + " table states; dropped " +
                            std::to_string(drops_.dropped_count()) + " commands");
    return 0;
  }

 private:
  double time_s() {
    std::lock_guard lock(mutex_);
    return table_.state().time_s;
  }
  uint64_t ticks() {
    std::lock_guard lock(mutex_);
    return table_.tick();
  }

  void on_control(const msg::SimControl& m, sim::SimTable::Via via) {
    std::lock_guard lock(mutex_);
    drops_.received();
    if (m.table_id() != o_.common.table_id)
      return drops_.drop("sim_control for table '" + m.table_id() + "', not served here");
    table_.on_control(control_message(m), via);
    wake_.notify_one();  // also a registration, which the start waits for
    advance_if_answered();
  }

  void on_motor(const msg::MotorCommand& m) {
    drops_.received();
    if (m.table_id() != o_.common.table_id)
      return drops_.drop("motor_command for table '" + m.table_id() + "', not served here");
    std::string error;
    const std::optional<control::SideMotors> motors = service::decode_motors(m, &error);
    if (!motors) return drops_.drop(error);
    table_.on_motor(m.side(), *motors, m.tick());
  }

  // Lockstep: the tick whose last answer arrives is stepped and the next one published right
  // there, on the reader's thread (each hand-off to another thread costs tens of microseconds
  // here, on lockstep's critical path); this loop only gives up on silent agents and keeps
  // the diagnostics.
  void run_lockstep(Clock::time_point t0) {
    std::unique_lock lock(mutex_);
    inline_ = true;
    publish_locked();
    auto last_diag = Clock::now();
    const auto timeout = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(o_.lockstep_timeout_s));
    while (!finished_ && !bus::Shutdown::requested()) {
      wake_.wait_for(lock, std::chrono::milliseconds(5));
      if (finished_) break;
      if (Clock::now() - tick_t0_ > timeout) {
        for (const std::string& id : table_.give_up())
          service::log(kName, "agent " + id + " did not answer tick " +
                                  std::to_string(table_.tick()) + " in " +
                                  std::to_string(o_.lockstep_timeout_s) +
                                  " s: no longer waiting for it");
        advance_if_answered();
      }
      if (Clock::now() - last_diag > std::chrono::seconds(1)) {
        publish_diagnostics_locked(std::chrono::duration<double>(Clock::now() - t0).count());
        last_diag = Clock::now();
      }
    }
    inline_ = false;
  }

  // mutex_ held.
  void advance_if_answered() {
    while (inline_ && !finished_ && table_.answered()) {
      const uint64_t tick = table_.tick();
      const double us = std::chrono::duration<double, std::micro>(Clock::now() - tick_t0_).count();
      (tick % o_.common.decision_ticks == 0 ? decision_waits_us_ : tick_waits_us_).push_back(us);
      table_.end_tick();
      if ((o_.duration_s > 0 && table_.state().time_s >= o_.duration_s - 1e-9) ||
          bus::Shutdown::requested()) {
        finished_ = true;
        wake_.notify_one();
        return;
      }
      publish_locked();
    }
  }

  // mutex_ held: publishes the current tick.
  void publish_locked() {
    const uint64_t tick = table_.tick();
    sim::SimTable::TickStart start = table_.begin_tick();
    if (camera_writer_ && !start.frames.empty()) {
      std::vector<msg::CameraFrame> frames;
      for (const sim::CapturedFrame& c : start.frames) frames.push_back(frame_msg(c, tick));
      frames.back().last_in_tick(true);
      for (const msg::CameraFrame& f : frames) camera_writer_->write(f);
    }
    if (start.state_due) {
      write_until_sent(state_writer_,
                       service::to_msg(o_.common.table_id, tick, table_.state(), start.events),
                       "table_state", tick);
      ++states_;
    }
    write_until_sent(feedback_writer_,
                     service::feedback_msg(o_.common.table_id, tick, table_.state()),
                     "rod_feedback", tick);
    ++published_ticks_;
    tick_t0_ = Clock::now();
  }

  // Publishes the current tick and returns it. Whatever is on the critical path of lockstep
  // first: the camera frames (the vision's estimate is on the players' path; it acks the tick
  // after the last of them), then on decision ticks the table state the players need, then the
  // feedback the controls need.
  uint64_t publish() {
    msg::RodFeedback feedback;
    std::optional<msg::TableState> table;
    std::vector<msg::CameraFrame> frames;
    uint64_t tick;
    {
      std::lock_guard lock(mutex_);  // a reset or a placed ball changes the state
      tick = table_.tick();
      sim::SimTable::TickStart start = table_.begin_tick();
      feedback = service::feedback_msg(o_.common.table_id, tick, table_.state());
      if (start.state_due)
        table = service::to_msg(o_.common.table_id, tick, table_.state(), start.events);
      for (const sim::CapturedFrame& c : start.frames) frames.push_back(frame_msg(c, tick));
    }
    if (!frames.empty()) frames.back().last_in_tick(true);
    for (const msg::CameraFrame& f : frames) camera_writer_->write(f);
    if (table) {
      write_until_sent(state_writer_, *table, "table_state", tick);
      ++states_;
    }
    write_until_sent(feedback_writer_, feedback, "rod_feedback", tick);
    ++published_ticks_;
    return tick;
  }

  msg::CameraFrame frame_msg(const sim::CapturedFrame& c, uint64_t tick) const {
    msg::CameraFrame f;
    f.table_id(o_.common.table_id);
    f.camera_id("sim");
    f.frame_index(c.frame_index);
    f.capture_time_s(c.capture_time_s);
    f.exposure_s(c.exposure_s);
    f.width(static_cast<uint16_t>(c.image.cols));
    f.height(static_cast<uint16_t>(c.image.rows));
    f.channels(static_cast<uint8_t>(c.image.channels()));
    f.data().assign(c.image.data, c.image.data + c.image.total() * c.image.elemSize());
    f.tick(tick);
    return f;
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
    const lockstep::Roster& roster = table_.roster();
    // Every registered agent's reader must have matched too, or it misses the first ticks
    // (volatile topics) and lockstep loses it: controls read rod_feedback, players and
    // referees table_state.
    auto matched = [&] {
      const int controls = roster.count(lockstep::Role::Control);
      const int others = static_cast<int>(roster.agents().size()) - controls;
      return feedback_writer_.matched() >= controls && state_writer_.matched() >= others;
    };
    auto ready = [&] {
      return roster.waited_count() >= o_.wait_agents &&
             roster.count(lockstep::Role::Player) >= o_.wait_players &&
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
        service::log(kName, "still waiting: " + std::to_string(roster.waited_count()) + " of " +
                                std::to_string(o_.wait_agents) + " agents and " +
                                std::to_string(roster.count(lockstep::Role::Player)) + " of " +
                                std::to_string(o_.wait_players) + " players registered, " +
                                std::to_string(state_writer_.matched()) + " of " +
                                std::to_string(o_.wait_readers) + " table_state readers");
        said = Clock::now();
      }
    }
  }

  // Lockstep: every registered agent that answers this tick must have; one that stays silent
  // for lockstep_timeout_s is marked lost (logged) so a crashed agent cannot stall the table.
  void wait_for_answers(uint64_t tick) {
    const auto started = Clock::now();
    const auto deadline = started + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(o_.lockstep_timeout_s));
    std::unique_lock lock(mutex_);
    // Slices of 5 ms, to notice a shutdown.
    while (!table_.answered() && !bus::Shutdown::requested()) {
      if (Clock::now() > deadline) {
        for (const std::string& id : table_.give_up())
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

  // What lockstep cost: the wall time from publishing a tick to its last answer, on decision
  // ticks (sim -> players -> controls -> sim) and on the others (sim -> controls -> sim).
  void log_lockstep_stats(double wall_s) {
    auto pct = [](std::vector<double> v, double q) {
      if (v.empty()) return 0.0;
      std::sort(v.begin(), v.end());
      return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
    };
    const double ticks = static_cast<double>(this->ticks());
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

  void publish_diagnostics(double wall_s) {
    std::lock_guard lock(mutex_);
    publish_diagnostics_locked(wall_s);
  }
  void publish_diagnostics_locked(double wall_s) {
    const uint64_t tick = table_.tick();
    diagnostics_writer_.write(service::diagnostics(o_.common.table_id, kName, table_.state().time_s,
                                                   drops_, wall_s > 0 ? tick / wall_s : 0));
  }

  Options o_;
  sim::SimTable table_;  // mutex_
  std::vector<double> decision_waits_us_, tick_waits_us_;
  uint64_t failed_writes_ = 0;
  uint64_t published_ticks_ = 0;  // ticks published (rod_feedback), the last maybe unanswered
  uint64_t states_ = 0;           // table states published
  bool inline_ = false;           // lockstep running: readers step answered ticks (mutex_)
  bool finished_ = false;         // the duration is reached (mutex_)
  Clock::time_point tick_t0_;     // when the current tick went out (mutex_)
  bus::Participant participant_;
  bus::Writer<msg::TableState, msg::TableStatePubSubType> state_writer_;
  bus::Writer<msg::RodFeedback, msg::RodFeedbackPubSubType> feedback_writer_;
  bus::Writer<msg::Diagnostics, msg::DiagnosticsPubSubType> diagnostics_writer_;
  std::optional<bus::Writer<msg::CameraFrame, msg::CameraFramePubSubType>> camera_writer_;
  service::DropCounter drops_;
  // Guards the table: the readers' threads hand it their samples at once; the loop publishes,
  // waits and steps.
  std::mutex mutex_;
  std::condition_variable wake_;
  // Last: no callback runs before the rest exists or after it is gone.
  bus::Reader<msg::MotorCommand, msg::MotorCommandPubSubType> motor_reader_;
  bus::Reader<msg::SimControl, msg::SimControlPubSubType> control_reader_;
  bus::Reader<msg::SimControl, msg::SimControlPubSubType> ack_reader_;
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

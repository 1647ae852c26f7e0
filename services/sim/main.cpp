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
#include <filesystem>
#include <mutex>
#include <optional>

#include "foos/bus/bus.h"
#include "foos/service/convert.h"
#include "foos/service/service.h"
#include "foos/service/validate.h"
#include "foos/sim/sim_loop.h"
#include "foos/sim/sim_table.h"
#include "foos/sim/state_file.h"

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
  bool refereed = false;    // a match: no player resets the table, from the start
  std::string camera_file;  // a simulated camera (vision/cameras/*.yaml); none if empty
  int wait_agents = 0;      // lockstep: do not start before this many controls/referees registered
  int wait_readers = 0;     // nor before this many table_state readers (players, recorder) matched
  int wait_players = 0;     // nor before this many players registered (an agent that resets)
  std::string state_file;   // resume from it if it exists, keep it while running; none if empty
  double state_every_s = 1.0;
  bool fresh = false;  // ignore a state file there
};

sim::SimTableConfig table_config(const Options& o) {
  sim::SimTableConfig c;
  c.tick_steps = o.common.tick_steps;
  c.motor_watchdog_s = o.motor_watchdog_s;
  if (!o.camera_file.empty()) c.camera = vision::load_sim_camera_config(o.camera_file);
  c.serve_at_start = o.serve_at_start;
  c.refereed = o.refereed;
  c.state_ticks = o.common.decision_ticks;
  return c;
}

sim::ControlMessage control_message(const msg::SimControl& m) {
  sim::ControlMessage c;
  c.agent_id = m.agent_id();
  c.kind = m.kind(), c.role = m.role(), c.side = m.side();
  c.period_ticks = m.period_ticks();
  c.tick = m.tick();
  c.epoch = m.epoch();
  c.action = m.action();
  c.x_m = m.x_m(), c.y_m = m.y_m(), c.vx_mps = m.vx_mps(), c.vy_mps = m.vy_mps();
  c.ball_in_play = m.ball_in_play();
  for (int r = 0; r < sim2d::kRods; ++r)
    c.rod_lateral_m[r] = m.rod_lateral_m()[r], c.rod_angle_rad[r] = m.rod_angle_rad()[r];
  return c;
}

msg::CameraFrame frame_msg(const std::string& table_id, const sim::CapturedFrame& c, uint64_t tick,
                           uint32_t epoch) {
  msg::CameraFrame f;
  f.table_id(table_id);
  f.camera_id("sim");
  f.frame_index(c.frame_index);
  f.capture_time_s(c.capture_time_s);
  f.exposure_s(c.exposure_s);
  f.width(static_cast<uint16_t>(c.image.cols));
  f.height(static_cast<uint16_t>(c.image.rows));
  f.channels(static_cast<uint8_t>(c.image.channels()));
  f.data().assign(c.image.data, c.image.data + c.image.total() * c.image.elemSize());
  f.tick(tick);
  f.epoch(epoch);
  return f;
}

sim::SimLoopConfig loop_config(const Options& o) {
  sim::SimLoopConfig c;
  c.lockstep = o.clock == "lockstep";
  c.lockstep_timeout_s = o.lockstep_timeout_s;
  c.duration_s = o.duration_s;
  c.decision_ticks = o.common.decision_ticks;
  c.save_every_s = o.state_every_s;
  return c;
}

class Simulator {
 public:
  explicit Simulator(const Options& o)
      : o_(o),
        table_(service::load_model(o.common), table_config(o)),
        loop_(
            table_, loop_config(o), [this](const sim::SimTable::TickStart& t) { publish(t); },
            [](const std::string& line) { service::log(kName, line); }),
        participant_(kName, o.common.dds_profile),
        state_writer_(participant_, bus::kTableStateTopic),
        feedback_writer_(participant_, bus::kRodFeedbackTopic),
        diagnostics_writer_(participant_, bus::kDiagnosticsTopic),
        drops_(kName),
        // Inputs are handled on the readers' threads, under mutex_, the moment they arrive; in
        // lockstep the last answer of a tick steps it and publishes the next right there (each
        // hand-off to another thread costs tens of microseconds here, on the critical path).
        motor_readers_{motor_reader(0), motor_reader(1)},
        control_reader_(
            participant_, bus::kSimControlTopic,
            [this](msg::SimControl&& m) { on_control(m, sim::SimTable::Via::SimControl); }, false,
            service::checked<msg::SimControl>(o.common.table_id)),
        ack_readers_{ack_reader(bus::kRefereeAckTopic, sim::SimTable::Via::RefereeAck),
                     ack_reader(bus::kSensorAckTopic, sim::SimTable::Via::SensorAck),
                     ack_reader(bus::kPlayerAckTopic, sim::SimTable::Via::PlayerAck)} {
    table_.on_drop = [this](const char* kind, const std::string& detail) {
      drops_.drop(kind, detail);
    };
    table_.on_log = [](const std::string& line) { service::log(kName, line); };
    resume_or_start_afresh();
    if (table_.camera()) {
      camera_writer_.emplace(participant_, bus::kCameraFrameTopic);
      if (const std::string w = bus::socket_buffer_warning(); !w.empty()) service::log(kName, w);
    }
  }

  // This loop keeps the time: the start, real time's pace, lockstep's timeouts, diagnostics.
  int run() {
    const bool lockstep = o_.clock == "lockstep";
    service::log(kName, "table " + o_.common.table_id + ", " + o_.clock + " clock, tick " +
                            std::to_string(o_.common.tick_steps) + " ms, table_state every " +
                            std::to_string(o_.common.decision_ticks) + " ticks");
    const auto tick_period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(o_.common.tick_steps * table_.model().step_s));
    std::unique_lock lock(mutex_);
    if (!wait_for_registrations(lock)) return 0;
    const auto t0 = Clock::now();
    auto last_diag = t0;
    loop_.start();
    auto due = t0 + tick_period;  // real time: when the current tick is stepped
    bool free_running = false;
    while (!loop_.finished() && !bus::Shutdown::requested()) {
      if (lockstep) {
        // A table that runs free (no agent to wait for) is stepped from here, a batch at a
        // time, the lock let go in between; otherwise the readers step it.
        wake_.wait_for(lock,
                       free_running ? std::chrono::milliseconds(0) : std::chrono::milliseconds(5));
        free_running = loop_.poll();
      } else if (wake_.wait_until(lock, due) == std::cv_status::timeout) {
        loop_.step();
        due += tick_period;
      }
      if (Clock::now() - last_diag > std::chrono::seconds(1)) {
        publish_diagnostics(std::chrono::duration<double>(Clock::now() - t0).count());
        last_diag = Clock::now();
      }
    }
    loop_.stop();
    // A run that ended (stopped, or its duration reached) leaves no state behind: the next
    // start is a new table. Only a crash leaves the file to resume from.
    if (!o_.state_file.empty()) std::filesystem::remove(o_.state_file);
    const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    publish_diagnostics(wall_s);
    if (lockstep) service::log(kName, loop_.summary(wall_s));
    service::log(kName, "stopped at t = " + std::to_string(table_.state().time_s) + " s after " +
                            std::to_string(loop_.published_ticks()) + " ticks, " +
                            std::to_string(states_) + " table states; dropped " +
                            std::to_string(drops_.dropped_count()) + " samples");
    return 0;
  }

 private:
  // The state file: resumed from when there is one (a crashed simulator's), then written as
  // the loop asks (after goals, every --state-every-s of table time).
  void resume_or_start_afresh() {
    if (o_.state_file.empty()) return;
    std::lock_guard lock(mutex_);  // the readers may already be handing over samples
    if (o_.fresh) std::filesystem::remove(o_.state_file);
    std::optional<sim::SimTable::Saved> saved;
    try {
      saved = sim::load_state_file(o_.state_file);
      if (saved) table_.resume(*saved);
    } catch (const std::invalid_argument& e) {
      throw config::ConfigError(std::string(e.what()) +
                                " (--fresh starts a new table over it)");  // exit 2
    }
    if (!saved) service::log(kName, "no state in " + o_.state_file + ": a new table (epoch 0)");
    loop_.on_save = [this](const sim::SimTable::Saved& s) {
      sim::save_state_file(o_.state_file, s);
    };
  }

  void on_control(const msg::SimControl& m, sim::SimTable::Via via) {
    std::lock_guard lock(mutex_);
    drops_.received();
    table_.on_control(control_message(m), via);
    wake_.notify_one();  // also a registration, which the start waits for
    advance();
  }

  void on_motor(const msg::MotorCommand& m) {
    std::lock_guard lock(mutex_);
    drops_.received();
    std::string error;  // none: the guard validated it (service::validate)
    const std::optional<control::SideMotors> motors = service::decode_motors(m, &error);
    if (!motors) return drops_.drop(service::kBadCommand, error);
    table_.on_motor(m.side(), *motors, m.tick(), m.epoch());
    advance();
  }

  // mutex_ held: lockstep steps the answered ticks, unless a shutdown was asked for.
  void advance() {
    if (bus::Shutdown::requested()) loop_.stop();
    if (loop_.advance()) wake_.notify_one();  // running free: the loop goes on
  }

  // mutex_ held. Whatever is on the critical path of lockstep first: the camera frames (the
  // vision's estimate is on the players' path; it acks the tick after the last of them), then
  // on decision ticks the table state the players need, then the feedback the controls need.
  void publish(const sim::SimTable::TickStart& start) {
    const uint64_t tick = table_.tick();
    if (camera_writer_ && !start.frames.empty()) {
      std::vector<msg::CameraFrame> frames;
      for (const sim::CapturedFrame& c : start.frames)
        frames.push_back(frame_msg(o_.common.table_id, c, tick, table_.epoch()));
      frames.back().last_in_tick(true);
      for (const msg::CameraFrame& f : frames) camera_writer_->write(f);
    }
    if (start.state_due) {
      write_until_sent(
          state_writer_,
          service::to_msg(o_.common.table_id, tick, table_.epoch(), table_.state(), start.events),
          "table_state", tick);
      ++states_;
    }
    write_until_sent(
        feedback_writer_,
        service::feedback_msg(o_.common.table_id, tick, table_.epoch(), table_.state()),
        "rod_feedback", tick);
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

  // mutex_ held; false on shutdown. Says again every 5 s what it still lacks, so that a
  // cluster that cannot start (a crashed recorder, a player that never came) shows it.
  bool wait_for_registrations(std::unique_lock<std::mutex>& lock) {
    const sim::StartConditions wanted{o_.wait_agents, o_.wait_players, o_.wait_readers};
    auto lacking = [&] {
      // Readers of this table only (or of every table): another table's on the same domain
      // are not waited for.
      return sim::waiting_for(table_.roster(), wanted,
                              participant_.readers_of(bus::kTableStateTopic, o_.common.table_id),
                              participant_.readers_of(bus::kRodFeedbackTopic, o_.common.table_id));
    };
    auto said = Clock::now() - std::chrono::seconds(5);
    for (std::string lack = lacking(); !lack.empty(); lack = lacking()) {
      if (bus::Shutdown::requested()) return false;
      if (Clock::now() - said >= std::chrono::seconds(5)) {
        service::log(kName, "waiting: " + lack);
        said = Clock::now();
      }
      wake_.wait_for(lock, std::chrono::milliseconds(50));
    }
    return true;
  }

  // mutex_ held.
  void publish_diagnostics(double wall_s) {
    diagnostics_writer_.write(service::diagnostics(o_.common.table_id, kName, table_.state().time_s,
                                                   drops_,
                                                   wall_s > 0 ? table_.tick() / wall_s : 0));
  }

  Options o_;
  sim::SimTable table_;  // mutex_
  sim::SimLoop loop_;    // mutex_
  uint64_t failed_writes_ = 0;
  uint64_t states_ = 0;  // table states published
  bus::Participant participant_;
  bus::Writer<msg::TableState, msg::TableStatePubSubType> state_writer_;
  bus::Writer<msg::RodFeedback, msg::RodFeedbackPubSubType> feedback_writer_;
  bus::Writer<msg::Diagnostics, msg::DiagnosticsPubSubType> diagnostics_writer_;
  std::optional<bus::Writer<msg::CameraFrame, msg::CameraFramePubSubType>> camera_writer_;
  service::DropCounter drops_;
  // Guards the table and its loop: the readers' threads hand them their samples at once.
  std::mutex mutex_;
  std::condition_variable wake_;
  // Last: no callback runs before the rest exists or after it is gone.
  // One a side: a side's topic carries only that side's commands (its permissions let only
  // that side's control write it), and a sample naming the other side is refused.
  using MotorReader = bus::Reader<msg::MotorCommand, msg::MotorCommandPubSubType>;
  std::unique_ptr<MotorReader> motor_reader(int side) {
    bus::Check<msg::MotorCommand> check = service::checked<msg::MotorCommand>(o_.common.table_id);
    check.validate = [side, v = check.validate](const msg::MotorCommand& m) {
      const bus::Verdict verdict = v(m);
      if (verdict.accepted() && m.side() != side)
        return bus::Verdict::drop(service::kInconsistent, "motor_command of side " +
                                                              std::to_string(m.side()) + " on " +
                                                              bus::motor_command_topic(side));
      return verdict;
    };
    return std::make_unique<MotorReader>(
        participant_, bus::motor_command_topic(side),
        [this](msg::MotorCommand&& m) { on_motor(m); }, false, check);
  }
  std::array<std::unique_ptr<MotorReader>, 2> motor_readers_;
  bus::Reader<msg::SimControl, msg::SimControlPubSubType> control_reader_;
  // One a role that acks: its permissions let only that role's writer write it.
  using AckReader = bus::Reader<msg::SimControl, msg::SimControlPubSubType>;
  std::unique_ptr<AckReader> ack_reader(const char* topic, sim::SimTable::Via via) {
    return std::make_unique<AckReader>(
        participant_, topic, [this, via](msg::SimControl&& m) { on_control(m, via); }, false,
        service::checked<msg::SimControl>(o_.common.table_id));
  }
  std::array<std::unique_ptr<AckReader>, 3> ack_readers_;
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
  app.add_option("--state-file", o.state_file,
                 "resume from this file if it is there (a crashed simulator's: same tick, time, "
                 "ball, rods and score, under a new epoch), write it after every goal and every "
                 "--state-every-s of table time, remove it when the run ends")
      ->capture_default_str();
  app.add_option("--state-every-s", o.state_every_s,
                 "table time between state files (0: after goals only)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--fresh", o.fresh, "start a new table even if a state file is there");
  app.add_flag("--serve", o.serve_at_start,
               "put a ball in play at the start (else the referee serves)");
  app.add_flag("--refereed", o.refereed,
               "a refereed match: the ball and the score are the referee's, so a player's reset "
               "(an experiment's episode) is refused from the start, also before the referee "
               "registers (without it: while a referee is registered)");
  app.add_option("--camera", o.camera_file,
                 "publish the frames of this simulated camera on foos/camera_frame "
                 "(vision/cameras/sim_below.yaml)")
      ->check(CLI::ExistingFile);
  return service::run_service(kName, argc, argv, app, [&] { return Simulator(o).run(); });
}

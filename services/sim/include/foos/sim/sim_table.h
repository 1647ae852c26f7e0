// What foos-sim decides, without the bus: the simulated table of a DDS cluster. It takes the
// sides' motor commands (with the drives' watchdog) and sim_control's messages (registrations,
// acks with their actions: place or remove the ball, reset; pause and resume), keeps the
// lockstep roster of the agents it waits for, steps the physics a tick at a time and renders
// the simulated camera's frames, releasing each once its latency has passed. foos-sim binds
// it to foos/motor_command, foos/sim_control, foos/table_state, foos/rod_feedback and
// foos/camera_frame (docs/spec.md, "Lockstep"); tests drive it directly.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "foos/control/side_controller.h"
#include "foos/lockstep/roster.h"
#include "foos/sim2d/motor_inputs.h"
#include "foos/vision/sim_camera.h"

namespace foos::sim {

// foos/sim_control's content; the bytes stay bytes so that the table checks them.
struct ControlMessage {
  std::string agent_id;
  uint8_t kind = 0;
  uint8_t role = 0;
  uint8_t side = lockstep::kNoSide;
  uint32_t period_ticks = 1;
  uint64_t tick = 0;
  uint32_t epoch = 0;  // an ack's: the epoch of its tick
  uint8_t action = 0;
  double x_m = 0, y_m = 0, vx_mps = 0, vy_mps = 0;
  bool ball_in_play = false;
  std::array<double, sim2d::kRods> rod_lateral_m{}, rod_angle_rad{};
};

// One frame of the simulated camera: rendered when its exposure ended, published once its
// latency has passed.
struct CapturedFrame {
  cv::Mat image;
  uint64_t frame_index = 0;
  double capture_time_s = 0;
  double exposure_s = 0;
};

struct SimTableConfig {
  int tick_steps = 10;             // physics steps per lockstep tick
  double motor_watchdog_s = 0.05;  // a side's rods hold after this long without motor commands
  std::optional<vision::SimCameraConfig> camera;  // the frames of this camera, if any
  bool serve_at_start = false;  // a ball in play at the start (else the referee serves)
  // A refereed match: a player's reset is refused from the start (else only while a referee
  // is registered, so an experiment's agent resets its episodes).
  bool refereed = false;
  // table_state is published on every state_ticks-th tick (the decision ticks: the players,
  // the referee and the Star-Kick learner read no other), carrying the events of the ticks in
  // between; rod_feedback goes out every tick.
  int state_ticks = 1;
};

class SimTable {
 public:
  // Throws std::invalid_argument for tick_steps or state_ticks below 1.
  SimTable(const sim2d::TableModel& model, const SimTableConfig& config);

  // Input that is not obeyed goes here with its reason; notable events (a new agent, a
  // reset) as log lines. Both may be left empty.
  std::function<void(const char* kind, const std::string& detail)> on_drop;
  std::function<void(const std::string& line)> on_log;

  // A side's motor commands (table frame, by role) answering (`tick`, `epoch`): the side's
  // control answered it. Commands of another epoch are stale (a run before this simulator's
  // resume: dropped as "stale", not obeyed); a tick ahead of the table is dropped as such.
  void on_motor(int side, const control::SideMotors& motors, uint64_t tick, uint32_t epoch);
  // The topic a message came on: registrations, unregistrations, pause and resume on
  // foos/sim_control, acks on their role's foos/lockstep_ack/<role> (docs/spec.md 5); a message
  // on the wrong one is dropped. Any: whichever fits (tests, in-process use).
  enum class Via { Any, SimControl, RefereeAck, SensorAck, PlayerAck };
  // A sim_control or lockstep_ack message (of this table). Any message but Unregister
  // registers its agent; an ack counts once and carries its action, refused when the ball
  // would be placed outside the field, not finite or faster than 20 m/s. An ack of another
  // epoch is stale: dropped, its action not taken. Each action only as its role allows
  // (lockstep::allowed): a referee serves and removes the ball and pauses, an observer pauses,
  // a player resets, a sensor only acks, a control and an observer do not ack; anything else is
  // dropped as "not allowed".
  void on_control(const ControlMessage& message, Via via = Via::Any);

  // The tick being published, answered and stepped (0 at the start).
  uint64_t tick() const { return tick_; }
  // The table run the ticks count in: 0 for a fresh table, the saved epoch + 1 after a resume
  // (docs/spec.md 5.2). Every sample the simulator publishes carries it, every answer echoes it.
  uint32_t epoch() const { return epoch_; }

  // Everything a restarted simulator needs to go on where this one was: its state file
  // (sim/state_file.h). Taken between ticks.
  struct Saved {
    uint32_t epoch = 0;
    uint64_t tick = 0;
    uint64_t model_seed = 0;  // the table's mechanical errors: a resume needs the same seed
    bool paused = false;
    uint64_t frame_index = 0;  // the simulated camera's next frame and when it falls due
    double next_frame_s = 0;
    sim2d::TableState state;
  };
  Saved saved() const;
  // Goes on from `saved` (taken by a simulator of the same table and seed) at its tick and
  // table state, under epoch saved.epoch + 1; the roster is kept (agents register again when
  // they see this simulator), the drives hold until the first motor commands, frames that were
  // rendered and not yet published are lost. Throws std::invalid_argument for another seed.
  void resume(const Saved& saved);
  // Whether a state file should be written after the tick just stepped: a goal was scored in
  // it (the score must survive a restart), or every_s of table time passed since the last
  // save() (0: only goals). saved_now() marks the save.
  bool save_due(double every_s) const;
  void saved_now() { saved_time_s_ = state_.time_s, goal_unsaved_ = false; }
  // Starts the current tick: whether its table_state is due (every state_ticks-th tick), the
  // events since the last table_state when it is, and the camera frames whose latency has
  // passed (tick_has_frames() says whether there are any, which a sensor must answer).
  struct TickStart {
    bool state_due = true;
    std::vector<sim2d::Event> events;  // empty unless state_due
    std::vector<CapturedFrame> frames;
  };
  TickStart begin_tick();
  bool tick_has_frames() const { return frames_this_tick_; }
  // Whether every agent that owes the current tick has answered it.
  bool answered() const { return roster_.answered(tick_, frames_this_tick_); }
  // Gives up on the agents that owe the current tick (a lockstep timeout): their ids.
  std::vector<std::string> give_up() { return roster_.give_up(tick_, frames_this_tick_); }
  // Ends the current tick: the drives' watchdog, then tick_steps physics steps (none while
  // paused), capturing frames as they fall due; the next tick becomes current.
  void end_tick();

  const sim2d::TableModel& model() const { return model_; }
  const sim2d::TableState& state() const { return state_; }
  const lockstep::Roster& roster() const { return roster_; }
  const sim2d::MotorInputs& motors() const { return motors_; }
  bool paused() const { return paused_; }
  const vision::SimCamera* camera() const { return camera_ ? &*camera_ : nullptr; }

 private:
  void drop(const char* kind, const std::string& detail) const;
  void log(const std::string& line) const;
  void reset_to(const ControlMessage& c);
  void capture();

  sim2d::TableModel model_;
  SimTableConfig config_;
  sim2d::TableState state_;
  sim2d::MotorInputs motors_;
  std::vector<sim2d::Event> events_;
  // The simulator waits for the controls (their motor command is the answer), the referee (its
  // ack) and the sensors (the vision service acks each tick with frames once it has published
  // what it saw); players answer their control, observers no one.
  lockstep::Roster roster_{
      {lockstep::Role::Control, lockstep::Role::Referee, lockstep::Role::Sensor}};
  uint64_t tick_ = 0;
  uint32_t epoch_ = 0;
  double saved_time_s_ = 0;    // table time of the last save
  bool goal_unsaved_ = false;  // a goal since the last save
  bool paused_ = false;
  std::optional<vision::SimCamera> camera_;
  std::deque<CapturedFrame> frames_;  // rendered, latency not yet passed
  double next_frame_s_ = 0;
  uint64_t frame_index_ = 0;
  bool frames_this_tick_ = false;
};

}  // namespace foos::sim

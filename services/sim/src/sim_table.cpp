#include "foos/sim/sim_table.h"

#include <cmath>
#include <stdexcept>

namespace foos::sim {

using lockstep::Action;
using lockstep::Kind;
using lockstep::Role;

namespace {

// A ball placed faster than this is refused (a sample no referee or experiment sends).
constexpr double kMaxPlacedSpeed_mps = 20.0;

const SimTableConfig& checked(const SimTableConfig& c) {
  if (c.tick_steps < 1)
    throw std::invalid_argument("SimTableConfig.tick_steps: must be >= 1, got " +
                                std::to_string(c.tick_steps));
  if (c.state_ticks < 1)
    throw std::invalid_argument("SimTableConfig.state_ticks: must be >= 1, got " +
                                std::to_string(c.state_ticks));
  return c;
}

// "a referee", "an observer".
const char* article(lockstep::Role role) {
  return role == lockstep::Role::Observer ? "an" : "a";
}

}  // namespace

SimTable::SimTable(const sim2d::TableModel& model, const SimTableConfig& config)
    : model_(model),
      config_(checked(config)),
      state_(sim2d::initial_state(model_)),
      motors_(config.motor_watchdog_s) {
  if (config_.camera) {
    camera_.emplace(*config_.camera, model_);
    next_frame_s_ = 1.0 / camera_->config().fps;
  }
  if (config_.serve_at_start) sim2d::place_ball(state_, 0.0, 0.0, 0.3, 1.0);
}

void SimTable::drop(const char* kind, const std::string& detail) const {
  if (on_drop) on_drop(kind, detail);
}

void SimTable::log(const std::string& line) const {
  if (on_log) on_log(line);
}

void SimTable::on_motor(int side, const control::SideMotors& motors, uint64_t tick,
                        uint32_t epoch) {
  if (epoch != epoch_)
    return drop("stale", "motor_command of side " + std::to_string(side) + " for epoch " +
                             std::to_string(epoch) + " tick " + std::to_string(tick) +
                             " (the table is at epoch " + std::to_string(epoch_) + ")");
  if (tick > tick_)
    return drop("ahead of the table", "motor_command of side " + std::to_string(side) +
                                          " for tick " + std::to_string(tick) + " > current " +
                                          std::to_string(tick_));
  motors_.set_side(side, motors, state_.time_s);
  roster_.answer_all(Role::Control, side, tick);
}

void SimTable::on_control(const ControlMessage& c, Via via) {
  const std::optional<Kind> kind = lockstep::kind_of(c.kind);
  if (!kind) return drop("unknown value", "sim_control kind " + std::to_string(c.kind) + " (0..4)");
  if (via == Via::SimControl && *kind == Kind::Ack)
    return drop("wrong topic", "an ack from " + c.agent_id +
                                   " on foos/sim_control: acks go on foos/lockstep_ack/<role>");
  const bool ack_topic = via == Via::RefereeAck || via == Via::SensorAck || via == Via::PlayerAck;
  if (ack_topic && *kind != Kind::Ack)
    return drop("wrong topic", "kind " + std::to_string(c.kind) + " from " + c.agent_id +
                                   " on an ack topic: only acks (2) go there");
  if (*kind == Kind::Unregister) {
    roster_.remove(c.agent_id);
    return;
  }
  const std::optional<Role> role = lockstep::role_of(c.role);
  if (!role) return drop("unknown value", "sim_control role " + std::to_string(c.role));
  const Role topic_role = via == Via::RefereeAck  ? Role::Referee
                          : via == Via::SensorAck ? Role::Sensor
                                                  : Role::Player;
  if (ack_topic && *role != topic_role)
    return drop("wrong topic", "an ack of " + c.agent_id + " as " + lockstep::to_string(*role) +
                                   " on foos/lockstep_ack/" + lockstep::to_string(topic_role));
  // An agent keeps the role it registered with: a message claiming another is refused.
  if (const lockstep::Agent* known = roster_.find(c.agent_id); known && known->role != *role)
    return drop("inconsistent", c.agent_id + " registered as " + lockstep::to_string(known->role) +
                                    ", now claims " + lockstep::to_string(*role));
  if ((*kind == Kind::Pause || *kind == Kind::Resume) && !lockstep::allowed(*role, *kind))
    return drop("not allowed", std::string(lockstep::to_string(*kind)) + " from " + c.agent_id +
                                   ", " + article(*role) + " " + lockstep::to_string(*role));
  // Any message of an agent registers it (the topic keeps only each agent's last message).
  if (roster_.add(c.agent_id, *role, c.side, c.period_ticks))
    log("agent " + c.agent_id + " registered");
  if (*kind == Kind::Pause) paused_ = true;
  if (*kind == Kind::Resume) paused_ = false;
  if (*kind != Kind::Ack) return;
  if (!lockstep::allowed(*role, Kind::Ack))
    return drop("not allowed", "an ack from " + c.agent_id + ", " + article(*role) + " " +
                                   lockstep::to_string(*role));
  if (c.epoch != epoch_)
    return drop("stale", "ack of " + c.agent_id + " for epoch " + std::to_string(c.epoch) +
                             " tick " + std::to_string(c.tick) + " (the table is at epoch " +
                             std::to_string(epoch_) + ")");
  switch (roster_.ack(c.agent_id, c.tick, tick_)) {
    case lockstep::AckResult::Future:  // an ack of a tick this simulator did not publish
      return drop("ahead of the table", "sim_control ack of tick " + std::to_string(c.tick) +
                                            " > current " + std::to_string(tick_));
    case lockstep::AckResult::Repeated:
    case lockstep::AckResult::Unknown:
      return;
    case lockstep::AckResult::Counted:
      break;
  }
  const std::optional<Action> action = lockstep::action_of(c.action);
  if (!action)
    return drop("unknown value",
                "sim_control action " + std::to_string(c.action) + " is unknown (0..3)");
  if (!lockstep::allowed(*role, *action))
    return drop("not allowed", std::string(lockstep::to_string(*action)) + " from " + c.agent_id +
                                   ", " + article(*role) + " " + lockstep::to_string(*role));
  // A refereed match is the referee's: a player's reset (an experiment's episode) would set
  // the ball and the score as that player likes.
  if (*action == Action::Reset && *role == Role::Player &&
      (config_.refereed || roster_.count(Role::Referee) > 0))
    return drop("not allowed", "reset from " + c.agent_id + ", a player, in a refereed match");
  const bool places_ball =
      *action == Action::PlaceBall || (*action == Action::Reset && c.ball_in_play);
  const double r = model_.ball_radius_m;
  if (places_ball &&
      (!(std::isfinite(c.x_m) && std::isfinite(c.y_m) && std::isfinite(c.vx_mps) &&
         std::isfinite(c.vy_mps)) ||
       std::abs(c.x_m) > model_.half_length_m - r || std::abs(c.y_m) > model_.half_width_m - r ||
       std::hypot(c.vx_mps, c.vy_mps) > kMaxPlacedSpeed_mps))
    return drop("out of range", "ball placed outside the field, not finite, or faster than 20 m/s");
  switch (*action) {
    case Action::None:
      break;
    case Action::PlaceBall:
      sim2d::place_ball(state_, c.x_m, c.y_m, c.vx_mps, c.vy_mps);
      break;
    case Action::RemoveBall:
      state_.ball.in_play = false;
      break;
    case Action::Reset:
      reset_to(c);
      break;
  }
}

// An experiment's reset: a fresh table (score 0, rods at rest and holding) in the given state.
// Table time and ticks go on, so agents and the recording keep one clock.
void SimTable::reset_to(const ControlMessage& c) {
  for (int r = 0; r < sim2d::kRods; ++r)
    if (!std::isfinite(c.rod_lateral_m[r]) || !std::isfinite(c.rod_angle_rad[r]))
      return drop("not finite", "reset with a non-finite position for " + sim2d::rod_id(r));
  const double t = state_.time_s;
  const uint64_t steps = state_.step_count;
  state_ = sim2d::initial_state(model_);
  state_.time_s = t;
  state_.step_count = steps;
  for (int r = 0; r < sim2d::kRods; ++r)
    sim2d::place_rod(model_, state_, r, c.rod_lateral_m[r], c.rod_angle_rad[r]);
  if (c.ball_in_play) sim2d::place_ball(state_, c.x_m, c.y_m, c.vx_mps, c.vy_mps);
  motors_.hold_all();
  // In the next table state, so that the agent knows its reset is in (its sim_control and the
  // table state are different topics, and its writer may not have matched us yet).
  events_.push_back({sim2d::EventType::Reset, t, -1, -1, -1, static_cast<double>(c.tick)});
  log("reset by " + c.agent_id);
}

SimTable::TickStart SimTable::begin_tick() {
  TickStart t;
  t.state_due = tick_ % static_cast<uint64_t>(config_.state_ticks) == 0;
  if (t.state_due) t.events.swap(events_);
  // The frames whose latency has passed: captured at least latency_s before now.
  while (!frames_.empty() &&
         frames_.front().capture_time_s + camera_->config().latency_s <= state_.time_s + 1e-9) {
    t.frames.push_back(std::move(frames_.front()));
    frames_.pop_front();
  }
  frames_this_tick_ = !t.frames.empty();
  return t;
}

void SimTable::end_tick() {
  if (!paused_) {
    // A motor driver's own watchdog: a side whose control went silent holds its rods.
    motors_.expire(state_.time_s);
    const size_t first_new = events_.size();
    for (int i = 0; i < config_.tick_steps; ++i) {
      sim2d::step(model_, state_, motors_.commands(), &events_);
      if (camera_ && state_.time_s >= next_frame_s_ - 1e-9) capture();
    }
    for (size_t i = first_new; i < events_.size(); ++i)
      goal_unsaved_ |= events_[i].type == sim2d::EventType::Goal;
  }
  ++tick_;
}

SimTable::Saved SimTable::saved() const {
  Saved s;
  s.epoch = epoch_;
  s.tick = tick_;
  s.model_seed = model_.seed;
  s.paused = paused_;
  s.frame_index = frame_index_;
  s.next_frame_s = next_frame_s_;
  s.state = state_;
  return s;
}

void SimTable::resume(const Saved& s) {
  if (s.model_seed != model_.seed)
    throw std::invalid_argument("the saved table has seed " + std::to_string(s.model_seed) +
                                ", this one " + std::to_string(model_.seed) +
                                " (its figures' mechanical errors differ)");
  epoch_ = s.epoch + 1;
  tick_ = s.tick;
  paused_ = s.paused;
  frame_index_ = s.frame_index;
  next_frame_s_ = s.next_frame_s;
  state_ = s.state;
  events_.clear();
  frames_.clear();
  motors_.hold_all();
  saved_time_s_ = state_.time_s;
  goal_unsaved_ = false;
  log("resumed at tick " + std::to_string(tick_) + ", table time " + std::to_string(state_.time_s) +
      " s, score " + std::to_string(state_.score[0]) + ":" + std::to_string(state_.score[1]) +
      ", as epoch " + std::to_string(epoch_));
}

bool SimTable::save_due(double every_s) const {
  return goal_unsaved_ || (every_s > 0 && state_.time_s - saved_time_s_ >= every_s - 1e-9);
}

// A frame whose exposure ends now.
void SimTable::capture() {
  cv::Mat image;  // a buffer of its own: it waits in frames_ while the next ones render
  camera_->render(state_, image);
  frames_.push_back({image, frame_index_++, state_.time_s, camera_->config().exposure_s});
  next_frame_s_ += 1.0 / camera_->config().fps;
}

}  // namespace foos::sim

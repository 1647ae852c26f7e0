#include "foos/learning/forward_pass.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "foos/control/players.h"
#include "foos/learning/policy_player.h"
#include "foos/sim2d/frames.h"

namespace foos::learning {

namespace {

constexpr double kPi = 3.14159265358979323846;
const std::string kOscillating = "oscillating";  // lesson 3's opponent
using State = ForwardPassTask::State;
using Signal = ForwardPassTask::Signal;

constexpr Signal kSignals[] = {Signal::OpponentTouch, Signal::OutOfPlay,    Signal::BallBehind,
                               Signal::AtReceiver,    Signal::LeftReceiver, Signal::Held,
                               Signal::BallAhead,     Signal::BallDead,     Signal::StepLimit};

}  // namespace

std::vector<ForwardPassTask::Transition> ForwardPassTask::transitions(const PassRewards& r) {
  return {
      {State::Start, Signal::OpponentTouch, State::Blocked, r.blocked},
      {State::Start, Signal::OutOfPlay, State::Lost, r.lost},
      {State::Start, Signal::BallBehind, State::Lost, r.lost},
      {State::Start, Signal::BallAhead, State::Passed, r.passed},
      {State::Start, Signal::StepLimit, State::Timeout, 0.0},
      {State::Passed, Signal::OpponentTouch, State::Blocked, r.blocked},
      {State::Passed, Signal::OutOfPlay, State::Lost, r.lost},
      {State::Passed, Signal::BallBehind, State::Lost, r.lost},
      {State::Passed, Signal::AtReceiver, State::Received, r.received},
      {State::Passed, Signal::BallDead, State::Lost, r.lost},
      {State::Passed, Signal::StepLimit, State::Timeout, 0.0},
      {State::Received, Signal::OutOfPlay, State::MissedCatch, r.missed_catch},
      {State::Received, Signal::LeftReceiver, State::MissedCatch, r.missed_catch},
      {State::Received, Signal::Held, State::Caught, r.caught},
      {State::Received, Signal::StepLimit, State::Timeout, 0.0},
  };
}

const char* ForwardPassTask::to_string(State s) {
  switch (s) {
    case State::Start:
      return "start";
    case State::Passed:
      return "passed";
    case State::Received:
      return "received";
    case State::Caught:
      return "caught";
    case State::Blocked:
      return "blocked";
    case State::MissedCatch:
      return "missed_catch";
    case State::Lost:
      return "lost";
    case State::Timeout:
      return "timeout";
  }
  return "?";
}

const char* ForwardPassTask::to_string(Signal s) {
  switch (s) {
    case Signal::OpponentTouch:
      return "opponent touches the ball";
    case Signal::OutOfPlay:
      return "ball out of play";
    case Signal::BallBehind:
      return "ball behind the passer";
    case Signal::AtReceiver:
      return "ball at the receiver";
    case Signal::LeftReceiver:
      return "ball left the receiver";
    case Signal::Held:
      return "held for the catch time";
    case Signal::BallAhead:
      return "ball ahead of the passer";
    case Signal::BallDead:
      return "ball dead between the rods";
    case Signal::StepLimit:
      return "step limit";
  }
  return "?";
}

bool ForwardPassTask::terminal(State s) {
  return s != State::Start && s != State::Passed && s != State::Received;
}

std::string ForwardPassTask::diagram(const PassRewards& rewards) {
  std::ostringstream o;
  o << "digraph forward_pass {\n  rankdir=LR;\n  node [shape=box, style=rounded];\n";
  for (State s : {State::Start, State::Passed, State::Received, State::Caught, State::Blocked,
                  State::MissedCatch, State::Lost, State::Timeout}) {
    o << "  " << to_string(s);
    if (s == State::Start)
      o << " [style=\"rounded,dotted\"]";
    else if (terminal(s))
      o << " [style=\"rounded,dashed\"]";
    o << ";\n";
  }
  for (const Transition& t : transitions(rewards)) {
    std::ostringstream reward;
    reward << (t.reward > 0 ? "+" : "") << t.reward;
    o << "  " << to_string(t.from) << " -> " << to_string(t.to) << " [label=\""
      << to_string(t.signal) << " (" << reward.str() << ")\"];\n";
  }
  o << "}\n";
  return o.str();
}

ForwardPassTask::ForwardPassTask(const sim2d::TableModel& model, const Config& config)
    : RodTask("ForwardPassTask", model, config.side, config.action_space, config.max_steps,
              config.decision_steps, {control::Role::Midfield, control::Role::Attack},
              ObservationLayout{{ObservedRod{false, control::Role::Midfield},
                                 ObservedRod{false, control::Role::Attack},
                                 ObservedRod{true, control::Role::Midfield}},
                                0}),
      config_(config),
      passer_(sim2d::rod_of(config.side, sim2d::Role::Midfield)),
      receiver_(sim2d::rod_of(config.side, sim2d::Role::Attack)),
      opponent_(sim2d::rod_of(1 - config.side, sim2d::Role::Midfield)),
      opponent_driven_(drive(opponent_)),
      lesson_(config.lesson),
      active_lesson_(config.lesson),
      opponent_geometry_(control::player_geometry(model_, 1 - config.side)),
      transitions_(transitions(config.rewards)) {
  for (const Transition& t : transitions_)
    if (!std::isfinite(t.reward))
      throw std::invalid_argument(std::string("ForwardPassTask: the reward for entering ") +
                                  to_string(t.to) + " must be finite");
  if (!(config.catch_hold_s > 0) || !(config.dead_time_s > 0) || config.dead_speed_mps < 0)
    throw std::invalid_argument(
        "ForwardPassTask: catch_hold_s and dead_time_s must be > 0, dead_speed_mps >= 0");
  if (config.opponent == "all")
    lesson4_ = {"oscillating", "tracking", "biased_random", "deceptive"};
  else
    lesson4_ = {config.opponent};
  for (const std::string& spec : lesson4_) opponent_policy(spec);  // throws for a bad spec
  set_discrete_power(config.discrete_power);
  set_lesson(config.lesson);
  active_lesson_ = lesson_;
}

std::unique_ptr<control::RodPolicy> ForwardPassTask::opponent_policy(
    const std::string& spec) const {
  return learning::player_registry().make_rod_policy(
      spec, {&model_, 1 - config_.side, sim2d::Role::Midfield});
}

void ForwardPassTask::set_lesson(int lesson) {
  if (lesson < 0 || lesson >= kLessons)
    throw std::invalid_argument("ForwardPassTask: lesson must be in 0.." +
                                std::to_string(kLessons - 1) + ", got " + std::to_string(lesson));
  lesson_ = lesson;
}

std::vector<std::string> ForwardPassTask::metric_names() const {
  return {"success",
          "blocked",
          "missed_catch",
          "lost",
          "timeout",
          "passes",
          "opponent",
          "ball_speed_after_catch_mps",
          "arrival_speed_mps",
          "missed_through",
          "caught_pinned",
          "passer_lateral_speed_mps",
          "passer_angular_speed_radps",
          "receiver_lateral_speed_mps",
          "receiver_angular_speed_radps"};
}

std::vector<double> ForwardPassTask::metrics() const {
  double opponent = -1;  // none or fixed; a paper policy's index in PaperPolicy's order; else 4
  for (int p = 0; p < 4; ++p)
    if (opponent_name_ == control::to_string(static_cast<control::PaperPolicy>(p))) opponent = p;
  if (opponent < 0 && opponent_name_ != "none" && opponent_name_ != "fixed") opponent = 4;
  const double n = std::max(physics_steps_, 1);
  return {double(fsm_ == State::Caught),
          double(fsm_ == State::Blocked),
          double(fsm_ == State::MissedCatch),
          double(fsm_ == State::Lost),
          double(fsm_ == State::Timeout),
          double(passes_),
          opponent,
          after_catch_steps_ > 0 ? ball_after_catch_sum_ / after_catch_steps_ : 0.0,
          arrival_speed_mps_,
          double(missed_through_),
          double(caught_pinned_),
          passer_lateral_sum_ / n,
          passer_angular_sum_ / n,
          receiver_lateral_sum_ / n,
          receiver_angular_sum_ / n};
}

void ForwardPassTask::place_opponent(double lateral_fraction, double angle_rad) {
  const int opp_side = 1 - config_.side;
  const double travel = model_.rods[opponent_].travel_m;
  sim2d::place_rod(model_, state_, opponent_,
                   sim2d::rod_value_to_table_frame(opp_side, lateral_fraction * travel),
                   sim2d::rod_value_to_table_frame(opp_side, angle_rad));
  reset_controller(opponent_driven_);
}

void ForwardPassTask::set_fixed_opponent(double lateral_fraction, double angle_rad) {
  policy_ = std::make_unique<control::FixedPolicy>(lateral_fraction, angle_rad);
  opponent_name_ = "fixed";
  place_opponent(lateral_fraction, angle_rad);
}

void ForwardPassTask::reset(uint64_t seed) {
  rng_.seed(seed);
  active_lesson_ = lesson_;
  state_ = sim2d::initial_state(model_);
  const double sign = sim2d::side_sign(config_.side);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Every rod that takes no part is raised horizontal, out of the ball's way.
  for (int r = 0; r < sim2d::kRods; ++r)
    if (r != passer_ && r != receiver_ && r != opponent_)
      sim2d::place_rod(model_, state_, r, 0.0, kPi / 2);
  // The passer pinned to its right (side-frame -y) bumper, hanging; the ball at rest in front
  // of its rightmost figure.
  const sim2d::RodModel& passer = model_.rods[passer_];
  sim2d::place_rod(model_, state_, passer_, sign * -passer.travel_m, 0.0);
  const int rightmost = config_.side == 0 ? 0 : passer.figure_count - 1;
  const double ball_y = state_.rods[passer_].lateral.position +
                        model_.figures[passer.first_figure + rightmost].y_on_rod_m;
  sim2d::place_ball(state_, passer.x_m + sign * (model_.ball_radius_m + 0.012), ball_y);
  // The receiver anywhere, at any angle between hanging and lifted.
  const sim2d::RodModel& receiver = model_.rods[receiver_];
  const double receiver_lateral = u(rng_) * receiver.travel_m, receiver_angle = u(rng_) * 0.8;
  sim2d::place_rod(model_, state_, receiver_, sign * receiver_lateral, sign * receiver_angle);
  // The opponent as the lesson has it, at its policy's start.
  switch (active_lesson_) {
    case 0:
      set_fixed_opponent(0.0, kPi / 2);
      opponent_name_ = "none";
      break;
    case 1: {
      // A figure right in the straight pass's lane (the ball's y in the opponent's frame).
      const control::RodGeometry& g =
          opponent_geometry_.own[static_cast<int>(sim2d::Role::Midfield)];
      const double lateral_m = control::lateral_to_cover(g, -sign * ball_y, 0.0);
      set_fixed_opponent(lateral_m / g.travel_m, 0.0);
      break;
    }
    case 2: {
      // "a random rotation in [0, 0.15] u [0.85, 1]", read as fractions of a full turn from
      // hanging: within +-0.3 pi (54 deg), where a figure blocks or presses the ball.
      const double lateral = u(rng_);
      set_fixed_opponent(lateral, 0.3 * kPi * u(rng_));
      break;
    }
    default: {
      const std::string& spec =
          active_lesson_ == 3
              ? kOscillating
              : lesson4_[std::uniform_int_distribution<size_t>(0, lesson4_.size() - 1)(rng_)];
      policy_ = opponent_policy(spec);
      policy_->reset(rng_());
      opponent_name_ = control::PlayerRegistry::name_of(spec);
      place_opponent(policy_->start_lateral(), 0.0);
    }
  }
  fsm_ = State::Start;
  received_at_s_ = 0;
  slow_since_s_ = -1;
  passes_ = 0;
  arrival_speed_mps_ = 0;
  missed_through_ = false;
  caught_pinned_ = false;
  passer_lateral_sum_ = passer_angular_sum_ = receiver_lateral_sum_ = receiver_angular_sum_ = 0;
  physics_steps_ = after_catch_steps_ = 0;
  ball_after_catch_sum_ = 0;
  start_episode();  // fresh controllers, the opponent's too: as place_opponent left it
}

void ForwardPassTask::set_pass_state(State s) {
  fsm_ = s;
  if (s == State::Received) received_at_s_ = state_.time_s;
}

bool ForwardPassTask::fire(Signal signal, double& reward) {
  for (const Transition& t : transitions_) {
    if (t.from != fsm_ || t.signal != signal) continue;
    fsm_ = t.to;
    reward += t.reward;
    if (t.to == State::Passed) ++passes_;
    if (t.to == State::Received) {
      received_at_s_ = state_.time_s;
      arrival_speed_mps_ = std::hypot(state_.ball.vx_mps, state_.ball.vy_mps);
    }
    if (t.to == State::Caught) {
      const sim2d::RodModel& r = model_.rods[receiver_];
      const int f = state_.ball.pinned_by;
      caught_pinned_ = f >= r.first_figure && f < r.first_figure + r.figure_count;
    }
    if (t.to == State::MissedCatch)
      missed_through_ = side_x(state_.ball.x_m) > side_x(model_.rods[receiver_].x_m);
    return true;
  }
  return false;
}

StepResult ForwardPassTask::step(const Action& action) {
  const std::vector<control::RodCommand> commands = side_commands(action);  // passer, receiver
  StepResult result;
  if (terminal(fsm_)) {  // stepped past its end: nothing more happens
    result.terminal = fsm_ != State::Timeout;
    result.truncated = fsm_ == State::Timeout;
    return result;
  }
  result.reward += start_decision(commands, action, config_.reward_shaping);
  const int opp_side = 1 - config_.side;
  // The opponent decides on the same 50 Hz beat and view as foos-opponent does.
  controller(opponent_driven_)
      .set_command(control::command_to_table_frame(
                       opp_side, policy_->decide(control::view_of(model_, state_, opp_side))),
                   state_.time_s);

  const double passer_x = side_x(model_.rods[passer_].x_m);
  const double receiver_x = side_x(model_.rods[receiver_].x_m);
  const double reach = model_.reach_x_m + config_.reach_margin_m;
  for (int i = 0; i < config_.decision_steps && !terminal(fsm_); ++i) {
    physics_step();
    ++physics_steps_;
    passer_lateral_sum_ += std::abs(state_.rods[passer_].lateral.velocity);
    passer_angular_sum_ += std::abs(state_.rods[passer_].rotary.velocity);
    receiver_lateral_sum_ += std::abs(state_.rods[receiver_].lateral.velocity);
    receiver_angular_sum_ += std::abs(state_.rods[receiver_].rotary.velocity);

    // What the physics shows, then the first signal the machine has a transition for.
    const sim2d::BallState& b = state_.ball;
    bool opponent_touch = false;
    for (const sim2d::Event& e : events())
      if (e.type == sim2d::EventType::Touch && e.rod == opponent_) opponent_touch = true;
    const double x = side_x(b.x_m);
    const bool at_receiver = b.in_play && std::abs(x - receiver_x) <= reach;
    const double speed = std::hypot(b.vx_mps, b.vy_mps);
    if (speed < config_.dead_speed_mps) {
      if (slow_since_s_ < 0) slow_since_s_ = state_.time_s;
    } else {
      slow_since_s_ = -1;
    }
    for (Signal s : kSignals) {
      bool present = false;
      switch (s) {
        case Signal::OpponentTouch:
          present = opponent_touch;
          break;
        case Signal::OutOfPlay:
          present = !b.in_play;
          break;
        case Signal::BallBehind:
          present = x < passer_x - reach;
          break;
        case Signal::AtReceiver:
          present = at_receiver;
          break;
        case Signal::LeftReceiver:
          present = !at_receiver;
          break;
        case Signal::Held:
          present = at_receiver && state_.time_s - received_at_s_ >= config_.catch_hold_s - 1e-9;
          break;
        case Signal::BallAhead:
          present = x > passer_x + reach;
          break;
        case Signal::BallDead:
          present = slow_since_s_ >= 0 && state_.time_s - slow_since_s_ >= config_.dead_time_s;
          break;
        case Signal::StepLimit:
          break;  // after the decision
      }
      if (present && fire(s, result.reward)) break;
    }
  }
  const bool step_limit = end_decision();
  // Shaping: the ball's stillness while the receiver holds it (and in the step that caught it).
  if (fsm_ == State::Received || fsm_ == State::Caught) {
    const double speed = std::hypot(state_.ball.vx_mps, state_.ball.vy_mps);
    ball_after_catch_sum_ += speed;
    ++after_catch_steps_;
    if (config_.reward_shaping) result.reward += stillness_reward(speed);
  }
  if (!terminal(fsm_) && step_limit) fire(Signal::StepLimit, result.reward);
  result.terminal = terminal(fsm_) && fsm_ != State::Timeout;
  result.truncated = fsm_ == State::Timeout;
  return result;
}

}  // namespace foos::learning

#include "foos/service/player_input.h"

#include <utility>

#include "foos/service/validate.h"

namespace foos::service {

void add_ball_options(CLI::App& app, std::string& ball, double& ball_wait_s) {
  app.add_option("--ball", ball, "truth (table_state) or vision (the tracker's foos/ball)")
      ->check(CLI::IsMember({"truth", "vision"}))
      ->capture_default_str();
  app.add_option("--ball-wait-s", ball_wait_s,
                 "with --ball vision, how long a decision waits for its tick's estimate")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

void add_wait_command_readers_option(CLI::App& app, int& readers) {
  app.add_option("--wait-command-readers", readers,
                 "register with the simulator only once this many readers of the rod commands "
                 "matched (its control, and a recorder: 2)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
}

bool registration_due(int matched_command_readers, int readers, int matched_sim_control_readers,
                      Announcer& announcer, bool& ready) {
  const bool was = ready;
  ready = matched_command_readers >= readers;
  if (!ready) return false;
  const bool due = announcer.due(matched_sim_control_readers);
  return due || !was;
}

bool command_readers_stalled(bool secured, bool ready, int matched, int wanted,
                             std::chrono::steady_clock::time_point start, std::string& what) {
  if (!secured || ready || wanted <= 0) return false;
  const double waited_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (waited_s < kCommandReadersTimeoutS) return false;
  what = "its rod commands matched " + std::to_string(matched) + " of " + std::to_string(wanted) +
         " readers in " + std::to_string(static_cast<int>(kCommandReadersTimeoutS)) +
         " s: exiting, to be started again with a new participant (DDS Security's discovery "
         "between two participants stalls now and then with Fast DDS 2.9.1: "
         "docs/threat-model.md)";
  return true;
}

PlayerInput::PlayerInput(bus::Participant& participant, const CommonOptions& common,
                         const std::string& ball, double ball_wait_s, std::mutex& mutex,
                         Decide decide)
    : decision_ticks_(common.decision_ticks),
      vision_(ball == "vision"),
      ball_wait_(ball_wait_s),
      mutex_(mutex),
      decide_(std::move(decide)),
      // Decides on the reader's own thread: one thread hand-off less on lockstep's critical path.
      // Only this table's valid samples (service::validate, in the bus guard).
      state_reader_(
          participant, bus::kTableStateTopic, [this](msg::TableState&& m) { on_state(m); }, false,
          checked<msg::TableState>(common.table_id)) {
  if (vision_)
    ball_reader_.emplace(
        participant, bus::kBallTopic, [this](msg::BallEstimate&& m) { on_ball(m); }, false,
        checked<msg::BallEstimate>(common.table_id));
}

void PlayerInput::on_state(const msg::TableState& in) {
  std::lock_guard lock(mutex_);
  if (stopped_) return;
  if (in.tick() % decision_ticks_ != 0) {
    // Its events go with the next decision tick's state (a reset, a touch between decisions).
    for (const msg::SimEvent& e : in.events())
      if (carried_.size() < kMaxEvents) carried_.push_back(e);
    return;
  }
  const msg::TableState* state = &in;
  msg::TableState merged;
  if (!carried_.empty()) {
    merged = in;
    merged.events().insert(merged.events().begin(), carried_.begin(), carried_.end());
    if (merged.events().size() > kMaxEvents) merged.events().resize(kMaxEvents);
    carried_.clear();
    state = &merged;
  }
  const msg::TableState& m = *state;
  if (vision_ && !(ball_ && ball_->tick() == m.tick() && ball_->epoch() == m.epoch())) {
    // The tracker's estimate of this tick is still on its way (or there is none: a real
    // camera's have tick 0, and then the latest is used at once).
    if (!ball_ || ball_->tick() != 0) {
      waiting_ = m;
      waiting_since_ = Clock::now();
      return;
    }
  }
  waiting_.reset();  // a later tick is decided: an earlier one waits no more
  decide_(m);
}

void PlayerInput::on_ball(const msg::BallEstimate& b) {
  std::lock_guard lock(mutex_);
  if (stopped_) return;
  ball_ = b;
  if (waiting_ && waiting_->tick() == b.tick() && waiting_->epoch() == b.epoch()) decide_waiting();
}

void PlayerInput::poll(Clock::time_point now) {
  if (waiting_ && now - waiting_since_ > ball_wait_) {
    ++ball_waits_timed_out_;
    decide_waiting();
  }
}

void PlayerInput::decide_waiting() {
  const msg::TableState m = std::move(*waiting_);
  waiting_.reset();
  decide_(m);
}

void PlayerInput::use_ball(control::PlayerView& view, const msg::BallEstimate* seen,
                           int side) const {
  if (!vision_) return;
  // Only the ball changes: the players' code is the same on truth and on vision.
  view.ball = seen ? control::ball_in_side_frame(true, seen->x_m(), seen->y_m(), seen->vx_mps(),
                                                 seen->vy_mps(), side)
                   : control::BallEstimate{};
}

std::string PlayerInput::waits_timed_out() const {
  if (!vision_) return {};
  return ", " + std::to_string(ball_waits_timed_out_) + " without their tick's ball estimate";
}

}  // namespace foos::service

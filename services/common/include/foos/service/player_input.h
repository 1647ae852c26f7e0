// What a player on DDS (foos-opponent, foos-agent) decides on: the decision ticks of its
// table's table_state, with the ball of table_state itself (--ball truth) or of the tracker's
// foos/ball (--ball vision, as a real table's players have it). With vision a decision tick
// waits for the estimate of the same tick, up to --ball-wait-s of wall time, and is then decided
// on the latest one; a real camera's estimates (tick 0) are used at once.
#pragma once

#include <foos.h>
#include <foosPubSubTypes.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "foos/bus/bus.h"
#include "foos/control/players.h"
#include "foos/service/announcer.h"
#include "foos/service/service.h"
#include "foos/sim2d/table_state.h"

namespace foos::service {

// --ball (truth or vision) and --ball-wait-s, PlayerInput's `ball` and `ball_wait_s`.
void add_ball_options(CLI::App& app, std::string& ball, double& ball_wait_s);
// --wait-command-readers: a player registers with the simulator (whose --wait-players holds
// the table until it has) only once this many readers of its rod commands matched: its control
// and a recorder, so that a lockstep table, which plays 200 decisions in a tenth of a second,
// does not start before the recorder hears the player (0: at once).
void add_wait_command_readers_option(CLI::App& app, int& readers);
// The player's registration is due: its command writer has `readers` matched readers, and
// `announcer` says it is time (or they just became enough). `ready` carries the last answer.
bool registration_due(int matched_command_readers, int readers, int matched_sim_control_readers,
                      Announcer& announcer, bool& ready);

// A secured player still short of its --wait-command-readers readers this long after its start
// gives up (exit 1, so that the launcher starts it again with a new participant): with DDS
// Security, Fast DDS 2.9.1 now and then never completes the discovery between two authenticated
// participants (in 2 of 10 secured match starts here a player's rod commands never reached
// its control, and a new writer of the same participant did not either). `what` goes to the
// log. True: give up now.
inline constexpr double kCommandReadersTimeoutS = 10.0;
bool command_readers_stalled(bool secured, bool ready, int matched, int wanted,
                             std::chrono::steady_clock::time_point start, std::string& what);

class PlayerInput {
 public:
  using Clock = std::chrono::steady_clock;
  // Called with `mutex` held, once per decision tick, in tick order, with the events of every
  // tick since the previous decision tick (the first 256, the IDL's bound).
  using Decide = std::function<void(const msg::TableState&)>;

  // Reads table_state (and with ball "vision" foos/ball) on `participant` at once: construct it
  // last, when everything `decide` uses exists. The readers' callbacks take `mutex`.
  PlayerInput(bus::Participant& participant, const CommonOptions& common, const std::string& ball,
              double ball_wait_s, std::mutex& mutex, Decide decide);

  bool vision() const { return vision_; }
  // "vision's ball estimate" or "true ball", for the logs.
  const char* ball_name() const { return vision_ ? "vision's ball estimate" : "true ball"; }

  // mutex held. From the main loop: decides a tick that has waited for its estimate for longer
  // than ball_wait_s, on the latest estimate.
  void poll(Clock::time_point now);
  // mutex held. Nothing more is decided (the player has said goodbye).
  void stop() { stopped_ = true; }

  // mutex held, in `decide`. The latest estimate when it sees the ball, else nullptr (always
  // nullptr with truth).
  const msg::BallEstimate* seen_ball() const {
    return vision_ && ball_ && !ball_->lost() ? &*ball_ : nullptr;
  }
  // With vision, the ball of `view` (side `side`'s) replaced by `seen`, or no ball when there is
  // none. With truth `view` is left as it is.
  void use_ball(control::PlayerView& view, const msg::BallEstimate* seen, int side) const;

  // For the last log line: ", N without their tick's ball estimate" with vision, else empty.
  std::string waits_timed_out() const;

 private:
  void on_state(const msg::TableState& m);
  void on_ball(const msg::BallEstimate& b);
  void decide_waiting();

  int decision_ticks_;
  bool vision_;
  std::chrono::duration<double> ball_wait_;
  std::mutex& mutex_;
  Decide decide_;
  bool stopped_ = false;
  std::optional<msg::BallEstimate> ball_;   // the latest estimate
  std::optional<msg::TableState> waiting_;  // a decision tick waiting for its estimate
  static constexpr size_t kMaxEvents = 256;
  std::vector<msg::SimEvent> carried_;  // events of the ticks since the last decision tick
  Clock::time_point waiting_since_;
  uint64_t ball_waits_timed_out_ = 0;
  // Last: no callback runs before the rest exists or after it is gone.
  bus::Reader<msg::TableState, msg::TableStatePubSubType> state_reader_;
  std::optional<bus::Reader<msg::BallEstimate, msg::BallEstimatePubSubType>> ball_reader_;
};

}  // namespace foos::service

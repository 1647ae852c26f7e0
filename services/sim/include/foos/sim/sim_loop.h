// foos-sim's clock without the bus: when the simulator may start, when it steps a tick and
// publishes the next, when it gives up on a silent agent, when it stops, and what lockstep
// cost. In lockstep a tick is stepped the moment its last answer is in (advance() after every
// input, on whichever thread took it) and the next published at once; in real time the caller
// steps each tick when the wall clock says so. The caller serializes the calls (foos-sim holds
// one mutex around the table and this loop) and does the publishing (the `publish` callback).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "foos/sim/sim_table.h"

namespace foos::sim {

// When foos-sim may start ticking: so many waited-for agents (controls, referees, sensors)
// and players registered and table_state readers matched, and every registered agent's own
// reader matched too (rod_feedback for controls, table_state for the others), or it would miss
// the first ticks of a volatile topic and lockstep would lose it.
struct StartConditions {
  int agents = 0;
  int players = 0;
  int readers = 0;
};
// "" once the table may start, else what it still lacks, for the log.
std::string waiting_for(const lockstep::Roster& roster, const StartConditions& conditions,
                        int table_state_readers, int rod_feedback_readers);

struct SimLoopConfig {
  bool lockstep = true;
  double lockstep_timeout_s = 1.0;  // wall time an agent may take to answer a tick
  double duration_s = 0;            // stop after this much table time (0: never)
  int decision_ticks = 2;           // for the statistics: decision ticks and the others
  // With SimLoop::on_save set: a state file after every goal and every save_every_s of table
  // time (0: after goals only).
  double save_every_s = 1.0;
  // The wall clock (tests give their own).
  std::function<std::chrono::steady_clock::time_point()> clock = std::chrono::steady_clock::now;
};

class SimLoop {
 public:
  using Clock = std::chrono::steady_clock;
  // `publish` writes the current tick's samples (frames, table state when due, feedback);
  // `log` takes the lines about lost agents. Throws std::invalid_argument for a timeout or a
  // duration that is not finite and positive (duration: not negative), or decision_ticks < 1.
  SimLoop(SimTable& table, const SimLoopConfig& config,
          std::function<void(const SimTable::TickStart&)> publish,
          std::function<void(const std::string&)> log);

  // Called between ticks when a save is due (SimTable::save_due), with what to save; the
  // tick it holds is the next to be published. Empty: nothing is saved.
  std::function<void(const SimTable::Saved&)> on_save;

  // Publishes the first tick.
  void start();
  // Lockstep, after every input: steps each answered tick and publishes the next, until a tick
  // is not answered yet, the run is over, or max_ticks were stepped. True when it stopped at
  // max_ticks with the next tick answered already (no agent is waited for: the table runs
  // free), so the caller calls again, and can notice a shutdown in between.
  bool advance(int max_ticks = kMaxTicksPerAdvance);
  // Lockstep, now and then: gives up on the agents that owe the current tick once it has been
  // out for longer than the timeout (they are logged), then advances; its result.
  bool poll();
  static constexpr int kMaxTicksPerAdvance = 64;
  // Real time: steps the current tick and, unless the run is over, publishes the next.
  void step();
  // No tick is stepped or published after this (a shutdown).
  void stop() { finished_ = true; }
  // The duration is reached, or stop() was called.
  bool finished() const { return finished_; }
  bool started() const { return started_; }
  // Ticks published (the last one may be unanswered when the run stops).
  uint64_t published_ticks() const { return published_; }
  // "lockstep: N ticks/s, M decision ticks/s; wait per decision tick median ... us p99 ... us
  // (n ...); per other tick ...": the wall time from a tick's samples being out to its last
  // answer.
  std::string summary(double wall_s) const;

 private:
  // Publishes the current tick; its wait starts once the samples are out.
  void publish();
  // Steps the current tick; false when the run is over with it.
  bool end_tick();

  SimTable& table_;
  SimLoopConfig config_;
  std::function<void(const SimTable::TickStart&)> publish_;
  std::function<void(const std::string&)> log_;
  bool started_ = false, finished_ = false;
  uint64_t published_ = 0;
  uint64_t first_tick_ = 0;  // the table's tick at start (a resumed table's is not 0)
  Clock::time_point published_at_;
  std::vector<double> decision_waits_us_, tick_waits_us_;
};

}  // namespace foos::sim

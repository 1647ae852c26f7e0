// When a service (re)sends its registration on foos/sim_control: at the first check, whenever
// the number of matched sim_control readers changes (a registration written before a reader
// matched is lost: the topic is volatile, and in lockstep the simulator or a control would run
// on without the service), and every `period` for late joiners.
#pragma once

#include <chrono>

namespace foos::service {

class Announcer {
 public:
  using Clock = std::chrono::steady_clock;
  explicit Announcer(Clock::duration period = std::chrono::seconds(2)) : period_(period) {}
  // True when the registration is due now; the caller then sends it.
  bool due(int matched_readers, Clock::time_point now = Clock::now()) {
    if (matched_readers == announced_to_ && now - last_ < period_) return false;
    announced_to_ = matched_readers;
    last_ = now;
    return true;
  }

 private:
  Clock::duration period_;
  int announced_to_ = -1;
  Clock::time_point last_{};
};

}  // namespace foos::service

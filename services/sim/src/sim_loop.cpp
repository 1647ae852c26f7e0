#include "foos/sim/sim_loop.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace foos::sim {

namespace {

const SimLoopConfig& checked(const SimLoopConfig& c) {
  if (!c.clock) throw std::invalid_argument("SimLoopConfig.clock: empty");
  if (!(std::isfinite(c.lockstep_timeout_s) && c.lockstep_timeout_s > 0))
    throw std::invalid_argument("SimLoopConfig.lockstep_timeout_s: must be > 0");
  if (!(std::isfinite(c.save_every_s) && c.save_every_s >= 0))
    throw std::invalid_argument("SimLoopConfig.save_every_s: must be >= 0");
  if (!(std::isfinite(c.duration_s) && c.duration_s >= 0))
    throw std::invalid_argument("SimLoopConfig.duration_s: must be >= 0");
  if (c.decision_ticks < 1)
    throw std::invalid_argument("SimLoopConfig.decision_ticks: must be >= 1");
  return c;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace

std::string waiting_for(const lockstep::Roster& roster, const StartConditions& c,
                        int table_state_readers, int rod_feedback_readers) {
  const int controls = roster.count(lockstep::Role::Control);
  const int others = static_cast<int>(roster.agents().size()) - controls;
  const int players = roster.count(lockstep::Role::Player);
  if (roster.waited_count() >= c.agents && players >= c.players &&
      table_state_readers >= c.readers && rod_feedback_readers >= controls &&
      table_state_readers >= others)
    return "";
  return std::to_string(roster.waited_count()) + " of " + std::to_string(c.agents) +
         " agents and " + std::to_string(players) + " of " + std::to_string(c.players) +
         " players registered, " + std::to_string(table_state_readers) + " of " +
         std::to_string(std::max(c.readers, others)) + " table_state readers and " +
         std::to_string(rod_feedback_readers) + " of " + std::to_string(controls) +
         " rod_feedback readers matched";
}

SimLoop::SimLoop(SimTable& table, const SimLoopConfig& config,
                 std::function<void(const SimTable::TickStart&)> publish,
                 std::function<void(const std::string&)> log)
    : table_(table), config_(checked(config)), publish_(std::move(publish)), log_(std::move(log)) {}

void SimLoop::publish() {
  const SimTable::TickStart start = table_.begin_tick();
  if (publish_) publish_(start);
  ++published_;
  published_at_ = config_.clock();
}

bool SimLoop::end_tick() {
  const double us =
      std::chrono::duration<double, std::micro>(config_.clock() - published_at_).count();
  const bool decision = table_.tick() % static_cast<uint64_t>(config_.decision_ticks) == 0;
  (decision ? decision_waits_us_ : tick_waits_us_).push_back(us);
  table_.end_tick();
  if (on_save && table_.save_due(config_.save_every_s)) {
    on_save(table_.saved());
    table_.saved_now();
  }
  if (config_.duration_s > 0 && table_.state().time_s >= config_.duration_s - 1e-9)
    finished_ = true;
  return !finished_;
}

void SimLoop::start() {
  if (started_ || finished_) return;
  started_ = true;
  first_tick_ = table_.tick();
  publish();
}

bool SimLoop::advance(int max_ticks) {
  if (!config_.lockstep) return false;
  for (int n = 0; started_ && !finished_ && table_.answered(); ++n) {
    if (n == max_ticks) return true;
    if (end_tick()) publish();
  }
  return false;
}

bool SimLoop::poll() {
  if (!config_.lockstep || !started_ || finished_) return false;
  const auto timeout = std::chrono::duration<double>(config_.lockstep_timeout_s);
  if (config_.clock() - published_at_ > timeout) {
    for (const std::string& id : table_.give_up())
      if (log_) {
        char s[64];
        std::snprintf(s, sizeof s, "%g", config_.lockstep_timeout_s);
        log_("agent " + id + " did not answer tick " + std::to_string(table_.tick()) + " in " + s +
             " s: no longer waiting for it");
      }
  }
  return advance();
}

void SimLoop::step() {
  if (!started_ || finished_) return;
  if (end_tick()) publish();
}

std::string SimLoop::summary(double wall_s) const {
  const double ticks = static_cast<double>(table_.tick() - first_tick_);
  char line[256];
  std::snprintf(line, sizeof line,
                "lockstep: %.0f ticks/s, %.0f decision ticks/s; wait per decision tick median "
                "%.1f us p99 %.1f us (n %zu); per other tick median %.1f us p99 %.1f us (n %zu)",
                ticks / wall_s, ticks / wall_s / config_.decision_ticks,
                percentile(decision_waits_us_, 0.5), percentile(decision_waits_us_, 0.99),
                decision_waits_us_.size(), percentile(tick_waits_us_, 0.5),
                percentile(tick_waits_us_, 0.99), tick_waits_us_.size());
  return line;
}

}  // namespace foos::sim

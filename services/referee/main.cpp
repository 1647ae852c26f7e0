// foos-referee: the match rules (sim2d::Match) on DDS. Serves the ball as on a real table,
// counts goals (the simulator's own count, so no goal is lost while the referee is down),
// re-serves a stuck ball, ends the match at first_to goals or the time limit, and publishes the
// match state. Its rules state is written atomically to --state-file on every change, so a
// restarted referee resumes the same match. In lockstep it answers every decision tick. The
// rules' per-tick logic is referee::Referee; this file binds it to the topics.
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "foos/bus/bus.h"
#include "foos/config/files.h"
#include "foos/referee/referee.h"
#include "foos/service/announcer.h"
#include "foos/service/convert.h"
#include "foos/service/heartbeat.h"
#include "foos/service/service.h"
#include "foos/service/validate.h"
#include "foos/sim2d/match.h"

using namespace foos;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kName = "foos-referee";

struct Options {
  service::CommonOptions common;
  std::string rules_file;  // YAML with a match: map; flags below override it
  int first_to = -1;
  double time_limit_s = -1;
  std::string state_file;  // default: out/referee-<table id>.state
  double status_every_s = 1.0;
  bool fresh = false;  // ignore a saved state
};

std::optional<std::string> read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::optional<sim2d::MatchSnapshot> saved_match(const Options& o, const std::string& file) {
  if (o.fresh) return std::nullopt;
  const std::optional<std::string> saved = read_file(file);
  if (!saved || saved->empty()) return std::nullopt;
  try {
    return sim2d::decode_match_snapshot(*saved);
  } catch (const std::invalid_argument& e) {
    // Another version's or a damaged file: a restart loop would not mend it.
    service::log(kName, file + ": cannot resume from it (" + e.what() + "): a new match");
    return std::nullopt;
  }
}

std::string state_file_of(const Options& o) {
  return o.state_file.empty() ? "out/referee-" + o.common.table_id + ".state" : o.state_file;
}

class RefereeService {
 public:
  explicit RefereeService(const Options& o)
      : o_(o),
        state_file_(state_file_of(o)),
        saved_(saved_match(o, state_file_)),
        referee_(model_, load_rules(o), o.common.decision_ticks, saved_),
        participant_(kName, o.common.dds_profile),
        match_writer_(participant_, bus::kMatchTopic),
        control_writer_(participant_, bus::kSimControlTopic),
        ack_writer_(participant_, bus::kRefereeAckTopic),
        // Each state is refereed on the reader's thread the moment it arrives, so that the
        // ack goes out without a hand-off to another thread (on lockstep's critical path).
        // Only this table's valid states (service::validate, in the bus guard): one with a
        // non-finite number is refused there, neither refereed nor answered.
        state_reader_(
            participant_, bus::kTableStateTopic,
            [this](msg::TableState&& m) {
              std::lock_guard lock(mutex_);
              on_state(m);
            },
            false, service::checked<msg::TableState>(o.common.table_id)) {
    if (auto dir = std::filesystem::path(state_file_).parent_path(); !dir.empty())
      std::filesystem::create_directories(dir);
    if (saved_)
      service::log(kName, "resumed the match from " + state_file_ + ": " + referee_.score_text() +
                              ", phase " + sim2d::to_string(referee_.match().phase()));
  }

  static sim2d::MatchRules load_rules(const Options& o) {
    sim2d::MatchRules r =
        o.rules_file.empty() ? sim2d::MatchRules{} : sim2d::load_match_rules(o.rules_file);
    if (o.first_to >= 0) r.first_to = o.first_to;
    if (o.time_limit_s >= 0) r.time_limit_s = o.time_limit_s;
    r.seed = o.common.seed;
    sim2d::validate(r);
    return r;
  }

  int run() {
    service::log(kName, "table " + o_.common.table_id + ": first to " +
                            std::to_string(referee_.rules().first_to) + ", " +
                            std::to_string(referee_.rules().time_limit_s) + " s");
    // A restarted referee the simulator never registered was seen to stall a lockstep match.
    service::Announcer announcer;
    const auto start = std::chrono::steady_clock::now();
    bool heard_table = false;
    std::unique_lock lock(mutex_);
    while (!ended_ && !bus::Shutdown::requested()) {
      heard_table |= state_reader_.matched() > 0;
      // Secured, a referee that hears no table for 10 s gives up (exit 1: the launcher starts
      // it again with a new participant): Fast DDS 2.9.1 now and then never completes the
      // discovery between two authenticated participants (docs/threat-model.md).
      if (participant_.secured() && !heard_table &&
          std::chrono::steady_clock::now() - start > std::chrono::seconds(10)) {
        service::log(kName,
                     "no table_state writer matched in 10 s: exiting, to be started again with "
                     "a new participant (DDS Security's discovery between two participants "
                     "stalls now and then with Fast DDS 2.9.1: docs/threat-model.md)");
        return 1;
      }
      if (announcer.due(control_writer_.matched())) register_with_sim();
      ended_cv_.wait_for(lock, std::chrono::milliseconds(200));
      heartbeat_.beat(last_time_s_, drops_);
    }
    heartbeat_.beat(last_time_s_, drops_, 0, /*now=*/true);
    if (!ended_) return 0;
    // Still registered: in lockstep the table holds at the next decision tick, which no referee
    // answers, until the cluster stops it (foos up stops every process once this one ends), so
    // the recording ends with the match. Unregistered, the table went on without a referee
    // until stopped: 22 s of table time after the final whistle at 2,200 decision ticks/s. A
    // table left running would give up on the referee after --lockstep-timeout-s.
    lock.unlock();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let the last samples out
    return 0;
  }

 private:
  msg::SimControl base() const {
    return service::registration(o_.common.table_id, kName, lockstep::Role::Referee, 255,
                                 o_.common.decision_ticks);
  }

  void register_with_sim() { control_writer_.write(base()); }

  // The tick refereed, with the action the simulator must take (on foos/lockstep_ack/referee).
  void ack(uint64_t tick, uint32_t epoch, const sim2d::Action& a) {
    msg::SimControl c = base();
    c.kind(static_cast<uint8_t>(lockstep::Kind::Ack));
    c.tick(tick);
    c.epoch(epoch);
    c.action(static_cast<uint8_t>(a.kind));
    c.x_m(a.x_m);
    c.y_m(a.y_m);
    c.vx_mps(a.vx_mps);
    c.vy_mps(a.vy_mps);
    ack_writer_.write(c);
  }

  // mutex_ held.
  void on_state(const msg::TableState& m) {
    if (ended_) return;
    drops_.received();
    last_time_s_ = m.time_s();
    const referee::Decision d =
        referee_.on_state(m.tick(), m.epoch(), service::from_msg(model_, m), service::events_of(m));
    if (d.decided) {
      // Saved before anyone hears of it: the simulator acting on the action or a reader of
      // the log ("goal home (1:0)"). A referee killed after saying so restarts with it.
      if (d.changed || d.ended) save_and_publish(m.time_s());
      ack(d.tick, d.epoch, d.action);
    }
    for (const std::string& line : d.lines) service::log(kName, line);
    const double since = std::chrono::duration<double>(Clock::now() - last_status_).count();
    if (d.decided && since >= o_.status_every_s) {
      char line[160];
      std::snprintf(line, sizeof line, "t = %7.2f s   %s   %-9s %6.0f ticks/s", m.time_s(),
                    referee_.score_text().c_str(), sim2d::to_string(referee_.match().phase()),
                    m.tick() >= status_tick_ ? (m.tick() - status_tick_) / since : 0.0);
      service::log(kName, line);
      last_status_ = Clock::now();
      status_tick_ = m.tick();
    }
    if (d.ended) {
      service::log(kName, "final score: " + referee_.score_text() + " (" +
                              sim2d::to_string(referee_.match().snapshot().end_reason) + ", " +
                              std::to_string(m.time_s()) + " s of play)");
      service::log(kName, "published " + std::to_string(seq_) + " match states; " +
                              std::to_string(drops_.dropped_count()) +
                              " table states not refereed");
      std::filesystem::remove(state_file_);  // the next match starts afresh
      ended_ = true;
      ended_cv_.notify_one();
    }
  }

  void save_and_publish(double t) {
    const sim2d::Match& match = referee_.match();
    const std::string blob = sim2d::encode(match.snapshot());
    config::write_file_atomically(state_file_, blob);
    msg::MatchState m;
    m.table_id(o_.common.table_id);
    m.seq(++seq_);
    m.phase(static_cast<uint8_t>(match.phase()));
    m.score()[0] = match.score()[0];
    m.score()[1] = match.score()[1];
    m.time_s(t);
    m.time_limit_s(referee_.rules().time_limit_s);
    m.first_to(referee_.rules().first_to);
    m.serves(static_cast<uint32_t>(match.snapshot().serves));
    m.stuck_reserves(static_cast<uint32_t>(match.snapshot().stuck_reserves));
    if (!match.events().empty()) m.last_event(sim2d::describe(match.events().back()));
    m.state_blob(blob);
    match_writer_.write(m);
  }

  Options o_;
  sim2d::TableModel model_ = service::load_model(o_.common);
  std::string state_file_;
  std::optional<sim2d::MatchSnapshot> saved_;  // the match the state file held, if any
  referee::Referee referee_;                   // mutex_
  uint64_t seq_ = 0;
  bool ended_ = false;  // mutex_
  Clock::time_point last_status_ = Clock::now();
  uint64_t status_tick_ = 0;
  bus::Participant participant_;
  bus::Writer<msg::MatchState, msg::MatchStatePubSubType> match_writer_;
  bus::Writer<msg::SimControl, msg::SimControlPubSubType> control_writer_;
  bus::Writer<msg::SimControl, msg::SimControlPubSubType> ack_writer_;
  service::DropCounter drops_{kName};
  service::DiagnosticsHeartbeat heartbeat_{participant_, o_.common.table_id, kName};
  double last_time_s_ = 0;  // mutex_
  std::mutex mutex_;
  std::condition_variable ended_cv_;
  // Last: no callback runs before the rest exists or after it is gone.
  bus::Reader<msg::TableState, msg::TableStatePubSubType> state_reader_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"foos-referee: serves, counts goals, ends the match"};
  Options o;
  service::add_common_options(app, o.common);
  app.add_option("--rules", o.rules_file, "YAML file with a match: map (see sim2d/match.h)");
  app.add_option("--first-to", o.first_to, "goals that win (0: no limit)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--time-limit-s", o.time_limit_s, "table time of the match (0: no limit)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--state-file", o.state_file, "where the rules state is kept for a restart");
  app.add_option("--status-every-s", o.status_every_s, "wall time between status lines")
      ->check(CLI::PositiveNumber);
  app.add_flag("--fresh", o.fresh, "start a new match even if a saved state exists");
  return service::run_service(kName, argc, argv, app, [&] { return RefereeService(o).run(); });
}

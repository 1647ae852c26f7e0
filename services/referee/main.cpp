// foos-referee: the match rules (sim2d::Match) on DDS. Serves the ball as on a real table,
// counts goals (the simulator's own count, so no goal is lost while the referee is down),
// re-serves a stuck ball, ends the match at first_to goals or the time limit, and publishes the
// match state. Its rules state is written atomically to --state-file on every change, so a
// restarted referee resumes the same match. In lockstep it answers every decision tick.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "foos/bus/bus.h"
#include "foos/service/announcer.h"
#include "foos/service/convert.h"
#include "foos/service/service.h"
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

// Write to a temporary file in the same folder, then rename over: a crash leaves either the
// old state or the new one, never half of one.
void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

class Referee {
 public:
  explicit Referee(const Options& o)
      : o_(o),
        model_(service::load_model(o.common)),
        rules_(load_rules(o)),
        match_(rules_),
        participant_(kName, o.common.dds_profile),
        match_writer_(participant_, bus::kMatchTopic),
        control_writer_(participant_, bus::kSimControlTopic),
        state_reader_(participant_, bus::kTableStateTopic,
                      [this](msg::TableState&& m) { states_.push(std::move(m)); }) {
    state_file_ =
        o.state_file.empty() ? "out/referee-" + o.common.table_id + ".state" : o.state_file;
    if (auto dir = std::filesystem::path(state_file_).parent_path(); !dir.empty())
      std::filesystem::create_directories(dir);
    if (!o.fresh)
      if (auto saved = read_file(state_file_); saved && !saved->empty()) {
        match_ = sim2d::Match(rules_, sim2d::decode_match_snapshot(*saved));
        resumed_ = true;
        service::log(kName, "resumed the match from " + state_file_ + ": " + score_text() +
                                ", phase " + sim2d::to_string(match_.phase()));
      }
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
                            std::to_string(rules_.first_to) + ", " +
                            std::to_string(rules_.time_limit_s) + " s");
    auto last_status = Clock::now();
    uint64_t ticks = 0, last_ticks = 0;
    std::vector<sim2d::Event> events;
    // A restarted referee the simulator never registered was seen to stall a lockstep match.
    service::Announcer announcer;
    while (!bus::Shutdown::requested()) {
      if (announcer.due(control_writer_.matched())) ack(UINT64_MAX, {});  // register
      msg::TableState m;
      if (!states_.pop(m, std::chrono::milliseconds(200))) continue;
      if (m.table_id() != o_.common.table_id) continue;
      // A saved state younger than the simulator's clock is another run's (an aborted match
      // whose simulator was restarted too): start afresh.
      if (resumed_ && m.time_s() + 1e-9 < match_.snapshot().phase_start_s) {
        service::log(kName, "the saved state is from another run (table time " +
                                std::to_string(m.time_s()) + " s < " +
                                std::to_string(match_.snapshot().phase_start_s) +
                                " s): a new match");
        match_ = sim2d::Match(rules_);
      }
      resumed_ = false;
      ++ticks;
      for (const sim2d::Event& e : service::events_of(m)) events.push_back(e);
      if (m.tick() % o_.common.decision_ticks != 0) continue;
      const sim2d::TableState state = service::from_msg(model_, m);
      const size_t before = match_.events().size();
      const sim2d::MatchPhase phase = match_.phase();
      const sim2d::Action action = match_.update(model_, state, events);
      events.clear();
      // Saved before anyone hears of it: the simulator acting on the action or a reader of
      // the log ("goal home (1:0)"). A referee killed after saying so restarts with it.
      if (match_.events().size() != before || match_.phase() != phase ||
          action.kind != sim2d::Action::Kind::None)
        save_and_publish(m.time_s());
      ack(m.tick(), action);
      for (size_t i = before; i < match_.events().size(); ++i)
        service::log(kName, sim2d::describe(match_.events()[i]));
      const double since = std::chrono::duration<double>(Clock::now() - last_status).count();
      if (since >= o_.status_every_s) {
        char line[160];
        std::snprintf(line, sizeof line, "t = %7.2f s   %s   %-9s %6.0f ticks/s", m.time_s(),
                      score_text().c_str(), sim2d::to_string(match_.phase()),
                      (ticks - last_ticks) / since);
        service::log(kName, line);
        last_status = Clock::now();
        last_ticks = ticks;
      }
      if (match_.ended()) {
        save_and_publish(m.time_s());
        service::log(kName, "final score: " + score_text() + " (" +
                                sim2d::to_string(match_.snapshot().end_reason) + ", " +
                                std::to_string(m.time_s()) + " s of play)");
        service::log(kName, "published " + std::to_string(seq_) + " match states");
        std::filesystem::remove(state_file_);  // the next match starts afresh
        // Stay registered no longer: the simulator must not wait for a referee that is gone.
        msg::SimControl bye = base();
        bye.kind(static_cast<uint8_t>(lockstep::Kind::Unregister));
        control_writer_.write(bye);
        std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let the last samples out
        return 0;
      }
    }
    return 0;
  }

 private:
  msg::SimControl base() const {
    return service::registration(o_.common.table_id, kName, lockstep::Role::Referee, 255,
                                 o_.common.decision_ticks);
  }

  void ack(uint64_t tick, const sim2d::Action& a) {
    msg::SimControl c = base();
    c.kind(
        static_cast<uint8_t>(tick == UINT64_MAX ? lockstep::Kind::Register : lockstep::Kind::Ack));
    c.tick(tick == UINT64_MAX ? 0 : tick);
    c.action(static_cast<uint8_t>(a.kind));
    c.x_m(a.x_m);
    c.y_m(a.y_m);
    c.vx_mps(a.vx_mps);
    c.vy_mps(a.vy_mps);
    control_writer_.write(c);
  }

  std::string score_text() const {
    return "home " + std::to_string(match_.score()[0]) + " : " + std::to_string(match_.score()[1]) +
           " away";
  }

  void save_and_publish(double t) {
    const std::string blob = sim2d::encode(match_.snapshot());
    write_atomically(state_file_, blob);
    msg::MatchState m;
    m.table_id(o_.common.table_id);
    m.seq(++seq_);
    m.phase(static_cast<uint8_t>(match_.phase()));
    m.score()[0] = match_.score()[0];
    m.score()[1] = match_.score()[1];
    m.time_s(t);
    m.time_limit_s(rules_.time_limit_s);
    m.first_to(rules_.first_to);
    m.serves(static_cast<uint32_t>(match_.snapshot().serves));
    m.stuck_reserves(static_cast<uint32_t>(match_.snapshot().stuck_reserves));
    if (!match_.events().empty()) m.last_event(sim2d::describe(match_.events().back()));
    m.state_blob(blob);
    match_writer_.write(m);
  }

  Options o_;
  sim2d::TableModel model_;
  sim2d::MatchRules rules_;
  sim2d::Match match_;
  std::string state_file_;
  bool resumed_ = false;  // restored from the state file, not yet checked against the table
  uint64_t seq_ = 0;
  bus::Participant participant_;
  bus::Writer<msg::MatchState, msg::MatchStatePubSubType> match_writer_;
  bus::Writer<msg::SimControl, msg::SimControlPubSubType> control_writer_;
  bus::Mailbox<msg::TableState> states_;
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
  return service::run_service(kName, argc, argv, app, [&] { return Referee(o).run(); });
}

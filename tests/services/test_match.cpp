// Whole matches as the main job runs them: `foos up deploy/clusters/match.yaml`, every service its
// own process on DDS (a private domain per test).
#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <regex>
#include <set>

#include "child_process.h"
#include "foos/bus/bus.h"
#include "foos/lockstep/roster.h"
#include "foos/recording/recording.h"
#include "foosPubSubTypes.h"

namespace foos {
namespace {

using namespace std::chrono_literals;
using testing::bin;
using testing::ChildProcess;
using testing::eventually;

// The first number after `prefix` in `text` (the last occurrence), or -1.
long long number_after(const std::string& text, const std::string& prefix) {
  const size_t at = text.rfind(prefix);
  if (at == std::string::npos) return -1;
  return std::atoll(text.c_str() + at + prefix.size());
}

class Match : public ::testing::Test {
 protected:
  void SetUp() override { out_ = testing::fresh_test_folder("match"); }
  // foos up of deploy/clusters/<cluster> with the test's folder, table id and `sets`.
  std::vector<std::string> up(const std::vector<std::string>& sets,
                              const std::string& cluster = "match.yaml") {
    std::vector<std::string> argv = {
        bin("foos"), "up",          std::string(FOOS_SOURCE_DIR) + "/deploy/clusters/" + cluster,
        "--set",     "OUT=" + out_, "--set",
        "TABLE_ID=t"};
    for (const auto& s : sets) argv.push_back("--set"), argv.push_back(s);
    return argv;
  }
  std::string out_;
};

TEST_F(Match, LockstepMatchEndsWithGoalsAndTheRecordingHoldsEverySample) {
  ChildProcess cluster(up({"FIRST_TO=2", "TIME_LIMIT_S=150"}), out_ + "/up.log");
  ASSERT_EQ(cluster.wait(120s), 0) << cluster.output();
  const std::string log = cluster.output();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m, std::regex("final score: home (\\d+) : (\\d+) away")))
      << log;
  const int goals = std::stoi(m[1]) + std::stoi(m[2]);
  // Strong against weak scores about 2 goals a minute in-process (control/PLAYERS.md): in
  // 150 s at least one goal.
  EXPECT_GE(goals, 1) << log;

  // What each publisher says it published, against what the recorder holds.
  const long long ticks = number_after(log, "s after ");
  ASSERT_GT(ticks, 0) << log;
  const long long states = number_after(log, "ticks, ");  // "... after N ticks, M table states"
  ASSERT_GT(states, 0) << log;
  std::map<std::string, long long> published = {
      {"foos/table_state", states},
      {"foos/rod_feedback", ticks},
      {"foos/home/rod_command", number_after(log, "foos-opponent.home: stopped after ")},
      {"foos/away/rod_command", number_after(log, "foos-opponent.away: stopped after ")},
      {"foos/home/motor_command", number_after(log, "foos-control.home: stopped; published ")},
      {"foos/away/motor_command", number_after(log, "foos-control.away: stopped; published ")},
      {"foos/match", number_after(log, "foos-referee: published ")},
  };
  std::map<std::string, long long> recorded;
  recording::RecordingReader reader(out_ + "/match-t.rec");
  for (recording::Sample s; reader.next(s);) ++recorded[s.topic];
  EXPECT_EQ(reader.end(), recording::RecordingReader::End::kClean) << reader.problem();
  for (const auto& [topic, n] : published) {
    EXPECT_GT(n, 0) << topic;
    EXPECT_EQ(recorded[topic], n) << topic;
  }
}

TEST_F(Match, KilledRefereeIsRestartedAndTheScoreIsKept) {
  ChildProcess cluster(up({"FIRST_TO=0", "TIME_LIMIT_S=900"}), out_ + "/up.log");
  // Wait for a goal, then kill -9 the referee; three times, each restarted referee killed once
  // it has refereed again. Over Fast DDS 2.9.1's shared memory a restarted process often never
  // heard its topics again (at the 3rd or 5th kill of a match), and before the 3 s lease a dead
  // referee held the table state's history for 20 s: both stalled the match.
  std::string log;
  int home_at_kill = -1, away_at_kill = -1;
  ASSERT_TRUE(eventually(
      [&] {
        log = cluster.output();
        std::smatch m;
        if (!std::regex_search(log, m, std::regex("goal (home|away) \\((\\d+):(\\d+)\\)")))
          return false;
        home_at_kill = std::stoi(m[2]), away_at_kill = std::stoi(m[3]);
        return true;
      },
      90s))
      << log;
  constexpr int kKills = 3;
  // The launcher restarts it; it resumes with the score the table kept and referees again: a
  // status line at full speed after it resumed (a deaf referee's table goes on without it, and
  // one that hears only now and then, a table waiting on a dead reader, reports a few ticks/s).
  const std::regex refereeing("\\[referee +\\] foos-referee: t = .* ([0-9]+) ticks/s");
  for (int k = 1; k <= kKills; ++k) {
    const long long pid = number_after(log, "referee: started, pid ");
    ASSERT_GT(pid, 0) << log;
    ASSERT_EQ(::kill(static_cast<pid_t>(pid), SIGKILL), 0);
    ASSERT_TRUE(eventually(
        [&] {
          log = cluster.output();
          size_t at = 0;
          for (int i = 0; i < k; ++i) {
            at = log.find("resumed the match", at);
            if (at == std::string::npos) return false;
            ++at;
          }
          const std::string after = log.substr(at);
          for (std::sregex_iterator m(after.begin(), after.end(), refereeing), end; m != end; ++m)
            if (std::stoi((*m)[1]) >= 50) return true;
          return false;
        },
        30s))
        << "restart " << k << " did not referee:\n"
        << log;
  }
  // 900 s of table time, enough for three kills and restarts at 1,400 decision ticks/s (a
  // table whose referee is down runs on faster): the whole test took about 30 s.
  ASSERT_EQ(cluster.wait(300s), 0) << cluster.output();
  log = cluster.output();
  std::smatch resumed, final_score;
  ASSERT_TRUE(std::regex_search(
      log, resumed, std::regex("resumed the match from [^:]*: home (\\d+) : (\\d+) away")));
  ASSERT_TRUE(
      std::regex_search(log, final_score, std::regex("final score: home (\\d+) : (\\d+) away")));
  // No goal lost: the score at the first restart is at least the one before the first kill, and
  // the final one at least that.
  EXPECT_GE(std::stoi(resumed[1]), home_at_kill);
  EXPECT_GE(std::stoi(resumed[2]), away_at_kill);
  EXPECT_GE(std::stoi(final_score[1]), std::stoi(resumed[1]));
  EXPECT_GE(std::stoi(final_score[2]), std::stoi(resumed[2]));
  EXPECT_TRUE(std::regex_search(
      log, std::regex("  referee +pid \\d+ .* restarts " + std::to_string(kKills) + " ")))
      << log;
  EXPECT_EQ(log.find("writes failed so far"), std::string::npos) << log;
}

// kill -9 of foos-sim mid-match: the launcher restarts it, it resumes from its state file at
// the saved tick, time and score under epoch 1 (saved after every goal, so no goal is lost and
// none counted twice), the controls, players and referee follow the new epoch, and the match
// ends with the referee's count; the recording shows both table runs.
TEST_F(Match, KilledSimulatorResumesAtItsSavedTimeAndScore) {
  ChildProcess cluster(up({"FIRST_TO=3", "TIME_LIMIT_S=900"}), out_ + "/up.log");
  std::string log;
  const std::regex goal("foos-referee: ([0-9.]+) s goal (home|away) \\((\\d+):(\\d+)\\)");
  ASSERT_TRUE(eventually([&] { return std::regex_search(log = cluster.output(), goal); }, 90s))
      << log;
  const long long pid = number_after(log, "sim: started, pid ");
  ASSERT_GT(pid, 0) << log;
  ASSERT_EQ(::kill(static_cast<pid_t>(pid), SIGKILL), 0);
  ASSERT_EQ(cluster.wait(180s), 0) << cluster.output();
  log = cluster.output();
  // The score the referee had counted when the simulator died: its last goal line before the
  // simulator's resume line.
  const size_t resumed_at = log.find("foos-sim: resumed at tick");
  ASSERT_NE(resumed_at, std::string::npos) << log;
  const std::string before = log.substr(0, resumed_at);
  std::smatch m, last_goal;
  for (auto it = std::sregex_iterator(before.begin(), before.end(), goal);
       it != std::sregex_iterator(); ++it)
    last_goal = *it;
  ASSERT_FALSE(last_goal.empty()) << log;
  const std::string after = log.substr(resumed_at);
  ASSERT_TRUE(std::regex_search(after, m,
                                std::regex("resumed at tick (\\d+), table time ([0-9.]+) s, "
                                           "score (\\d+):(\\d+), as epoch 1")))
      << log;
  // The table went back no further than its last goal: the state saved right after the tick of
  // the goal, which the referee reports at the next decision tick (at most 20 ms later).
  EXPECT_EQ(m[3].str(), last_goal[3].str()) << log;
  EXPECT_EQ(m[4].str(), last_goal[4].str()) << log;
  EXPECT_GE(std::stod(m[2]), std::stod(last_goal[1]) - 0.02 - 1e-6) << log;
  EXPECT_NE(after.find("foos-referee: the table resumed as epoch 1"), std::string::npos) << log;
  // Nothing of the match's count lost or doubled: the final score is the goals counted.
  std::smatch final_score;
  ASSERT_TRUE(
      std::regex_search(log, final_score, std::regex("final score: home (\\d+) : (\\d+) away")));
  EXPECT_EQ(std::max(std::stoi(final_score[1]), std::stoi(final_score[2])), 3) << log;
  size_t goals = 0;
  for (auto it = std::sregex_iterator(log.begin(), log.end(), goal); it != std::sregex_iterator();
       ++it)
    ++goals;
  EXPECT_EQ(goals, static_cast<size_t>(std::stoi(final_score[1]) + std::stoi(final_score[2])))
      << log;
  EXPECT_TRUE(std::regex_search(log, std::regex("  sim +pid \\d+ .* restarts 1 "))) << log;
  // The run ended: no state file left for the next match to resume.
  EXPECT_FALSE(std::filesystem::exists(out_ + "/sim-t.state"));
  // The recording holds table states of both epochs, the second starting at the resumed tick.
  recording::RecordingReader reader(out_ + "/match-t.rec");
  std::map<uint32_t, uint64_t> first_tick;
  msg::TableState state;
  for (recording::Sample s; reader.next(s);)
    if (s.topic == bus::kTableStateTopic && recording::decode(s.cdr, state))
      first_tick.try_emplace(state.epoch(), state.tick());
  // The resumed run's first table state: its first decision tick (every 2nd tick).
  ASSERT_EQ(first_tick.size(), 2u);
  EXPECT_GE(first_tick[1], std::stoull(m[1]));
  EXPECT_LE(first_tick[1], std::stoull(m[1]) + 1);
}

// kill -9 of the recorder, a control and a player, one after the other, mid-match: each is
// restarted and the match goes on to its end (lockstep gives up on a dead control or player
// after its timeout and takes it back when it answers again); the restarted recorder appends
// a second segment to its file, which reads clean to the end with the gap reported.
TEST_F(Match, KilledRecorderControlAndPlayerAreRestartedAndTheMatchEnds) {
  ChildProcess cluster(up({"FIRST_TO=4", "TIME_LIMIT_S=900"}), out_ + "/up.log");
  std::string log;
  const std::vector<std::string> victims = {"recorder", "control-home", "player-away"};
  size_t goals_seen = 0;
  auto goals = [&] {
    size_t n = 0;
    for (size_t at = log.find(" s goal "); at != std::string::npos;
         at = log.find(" s goal ", at + 1))
      ++n;
    return n;
  };
  for (const std::string& name : victims) {
    // A goal after the last restart: the cluster plays again before the next kill.
    ASSERT_TRUE(eventually(
        [&] {
          log = cluster.output();
          return goals() > goals_seen;
        },
        120s))
        << name << ":\n"
        << log;
    goals_seen = goals();
    const long long pid = number_after(log, name + ": started, pid ");
    ASSERT_GT(pid, 0) << log;
    ASSERT_EQ(::kill(static_cast<pid_t>(pid), SIGKILL), 0) << name;
    ASSERT_TRUE(eventually(
        [&] {
          log = cluster.output();
          return number_after(log, name + ": started, pid ") != pid;
        },
        30s))
        << name << " was not restarted:\n"
        << log;
  }
  ASSERT_EQ(cluster.wait(300s), 0) << cluster.output();
  log = cluster.output();
  EXPECT_TRUE(std::regex_search(log, std::regex("final score: home \\d+ : \\d+ away"))) << log;
  for (const std::string& name : victims)
    EXPECT_TRUE(std::regex_search(log, std::regex("  " + name + " +pid \\d+ .* restarts 1 ")))
        << name << "\n"
        << log;
  EXPECT_NE(log.find("appending a segment to"), std::string::npos) << log;
  recording::RecordingReader reader(out_ + "/match-t.rec");
  // Table states on both sides of the segment: before it (the killed recorder's) and after.
  std::vector<uint64_t> state_at;  // sample numbers of the table states
  uint64_t n = 0;
  for (recording::Sample s; reader.next(s); ++n)
    if (s.topic == bus::kTableStateTopic) state_at.push_back(n);
  EXPECT_EQ(reader.end(), recording::RecordingReader::End::kClean) << reader.problem();
  ASSERT_EQ(reader.segments().size(), 2u);
  const uint64_t boundary = reader.segments()[1].samples_before;
  ASSERT_FALSE(state_at.empty());
  EXPECT_LT(state_at.front(), boundary);
  EXPECT_GE(state_at.back(), boundary);
}

// Eight tables in one DDS domain at once, each its whole lockstep match cluster (56 processes on
// the machine's cores): all finish with a final score, none hears another (each recording
// holds only its own table; each recorder's guard counted the others' samples as foreign),
// none drops a sample, and they ran side by side: every table's first state came before any
// table's last (no table waited for another to end, as a third table did with Fast DDS's
// default of 10 instances per reader). Slow: 31-37 s on 2 cores.
TEST_F(Match, EightTablesInOneDomainPlayAtOnceWithoutCrossTalk) {
  constexpr int kTables = 8;
  std::vector<std::unique_ptr<ChildProcess>> clusters;
  for (int i = 0; i < kTables; ++i) {
    // 12 s of table time each (no early end at a first goal: a table that scored at once ended
    // before the last one's players had registered, and the test of their overlap failed).
    std::vector<std::string> argv =
        up({"FIRST_TO=0", "TIME_LIMIT_S=12", "SEED=" + std::to_string(i)});
    for (std::string& a : argv)
      if (a == "TABLE_ID=t") a = "TABLE_ID=table-" + std::to_string(i);
    clusters.push_back(
        std::make_unique<ChildProcess>(argv, out_ + "/up-" + std::to_string(i) + ".log"));
  }
  double latest_first = 0, earliest_last = 1e300;
  for (int i = 0; i < kTables; ++i) {
    const std::string table = "table-" + std::to_string(i);
    ASSERT_EQ(clusters[i]->wait(300s), 0) << table << ":\n" << clusters[i]->output();
    const std::string log = clusters[i]->output();
    EXPECT_TRUE(std::regex_search(log, std::regex("final score: home \\d+ : \\d+ away"))) << log;
    // Nothing refused but the stale answers of a simulator's old run: Debian's Fast DDS 2.9.1
    // keeps its assertions, and with 56 participants coming and going one foos-sim aborted in
    // PDP::check_remote_participant_liveliness (in 2 of about 9 runs here); the launcher restarted
    // it, it resumed from its state file, and its old run's acks were dropped as stale.
    for (size_t at = log.find("foos-sim: dropped ("); at != std::string::npos;
         at = log.find("foos-sim: dropped (", at + 1))
      EXPECT_NE(log.substr(at, log.find('\n', at) - at).find(": stale: "), std::string::npos)
          << table << ": " << log.substr(at, log.find('\n', at) - at);
    EXPECT_TRUE(std::regex_search(
        log, std::regex("foos/table_state: \\d+ \\(\\+[1-9]\\d* of other tables")))
        << table << ": its recorder saw no other table's states\n"
        << log;
    recording::RecordingReader reader(out_ + "/match-" + table + ".rec");
    msg::TableState state;
    double first = -1, last = -1;
    for (recording::Sample s; reader.next(s);) {
      ASSERT_TRUE(recording::decode(s).has_value()) << s.topic;
      if (s.topic != bus::kTableStateTopic || !recording::decode(s.cdr, state)) continue;
      ASSERT_EQ(state.table_id(), table);
      if (first < 0) first = s.receive_unix_s;
      last = s.receive_unix_s;
    }
    EXPECT_EQ(reader.end(), recording::RecordingReader::End::kClean) << reader.problem();
    ASSERT_GE(first, 0) << table;
    latest_first = std::max(latest_first, first);
    earliest_last = std::min(earliest_last, last);
  }
  EXPECT_LT(latest_first, earliest_last);
}

// The match cluster secured (foos up --secure, on deploy/dds/multihost.xml), attacked while it
// plays by a participant with no certificate and by one with the away agent's certificate, each
// trying to command home's rods and motors, to pause the table, place or reset the ball and forge a
// table state, the second also squatting 50 instances on each keyed topic of its grant: the
// outsider is never matched, the away identity cannot create a writer outside its grant and
// what it writes within it is refused (impostors, a player's reset in a refereed match), and
// the match ends exactly as the same match unsecured and unattacked (lockstep is
// deterministic).
TEST_F(Match, SecuredMatchPlaysToItsEndAndNoForgeryIsObeyed) {
  const std::regex final_score("final score: [^\n]*");
  std::smatch reference;
  ChildProcess open_cluster(up({"FIRST_TO=2", "TIME_LIMIT_S=150"}), out_ + "/open.log");
  ASSERT_EQ(open_cluster.wait(120s), 0) << open_cluster.output();
  const std::string open_log = open_cluster.output();
  ASSERT_TRUE(std::regex_search(open_log, reference, final_score)) << open_log;

  const std::string secrets = out_ + "/security";
  ASSERT_EQ(std::system((std::string(FOOS_SOURCE_DIR) + "/deploy/security/make-certs.sh " +
                         secrets + " > /dev/null 2>&1")
                            .c_str()),
            0);
  // On the several-hosts profile (initial peers: this host and two more), which the attackers
  // on this host's profile reach as well.
  std::vector<std::string> argv =
      up({"FIRST_TO=2", "TIME_LIMIT_S=150",
          "DDS_PROFILE=" + std::string(FOOS_SOURCE_DIR) + "/deploy/dds/multihost.xml"});
  argv.push_back("--secure=" + secrets);
  ChildProcess cluster(argv, out_ + "/up.log");

  bus::Participant outsider("outsider");  // FOOS_SECURITY_DIR is not set in the test
  ::setenv("FOOS_SECURITY_DIR", secrets.c_str(), 1);
  bus::Participant away("foos-agent.away");
  ::unsetenv("FOOS_SECURITY_DIR");
  // Outside the away agent's grant: refused when the writer is created.
  EXPECT_THROW(
      (bus::Writer<msg::RodCommands, msg::RodCommandsPubSubType>(away, bus::rod_command_topic(0))),
      std::runtime_error);
  for (int side : {0, 1})
    EXPECT_THROW((bus::Writer<msg::MotorCommand, msg::MotorCommandPubSubType>(
                     away, bus::motor_command_topic(side))),
                 std::runtime_error);
  EXPECT_THROW(
      (bus::Writer<msg::TableState, msg::TableStatePubSubType>(away, bus::kTableStateTopic)),
      std::runtime_error);
  EXPECT_THROW(
      (bus::Writer<msg::SimControl, msg::SimControlPubSubType>(away, bus::kRefereeAckTopic)),
      std::runtime_error);

  // The outsider writes everything; the away identity what its grant allows.
  using Control = bus::Writer<msg::SimControl, msg::SimControlPubSubType>;
  bus::Writer<msg::RodCommands, msg::RodCommandsPubSubType> o_rods(outsider,
                                                                   bus::rod_command_topic(0));
  bus::Writer<msg::MotorCommand, msg::MotorCommandPubSubType> o_motors(outsider,
                                                                       bus::motor_command_topic(0));
  bus::Writer<msg::TableState, msg::TableStatePubSubType> o_state(outsider, bus::kTableStateTopic);
  Control o_control(outsider, bus::kSimControlTopic), o_ack(outsider, bus::kRefereeAckTopic);
  Control a_control(away, bus::kSimControlTopic), a_ack(away, bus::kPlayerAckTopic);
  auto sim_control = [](const std::string& id, lockstep::Kind kind, lockstep::Role role, int side) {
    msg::SimControl m;
    m.table_id("t");
    m.agent_id(id);
    m.kind(static_cast<uint8_t>(kind));
    m.role(static_cast<uint8_t>(role));
    m.side(static_cast<uint8_t>(side));
    m.period_ticks(1);
    return m;
  };
  msg::SimControl pause = sim_control("foos-referee", lockstep::Kind::Pause,
                                      lockstep::Role::Referee, lockstep::kNoSide);
  msg::SimControl serve_in_goal =
      sim_control("foos-referee", lockstep::Kind::Ack, lockstep::Role::Referee, lockstep::kNoSide);
  serve_in_goal.action(static_cast<uint8_t>(lockstep::Action::PlaceBall));
  serve_in_goal.x_m(0.55);
  serve_in_goal.vx_mps(3.0);
  msg::SimControl enlist_home =
      sim_control("foos-opponent.home", lockstep::Kind::Register, lockstep::Role::Player, 0);
  msg::SimControl pause_as_referee =
      sim_control("foos-agent.away", lockstep::Kind::Pause, lockstep::Role::Referee, 1);
  msg::SimControl enlist_control =
      sim_control("foos-agent.away", lockstep::Kind::Register, lockstep::Role::Control, 1);
  msg::SimControl reset =
      sim_control("foos-agent.away", lockstep::Kind::Ack, lockstep::Role::Player, 1);
  reset.action(static_cast<uint8_t>(lockstep::Action::Reset));
  reset.ball_in_play(true);
  reset.x_m(-0.55);
  reset.vx_mps(-3.0);
  msg::RodCommands rods;
  rods.table_id("t");
  rods.agent_id("foos-opponent.home");
  msg::MotorCommand motors;
  motors.table_id("t");
  msg::TableState forged;
  forged.table_id("t");
  forged.score()[0] = 50;

  // And squats: 50 fake instances on each keyed topic the away agent may write, every 100 ms
  // (other agent ids of this table, other tables' ids, other process names).
  bus::Writer<msg::RodCommands, msg::RodCommandsPubSubType> a_rods(away, bus::rod_command_topic(1));
  bus::Writer<msg::Diagnostics, msg::DiagnosticsPubSubType> a_diagnostics(away,
                                                                          bus::kDiagnosticsTopic);
  auto squat = [&] {
    for (int i = 0; i < 50; ++i) {
      const std::string id = "squatter-" + std::to_string(i);
      a_control.write(sim_control(id, lockstep::Kind::Register, lockstep::Role::Player, 1));
      msg::SimControl ack = sim_control(id, lockstep::Kind::Ack, lockstep::Role::Player, 1);
      a_ack.write(ack);
      msg::RodCommands c = rods;
      c.agent_id(i % 2 ? id : "foos-agent.away");
      c.table_id(i % 2 ? "t" : "t-" + id);
      a_rods.write(c);
      msg::Diagnostics d;
      d.table_id("t");
      d.process(id);
      a_diagnostics.write(d);
    }
  };

  int outsider_matched = 0, writes = 0;
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  bool playing = false;
  while (cluster.running() && std::chrono::steady_clock::now() < deadline) {
    if (writes % 10 == 0) squat();
    if (!playing && writes % 10 == 0)
      playing = cluster.output().find("kickoff") != std::string::npos;
    outsider_matched = std::max({outsider_matched, o_rods.matched(), o_motors.matched(),
                                 o_state.matched(), o_control.matched(), o_ack.matched()});
    o_rods.write(rods);
    o_motors.write(motors);
    o_state.write(forged);
    o_control.write(pause);
    o_ack.write(serve_in_goal);
    for (const msg::SimControl& m : {pause, enlist_home, pause_as_referee, enlist_control})
      a_control.write(m);
    a_ack.write(reset);
    ++writes;
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(cluster.wait(), 0) << cluster.output();
  const std::string log = cluster.output();
  EXPECT_GT(writes, 10);
  EXPECT_TRUE(playing) << log;
  EXPECT_EQ(outsider_matched, 0);
  std::smatch secured;
  ASSERT_TRUE(std::regex_search(log, secured, final_score)) << log;
  EXPECT_EQ(secured.str(), reference.str()) << log;
  EXPECT_EQ(log.find("UNSECURED"), std::string::npos) << log;
  EXPECT_NE(log.find("foos-sim: dropped a sample on foos/sim_control: impostor"), std::string::npos)
      << log;
  EXPECT_NE(log.find("reset from foos-agent.away, a player, in a refereed match"),
            std::string::npos)
      << log;
  // The recording names every sample's writer by the identity it authenticated as.
  recording::RecordingReader reader(out_ + "/match-t.rec");
  std::map<std::string, std::set<std::string>> writers;
  uint64_t samples = 0;
  for (recording::Sample s; reader.next(s); ++samples)
    writers[s.topic].insert(s.writer + "/" + s.writer_role);
  EXPECT_GT(samples, 1000u);
  EXPECT_EQ(writers[bus::kTableStateTopic], std::set<std::string>{"foos-sim/table"});
  EXPECT_EQ(writers[bus::rod_command_topic(0)], std::set<std::string>{"foos-opponent.home/player"});
  EXPECT_EQ(writers[bus::motor_command_topic(1)],
            std::set<std::string>{"foos-control.away/control"});
  EXPECT_EQ(writers[bus::kRefereeAckTopic], std::set<std::string>{"foos-referee/referee"});
  // The away agent's own registration and reset ack are recorded as its (they are what it
  // may write; foos-sim refused the reset), never as another's.
  for (const auto& [topic, who] : writers)
    for (const std::string& w : who) EXPECT_FALSE(w.empty() || w == "/") << topic;
}

// deploy/clusters/match-vision.yaml: the simulator's camera -> foos-vision -> foos/ball ->
// the players, who never see the true ball. The match plays to its end, the vision sees the
// ball in most frames, and (in lockstep) nearly every decision had its tick's estimate.
TEST_F(Match, VisionInTheLoopMatchPlaysToItsEnd) {
  ChildProcess cluster(up({"FIRST_TO=0", "TIME_LIMIT_S=8"}, "match-vision.yaml"), out_ + "/up.log");
  ASSERT_EQ(cluster.wait(120s), 0) << cluster.output();
  const std::string log = cluster.output();
  EXPECT_NE(log.find("final score: home"), std::string::npos) << log;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      log, m, std::regex("foos-vision: stopped after (\\d+) frames, ball found in (\\d+)")))
      << log;
  const double frames = std::stod(m[1]), found = std::stod(m[2]);
  // 200 fps over 8 s of play and the kickoff's wait.
  EXPECT_GE(frames, 1600);
  // Out of play (before the serve, in a goal pocket) or under a foot it is not seen.
  EXPECT_GE(found / frames, 0.6);
  for (const char* side : {"home", "away"}) {
    ASSERT_TRUE(std::regex_search(
        log, m,
        std::regex(std::string("foos-opponent.") + side +
                   ": stopped after (\\d+) decisions, (\\d+) without their tick's ball estimate")))
        << log;
    EXPECT_GT(std::stoi(m[1]), 350);
    // The first ticks, before the first frame is out, and a rare late estimate on a loaded
    // machine (the wait is 0.5 s of wall time).
    EXPECT_LE(std::stoi(m[2]), 2 + std::stoi(m[1]) / 100) << side;
  }
}

// The camera frames' transport survives a SIGKILL: foos-vision killed three times mid-match,
// each time once its restart has tracked again, is restarted by the launcher and hears
// foos/camera_frame again (its estimates arrive on foos/ball), and the match plays to its end.
// Over Fast DDS 2.9.1's shared memory a restarted process often never heard its topics again;
// over UDP (deploy/dds/localhost.xml) it must, every time. 33 s with a stock kernel's 208 kB
// socket buffers (net.core.rmem_max), 11 s with 4 MiB.
TEST_F(Match, KilledVisionIsRestartedAndTracksAgain) {
  ChildProcess cluster(up({"FIRST_TO=0", "TIME_LIMIT_S=20"}, "match-vision.yaml"),
                       out_ + "/up.log");
  std::atomic<int> estimates{0};
  bus::Participant p("test-ball-reader");
  bus::Reader<msg::BallEstimate, msg::BallEstimatePubSubType> balls(
      p, bus::kBallTopic, [&](msg::BallEstimate&&) { ++estimates; });
  std::string log;
  constexpr int kKills = 3;
  for (int k = 0; k <= kKills; ++k) {
    // Started (again), and tracking: a second of frames (200) estimated since.
    ASSERT_TRUE(eventually(
        [&] {
          log = cluster.output();
          size_t at = 0, starts = 0;
          while ((at = log.find("vision: started, pid ", at)) != std::string::npos) ++starts, ++at;
          return starts >= static_cast<size_t>(k + 1);
        },
        30s))
        << log;
    const int before = estimates.load();
    ASSERT_TRUE(eventually([&] { return estimates.load() >= before + 200; }, 30s))
        << "restart " << k << " did not track again:\n"
        << cluster.output();
    if (k == kKills) break;
    const long long pid = number_after(cluster.output(), "vision: started, pid ");
    ASSERT_GT(pid, 0);
    ASSERT_EQ(::kill(static_cast<pid_t>(pid), SIGKILL), 0);
  }
  ASSERT_EQ(cluster.wait(300s), 0) << cluster.output();
  log = cluster.output();
  EXPECT_NE(log.find("final score: home"), std::string::npos) << log;
  EXPECT_NE(log.find("vision: restart 3"), std::string::npos) << log;
}

}  // namespace
}  // namespace foos

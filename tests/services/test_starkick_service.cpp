// foos-starkick as a real process: Star-Kick's learners play trials over DDS in lockstep
// against foos-sim and foos-control (and as deploy/clusters/starkick.yaml runs them), write a
// CSV row per trial and the learned state, and a second session continues from that state; a
// table state with NaN is dropped and counted, never acted on.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "child_process.h"
#include "foos/bus/bus.h"
#include "foos/service/convert.h"
#include "foos/starkick/files.h"

namespace foos {
namespace {

using namespace std::chrono_literals;
using testing::bin;
using testing::ChildProcess;

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> row;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) row.push_back(cell);
    rows.push_back(row);
  }
  return rows;
}

std::string table_file() {
  return std::string(FOOS_SOURCE_DIR) + "/deploy/tables/starkick.yaml";
}

class StarKickService : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::fresh_test_folder("foos-starkick"); }
  std::string log(const std::string& name) const { return dir_ + "/" + name + ".log"; }

  // One session of `trials` trials against a fresh simulator and control; returns the
  // learner's output.
  std::string session(int trials, const std::string& name) {
    const std::vector<std::string> common = {"--table-id",       "t1",         "--seed",       "2",
                                             "--table",          table_file(), "--tick-steps", "5",
                                             "--decision-ticks", "1"};
    auto with = [&](std::vector<std::string> a) {
      a.insert(a.begin() + 1, common.begin(), common.end());
      return a;
    };
    ChildProcess sim(with({bin("foos-sim"), "--clock", "lockstep", "--wait-agents", "1",
                           "--wait-players", "1", "--wait-readers", "1"}),
                     log("sim-" + name));
    ChildProcess control(with({bin("foos-control"), "--side", "home"}), log("control-" + name));
    ChildProcess learner(with({bin("foos-starkick"), "--trials", std::to_string(trials), "--state",
                               state_, "--csv", csv_}),
                         log("starkick-" + name));
    const int status = learner.wait(90s);
    sim.kill(SIGINT);
    control.kill(SIGINT);
    EXPECT_EQ(status, 0) << learner.output() << sim.output();
    EXPECT_EQ(sim.wait(), 0) << sim.output();
    EXPECT_EQ(control.wait(), 0) << control.output();
    EXPECT_NE(sim.output().find("reset by foos-starkick"), std::string::npos) << sim.output();
    return learner.output();
  }

  std::string dir_;
  std::string state_ = "", csv_ = "";
};

TEST_F(StarKickService, PlaysTrialsInLockstepSavesItsStateAndTheNextSessionContinues) {
  state_ = dir_ + "/learned.pb";
  csv_ = dir_ + "/trials.csv";
  const std::string first = session(4, "first");
  EXPECT_NE(first.find("fresh start"), std::string::npos) << first;
  EXPECT_NE(first.find("stopped after 4 trials"), std::string::npos) << first;
  auto rows = read_csv(csv_);
  ASSERT_EQ(rows.size(), 5u) << first;
  ASSERT_EQ(rows[0][0], "trial");
  ASSERT_EQ(rows[0].size(), 16u);
  for (int i = 1; i <= 4; ++i) {
    EXPECT_EQ(rows[i][0], std::to_string(i));
    const std::string outcome = rows[i][6];
    EXPECT_TRUE(outcome == "locked" || outcome == "too_fast" || outcome == "untouched") << outcome;
    // A slide-kick follows a lock, and only a lock.
    EXPECT_EQ(rows[i][10] == "1", outcome == "locked") << first;
    // Drawn from the in-process experiment's pass distribution.
    const double speed = std::stod(rows[i][3]);
    EXPECT_GE(speed, starkick::PassConfig{}.speed_min_mps - 1e-4);
    EXPECT_LE(speed, starkick::PassConfig{}.speed_max_mps + 1e-4);
  }
  starkick::LearnedState s = starkick::load_learned_state(state_);
  EXPECT_EQ(s.lock.trials, 4);
  const double a_w_after_first = s.lock.a_w_rad;

  // The second session continues: trial numbers, the lock parameters it starts from.
  const std::string second = session(2, "second");
  EXPECT_NE(second.find("continuing " + state_ + " at trial 5"), std::string::npos) << second;
  std::ostringstream a_w;
  a_w << "a_w " << std::to_string(a_w_after_first) << " rad";
  EXPECT_NE(second.find(a_w.str()), std::string::npos) << second;
  rows = read_csv(csv_);
  ASSERT_EQ(rows.size(), 7u) << second;
  EXPECT_EQ(rows[5][0], "5");
  EXPECT_EQ(rows[6][0], "6");
  EXPECT_NEAR(std::stod(rows[5][4]), a_w_after_first, 1e-6);
  s = starkick::load_learned_state(state_);
  EXPECT_EQ(s.lock.trials, 6);
}

TEST_F(StarKickService, TableStateWithNanIsRefusedOnArrivalAndNeverAnswered) {
  ChildProcess learner({bin("foos-starkick"), "--table-id", "tn", "--trials", "1"},
                       log("starkick"));
  bus::Participant p("test");
  bus::Writer<msg::TableState, msg::TableStatePubSubType> states(p, bus::kTableStateTopic);
  std::mutex mutex;
  std::vector<msg::RodCommands> answers;
  bus::Reader<msg::RodCommands, msg::RodCommandsPubSubType> commands(
      p, bus::rod_command_topic(0), [&](msg::RodCommands&& m) {
        std::lock_guard l(mutex);
        answers.push_back(std::move(m));
      });
  ASSERT_TRUE(states.wait_for_readers(1, 10s));
  ASSERT_TRUE(commands.wait_for_writers(1, 10s));
  msg::TableState bad, good;
  bad.table_id("tn");
  bad.ball().x_m(std::nan(""));
  bad.ball().in_play(true);
  good.table_id("tn");
  // A NaN state, then a finite one, until the first answer (a writer may match our reader a
  // little after we matched it): the NaN ones are refused by the guard as they arrive, never
  // answered; the finite ones are (the learner holds, then resets the table for its trial).
  uint64_t written = 0;
  ASSERT_TRUE(testing::eventually(
      [&] {
        bad.tick(4 + 4 * written);
        bad.time_s(0.04 + 0.04 * written);
        states.write(bad);
        good.tick(6 + 4 * written);
        good.time_s(0.06 + 0.04 * written++);
        states.write(good);
        std::this_thread::sleep_for(20ms);
        std::lock_guard l(mutex);
        return !answers.empty();
      },
      10s));
  {
    std::lock_guard l(mutex);
    // Every answer is a hold of home.attack, for a finite state's tick.
    for (const msg::RodCommands& a : answers) {
      EXPECT_EQ(a.tick() % 4, 2u) << "a NaN state's tick " << a.tick() << " was answered";
      ASSERT_EQ(a.rods().size(), 1u);
      EXPECT_EQ(a.rods()[0].role(), 3);
      EXPECT_EQ(a.rods()[0].mode(), 0);
    }
  }
  learner.kill(SIGINT);
  EXPECT_EQ(learner.wait(), 0) << learner.output();
  const std::string out = learner.output();
  EXPECT_NE(out.find("foos/table_state: not finite: ball x"), std::string::npos) << out;
  EXPECT_NE(out.find("stopped after 0 trials"), std::string::npos) << out;
  EXPECT_EQ(out.find(" 0 dropped"), std::string::npos) << out;
}

TEST_F(StarKickService, RefusesADemonstrationThatDoesNotLoad) {
  const std::string bad = dir_ + "/bad.pb";
  std::ofstream(bad) << "not a demonstration";
  ChildProcess learner({bin("foos-starkick"), "--demo", bad}, log("bad"));
  EXPECT_EQ(learner.wait(), 2) << learner.output();
  EXPECT_NE(learner.output().find(bad), std::string::npos) << learner.output();
}

// deploy/clusters/starkick.yaml as `foos up` runs it.
TEST_F(StarKickService, ClusterFileRunsTrialsAndWritesTheirFiles) {
  ChildProcess cluster(
      {bin("foos"), "up", std::string(FOOS_SOURCE_DIR) + "/deploy/clusters/starkick.yaml", "--set",
       "OUT=" + dir_, "--set", "TABLE_ID=tc", "--set", "TRIALS=3"},
      log("up"));
  ASSERT_EQ(cluster.wait(120s), 0) << cluster.output();
  const auto rows = read_csv(dir_ + "/starkick-tc-trials.csv");
  EXPECT_EQ(rows.size(), 4u) << cluster.output();
  EXPECT_EQ(starkick::load_learned_state(dir_ + "/starkick-tc-learned.pb").lock.trials, 3);
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/starkick-tc.rec"));
}

}  // namespace
}  // namespace foos

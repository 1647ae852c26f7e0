// foos-sim's clock without the bus: lockstep steps a tick the moment its last answer is in and
// publishes the next; a silent agent is given up after the timeout; a duration ends the run
// with no tick published after it; real time steps whether answered or not; the start waits
// for the agents, the players and every agent's reader.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "foos/sim/sim_loop.h"

namespace foos::sim {
namespace {

using lockstep::Kind;
using lockstep::Role;
using Clock = SimLoop::Clock;

ControlMessage registration(const std::string& id, Role role, int side = lockstep::kNoSide) {
  ControlMessage m;
  m.agent_id = id;
  m.kind = static_cast<uint8_t>(Kind::Register);
  m.role = static_cast<uint8_t>(role);
  m.side = static_cast<uint8_t>(side);
  return m;
}

class SimLoopTest : public ::testing::Test {
 protected:
  sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  SimTable table{model, {}};
  std::vector<uint64_t> published;  // the ticks, as publish saw them
  std::vector<std::string> logs;
  Clock::time_point now = Clock::now();  // the loop's clock: only the test moves it
  SimLoop loop(SimLoopConfig c) {
    c.clock = [this] { return now; };
    return SimLoop(
        table, c, [this](const SimTable::TickStart&) { published.push_back(table.tick()); },
        [this](const std::string& l) { logs.push_back(l); });
  }
};

TEST_F(SimLoopTest, LockstepStepsATickOnceItsLastAnswerIsIn) {
  table.on_control(registration("home", Role::Control, 0));
  SimLoop l = loop({});
  l.advance();  // not started: nothing
  EXPECT_TRUE(published.empty());
  l.start();
  EXPECT_EQ(published, (std::vector<uint64_t>{0}));
  l.advance();  // tick 0 not answered
  EXPECT_EQ(table.tick(), 0u);
  table.on_motor(0, {}, 0, 0);
  now += std::chrono::microseconds(150);
  l.advance();
  EXPECT_EQ(table.tick(), 1u);
  EXPECT_EQ(published, (std::vector<uint64_t>{0, 1}));
  EXPECT_EQ(l.published_ticks(), 2u);
  // The wait of tick 0 (a decision tick), 150 us, is in the summary.
  EXPECT_NE(l.summary(1.0).find("per decision tick median 150.0 us"), std::string::npos)
      << l.summary(1.0);
}

TEST_F(SimLoopTest, ASilentAgentIsGivenUpAfterTheTimeoutAndTheTableGoesOn) {
  table.on_control(registration("home", Role::Control, 0));
  SimLoopConfig c;
  c.lockstep_timeout_s = 0.5;
  SimLoop l = loop(c);
  l.start();
  now += std::chrono::milliseconds(400);
  l.poll();  // within the timeout
  EXPECT_EQ(table.tick(), 0u);
  EXPECT_TRUE(logs.empty());
  // Lost, it is waited for no more: every tick is answered at once now, and the table runs
  // free, a batch of ticks a call.
  now += std::chrono::milliseconds(200);
  EXPECT_TRUE(l.poll());
  ASSERT_EQ(logs.size(), 1u);
  EXPECT_EQ(logs[0], "agent home did not answer tick 0 in 0.5 s: no longer waiting for it");
  EXPECT_EQ(table.tick(), static_cast<uint64_t>(SimLoop::kMaxTicksPerAdvance));
  EXPECT_TRUE(l.advance());
  EXPECT_EQ(table.tick(), 2u * SimLoop::kMaxTicksPerAdvance);
  EXPECT_EQ(published.size(), 2u * SimLoop::kMaxTicksPerAdvance + 1);
}

TEST_F(SimLoopTest, TheDurationEndsTheRunWithNoTickPublishedAfterIt) {
  SimLoopConfig c;
  c.duration_s = 0.05;  // 5 ticks of 10 ms; no agent: each answered at once
  SimLoop l = loop(c);
  l.start();
  EXPECT_FALSE(l.advance());
  EXPECT_TRUE(l.finished());
  EXPECT_NEAR(table.state().time_s, 0.05, 1e-9);
  EXPECT_EQ(published, (std::vector<uint64_t>{0, 1, 2, 3, 4}));
  l.advance();
  l.stop();
  EXPECT_EQ(published.size(), 5u);
}

TEST_F(SimLoopTest, RealTimeStepsWhetherAnsweredOrNotAndStopEndsIt) {
  table.on_control(registration("home", Role::Control, 0));
  SimLoopConfig c;
  c.lockstep = false;
  SimLoop l = loop(c);
  l.start();
  l.advance();  // lockstep only
  EXPECT_EQ(table.tick(), 0u);
  l.step();
  l.step();
  EXPECT_EQ(table.tick(), 2u);
  l.stop();
  l.step();
  EXPECT_EQ(table.tick(), 2u);
  EXPECT_EQ(published, (std::vector<uint64_t>{0, 1, 2}));
  c.lockstep_timeout_s = 0;
  EXPECT_THROW(SimLoop(table, c, nullptr, nullptr), std::invalid_argument);
  c.lockstep_timeout_s = 1;
  c.clock = nullptr;
  EXPECT_THROW(SimLoop(table, c, nullptr, nullptr), std::invalid_argument);
}

TEST_F(SimLoopTest, TheStartWaitsForAgentsPlayersAndEveryAgentsReader) {
  const StartConditions want{1, 1, 2};
  EXPECT_EQ(waiting_for(table.roster(), want, 2, 0),
            "0 of 1 agents and 0 of 1 players registered, 2 of 2 table_state readers and 0 of 0 "
            "rod_feedback readers matched");
  table.on_control(registration("home", Role::Control, 0));
  table.on_control(registration("p", Role::Player, 0));
  // The control's rod_feedback reader has not matched yet.
  EXPECT_NE(waiting_for(table.roster(), want, 2, 0), "");
  EXPECT_EQ(waiting_for(table.roster(), want, 2, 1), "");
  EXPECT_NE(waiting_for(table.roster(), want, 1, 1), "");  // 2 table_state readers wanted
}

}  // namespace
}  // namespace foos::sim

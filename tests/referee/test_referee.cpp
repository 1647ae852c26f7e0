// foos-referee's rules without the bus: decisions only on decision ticks, the events of the
// ticks between kept for the next one, a saved match from another run refused, every match
// event of an update reported.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "foos/referee/referee.h"

namespace foos::referee {
namespace {

class RefereeTest : public ::testing::Test {
 public:
  sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  sim2d::MatchRules rules;
  sim2d::TableState state = sim2d::initial_state(model);

  // The table at tick k: 10 ms ticks.
  sim2d::TableState at(uint64_t k) {
    sim2d::TableState s = state;
    s.time_s = 0.01 * static_cast<double>(k);
    return s;
  }
  sim2d::TableState state_at(uint64_t k) { return at(k); }
  static bool has_line(const Decision& d, const std::string& text) {
    for (const std::string& l : d.lines)
      if (l.find(text) != std::string::npos) return true;
    return false;
  }
};

// Kickoff delay 0.5 s after the first update (t = 0): the serve is asked on the first decision
// tick at or after 0.5 s, never on an odd tick; tolerance none (ticks are exact).
TEST_F(RefereeTest, DecidesOnDecisionTicksOnlyAndServesAfterTheKickoffDelay) {
  Referee referee(model, rules, 2);
  uint64_t serve_tick = 0;
  for (uint64_t k = 0; k < 100 && serve_tick == 0; ++k) {
    const Decision d = referee.on_state(k, 0, at(k), {});
    EXPECT_EQ(d.decided, k % 2 == 0) << "tick " << k;
    EXPECT_EQ(d.tick, k);
    EXPECT_EQ(d.epoch, 0u);
    if (d.decided && d.action.serve()) {
      serve_tick = k;
      EXPECT_TRUE(d.changed);
      EXPECT_TRUE(has_line(d, "kickoff")) << d.lines.size();
    } else if (!d.decided) {
      EXPECT_EQ(d.action.kind, sim2d::Action::Kind::None);
    }
  }
  EXPECT_EQ(serve_tick, static_cast<uint64_t>(rules.kickoff_delay_s / 0.01 + 0.5));
}

// A goal on an odd tick (the table's score rises, with its Goal event): counted and reported at
// the next decision tick, and the match state is to be saved then.
TEST_F(RefereeTest, TheEventsOfATickBetweenGoWithTheNextDecisionTick) {
  Referee referee(model, rules, 2);
  uint64_t k = 0;
  for (; k < 200; ++k) {
    const Decision d = referee.on_state(k, 0, at(k), {});
    if (referee.match().phase() == sim2d::MatchPhase::InPlay) break;
    if (d.action.serve()) state.ball.in_play = true;  // the simulator placed it
  }
  ASSERT_EQ(referee.match().phase(), sim2d::MatchPhase::InPlay);
  if (k % 2 == 0) ++k;
  state.score = {1, 0};
  state.ball.in_play = false;
  const std::vector<sim2d::Event> goal{
      {sim2d::EventType::Goal, 0.01 * static_cast<double>(k), -1, -1, 0, 2.0}};
  const Decision odd = referee.on_state(k, 0, at(k), goal);
  EXPECT_FALSE(odd.decided);
  EXPECT_TRUE(odd.lines.empty());
  const Decision next = referee.on_state(k + 1, 0, at(k + 1), {});
  ASSERT_TRUE(next.decided);
  EXPECT_TRUE(next.changed);
  EXPECT_TRUE(has_line(next, "goal home (1:0)")) << (next.lines.empty() ? "" : next.lines[0]);
  EXPECT_EQ(referee.score_text(), "home 1 : 0 away");
}

// A saved state whose phase began after the table's clock is another run's: a new match.
TEST_F(RefereeTest, ASavedMatchYoungerThanTheTableIsAnotherRunsAndStartsAfresh) {
  sim2d::MatchSnapshot saved;
  saved.phase = sim2d::MatchPhase::InPlay;
  saved.score = {3, 2};
  saved.phase_start_s = 100.0;
  Referee referee(model, rules, 2, saved);
  const Decision d = referee.on_state(500, 0, at(500), {});
  EXPECT_TRUE(has_line(d, "from another run")) << (d.lines.empty() ? "" : d.lines[0]);
  EXPECT_EQ(referee.score_text(), "home 0 : 0 away");

  Referee same_run(model, rules, 2, saved);  // table at 120 s: the saved match goes on
  same_run.on_state(12000, 0, at(12000), {});
  EXPECT_NE(same_run.match().phase(), sim2d::MatchPhase::Waiting);
  EXPECT_THROW(Referee(model, rules, 0), std::invalid_argument);
}

// Plays from the kickoff until the ball is in play; the tick reached.
uint64_t play_to_in_play(RefereeTest& t, Referee& referee, uint64_t k, uint32_t epoch) {
  for (; k < 400; ++k) {
    const Decision d = referee.on_state(k, epoch, t.state_at(k), {});
    if (referee.match().phase() == sim2d::MatchPhase::InPlay) break;
    if (d.action.serve()) t.state.ball.in_play = true;
  }
  return k;
}

// A simulator that resumed from an older state file (epoch 1, its score 0:0 where the match
// had 1:0) is followed: the match's count stands, the next rise of the table's score is the
// second goal, and the acks carry the new epoch.
TEST_F(RefereeTest, ATableResumedFromAnOlderStateIsFollowedAndTheCountStands) {
  Referee referee(model, rules, 2);
  uint64_t k = play_to_in_play(*this, referee, 0, 0);
  ASSERT_EQ(referee.match().phase(), sim2d::MatchPhase::InPlay);
  k += k % 2;
  state.score = {1, 0};
  state.ball.in_play = false;
  EXPECT_TRUE(has_line(referee.on_state(k, 0, at(k), {}), "goal home (1:0)"));
  // Killed; resumed from a state file written before the goal, 0.2 s of table time earlier.
  state.score = {0, 0};
  state.ball.in_play = true;
  const uint64_t back = k - 20;
  const Decision resumed = referee.on_state(back, 1, at(back), {});
  EXPECT_TRUE(has_line(resumed, "resumed as epoch 1")) << resumed.lines.size();
  EXPECT_TRUE(resumed.changed);  // saved before the ack
  EXPECT_EQ(resumed.epoch, 1u);
  EXPECT_EQ(referee.score_text(), "home 1 : 0 away");
  EXPECT_EQ(referee.match().snapshot().table_epoch, 1u);
  // The goal again, in the new run: it is the match's second.
  state.score = {1, 0};
  state.ball.in_play = false;
  EXPECT_TRUE(has_line(referee.on_state(back + 2, 1, at(back + 2), {}), "goal home (2:0)"));
  EXPECT_EQ(referee.score_text(), "home 2 : 0 away");
}

// Restarted from its state file: a table of a later epoch than the saved one resumed while the
// referee was down (the match goes on with its count); a table of an earlier epoch is another
// run (a new match).
TEST_F(RefereeTest, ARestartedRefereeFollowsALaterTableRunAndRefusesAnEarlierOne) {
  sim2d::MatchSnapshot saved;
  saved.phase = sim2d::MatchPhase::InPlay;
  saved.score = {3, 2};
  saved.table_score = {3, 2};
  saved.table_epoch = 2;
  saved.phase_start_s = 100.0;
  state.score = {2, 2};  // resumed from a state before home's third goal
  state.ball.in_play = true;
  sim2d::place_ball(state, 0.1, 0.0, 0.5, 0.0);
  Referee later(model, rules, 2, saved);
  later.on_state(9000, 3, at(9000), {});  // 90 s: older than the phase, but a later run
  EXPECT_EQ(later.score_text(), "home 3 : 2 away");
  EXPECT_EQ(later.match().phase(), sim2d::MatchPhase::InPlay);
  state.score = {0, 0};  // a table started afresh
  Referee earlier(model, rules, 2, saved);
  const Decision d = earlier.on_state(90000, 1, at(90000), {});
  EXPECT_TRUE(has_line(d, "from another run")) << (d.lines.empty() ? "" : d.lines[0]);
  EXPECT_EQ(earlier.score_text(), "home 0 : 0 away");
}

}  // namespace
}  // namespace foos::referee

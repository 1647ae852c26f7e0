// Match rules: serves after a goal pause, stuck and idle balls re-served, first-to and time
// limits, the score taken from the table, and the state through its plain struct and text.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "foos/sim2d/frames.h"
#include "foos/sim2d/match.h"
#include "table_fixture.h"

namespace foos::sim2d {
namespace {

// The referee on a table of raised rods, updated after every physics step as in-process users
// do; every action is applied to the table.
class Refereed : public testing::Table {
 protected:
  void start(const MatchRules& r) {
    rules = r;
    match = Match(rules);
    raise_all_rods();
  }
  void tick(bool apply_actions = true) {
    events.clear();
    step(model, state, commands, &events);
    const Action a = match.update(model, state, events);
    for (const MatchEvent& e : match.events()) log.push_back(e);
    if (a.kind != Action::Kind::None) actions.push_back({state.time_s, a});
    if (apply_actions) apply(a, state);
  }
  void run_for(double seconds, bool apply_actions = true) {
    for (int i = 0; i < std::lround(seconds / model.step_s); ++i) tick(apply_actions);
  }
  // Steps until the next action; false if none came within max_s.
  bool until_action(double max_s) {
    const size_t n = actions.size();
    for (int i = 0; i < std::lround(max_s / model.step_s) && actions.size() == n; ++i) tick();
    return actions.size() > n;
  }
  // A ball rolling into the goal `side` defends: a goal for the other side within 0.1 s.
  void shoot_at(int side) {
    const Vec2 p = to_table_frame(side, {-0.5, 0.0});
    const Vec2 v = to_table_frame(side, {-3.0, 0.0});
    place_ball(state, p.x, p.y, v.x, v.y);
  }
  int count(MatchEventType t) const {
    int n = 0;
    for (const MatchEvent& e : log) n += e.type == t;
    return n;
  }
  struct TimedAction {
    double time_s;
    Action action;
  };
  MatchRules rules;
  Match match{MatchRules{}};
  std::vector<MatchEvent> log;
  std::vector<TimedAction> actions;
};

void expect_a_serve(const TableModel& m, const MatchRules& r, const Action& a, int receiver) {
  ASSERT_EQ(a.kind, Action::Kind::Serve);
  EXPECT_EQ(a.receiver, receiver);
  // Through the hole in a side wall, on the receiver's half, rolling inward.
  EXPECT_DOUBLE_EQ(a.x_m, -side_sign(receiver) * r.serve.x_offset_m);
  EXPECT_DOUBLE_EQ(std::abs(a.y_m), m.half_width_m - m.ball_radius_m);
  EXPECT_LT(a.y_m * a.vy_mps, 0.0);
  EXPECT_GE(std::abs(a.vy_mps), r.serve.min_speed_mps);
  EXPECT_LE(std::abs(a.vy_mps), r.serve.max_speed_mps);
  EXPECT_LE(std::abs(a.vx_mps), r.serve.max_vx_mps);
}

TEST_F(Refereed, FirstServeComesAfterTheKickoffDelay) {
  start(MatchRules{});
  EXPECT_EQ(match.phase(), MatchPhase::Waiting);
  ASSERT_TRUE(until_action(2.0));
  // The clock starts at the first update (t = 1 ms); the serve within one step of 0.5 s later.
  EXPECT_NEAR(actions[0].time_s, 0.001 + rules.kickoff_delay_s, 1e-9);
  expect_a_serve(model, rules, actions[0].action, actions[0].action.receiver);
  EXPECT_EQ(match.phase(), MatchPhase::Serving);
  ASSERT_EQ(count(MatchEventType::Kickoff), 1);
  tick();
  EXPECT_EQ(match.phase(), MatchPhase::InPlay);
  EXPECT_TRUE(state.ball.in_play);
}

TEST_F(Refereed, AfterAGoalTheConcedingSideIsServedOnceThePauseIsOver) {
  start(MatchRules{});
  ASSERT_TRUE(until_action(2.0));
  tick();
  shoot_at(0);  // home concedes
  double goal_s = -1;
  for (int i = 0; i < 200 && goal_s < 0; ++i) {
    tick();
    for (const MatchEvent& e : match.events())
      if (e.type == MatchEventType::Goal) goal_s = e.time_s;
  }
  ASSERT_GT(goal_s, 0);
  EXPECT_EQ(match.phase(), MatchPhase::GoalPause);
  EXPECT_EQ(match.score()[1], 1);
  ASSERT_TRUE(until_action(3.0));
  // goal_pause_s (1 s) after the goal, to the step.
  EXPECT_NEAR(actions.back().time_s - goal_s, rules.goal_pause_s, 1e-9);
  expect_a_serve(model, rules, actions.back().action, 0);
  // Serves alternate walls.
  EXPECT_EQ(std::signbit(actions[0].action.y_m), !std::signbit(actions[1].action.y_m));
}

TEST_F(Refereed, AlternateServesGoToEachSideInTurn) {
  MatchRules r;
  r.serve.to = ServeTo::Alternate;
  start(r);
  ASSERT_TRUE(until_action(2.0));
  const int first = actions[0].action.receiver;
  for (int goal = 0; goal < 3; ++goal) {
    tick();
    shoot_at(goal % 2);
    ASSERT_TRUE(until_action(3.0));
  }
  for (size_t i = 0; i < actions.size(); ++i)
    EXPECT_EQ(actions[i].action.receiver, (first + static_cast<int>(i)) % 2) << "serve " << i;
}

TEST_F(Refereed, StuckBallIsReservedAfterTheSimulatorsStuckEvent) {
  MatchRules r;
  r.stuck_reserve_s = 0.5;
  start(r);
  ASSERT_TRUE(until_action(2.0));
  tick();
  // At rest midway between the home goalie (-0.525) and defense (-0.375): out of every
  // figure's reach (0.068 m), so the simulator reports it stuck after physics.stuck_time_s.
  place_ball(state, -0.45, 0.1);
  const double placed_s = state.time_s;
  double stuck_s = -1;
  for (int i = 0; i < 2000 && stuck_s < 0; ++i) {
    tick();
    for (const Event& e : events)
      if (e.type == EventType::Stuck) stuck_s = e.time_s;
  }
  ASSERT_GT(stuck_s, 0);
  EXPECT_NEAR(stuck_s - placed_s, model.config.physics.stuck_time_s, 0.002);
  ASSERT_EQ(count(MatchEventType::StuckReserve), 1);
  EXPECT_EQ(log.back().side, 0);  // it lay on the home half
  ASSERT_TRUE(until_action(2.0));
  EXPECT_NEAR(actions.back().time_s - stuck_s, r.stuck_reserve_s, 1e-9);
  expect_a_serve(model, r, actions.back().action, 0);
  EXPECT_EQ(match.snapshot().stuck_reserves, 1);
}

TEST_F(Refereed, BallAtRestWithinReachIsReservedAfterTheIdleTime) {
  MatchRules r;
  r.idle_reserve_s = 2.0;
  start(r);
  ASSERT_TRUE(until_action(2.0));
  tick();
  // 40 mm in front of the raised home attack: within its reach, so never "stuck".
  place_ball(state, 0.225 + 0.04, 0.1);
  ASSERT_TRUE(ball_reachable(model, state.ball.x_m, state.ball.y_m));
  const double rest_s = state.time_s;
  ASSERT_TRUE(until_action(5.0));
  EXPECT_NEAR(actions.back().time_s - rest_s, r.idle_reserve_s, 0.002);
  EXPECT_EQ(count(MatchEventType::StuckReserve), 1);
  expect_a_serve(model, r, actions.back().action, 1);
}

TEST_F(Refereed, MatchEndsWhenASideReachesFirstTo) {
  MatchRules r;
  r.first_to = 2;
  start(r);
  for (int goal = 0; goal < 2; ++goal) {
    ASSERT_TRUE(until_action(3.0));
    tick();
    shoot_at(1);  // home scores
  }
  ASSERT_TRUE(until_action(1.0));
  EXPECT_EQ(actions.back().action.kind, Action::Kind::RemoveBall);
  EXPECT_FALSE(state.ball.in_play);
  EXPECT_TRUE(match.ended());
  EXPECT_EQ(match.snapshot().end_reason, EndReason::FirstTo);
  EXPECT_EQ(match.snapshot().winner, 0);
  ASSERT_EQ(count(MatchEventType::End), 1);
  EXPECT_EQ(log.back().side, 0);
  // Nothing more happens, however long the table runs.
  const size_t n = actions.size();
  run_for(3.0);
  EXPECT_EQ(actions.size(), n);
  EXPECT_EQ(count(MatchEventType::End), 1);
}

TEST_F(Refereed, MatchEndsAtTheTimeLimit) {
  MatchRules r;
  r.time_limit_s = 3.0;
  start(r);
  run_for(2.99);
  EXPECT_FALSE(match.ended());
  run_for(0.02);
  ASSERT_TRUE(match.ended());
  EXPECT_EQ(match.snapshot().end_reason, EndReason::TimeLimit);
  EXPECT_EQ(match.snapshot().winner, -1);  // 0:0, a draw
  // At 3 s after the first update, to the step.
  EXPECT_NEAR(log.back().time_s, 0.001 + 3.0, 1e-9);
}

TEST_F(Refereed, ScoreIsAlwaysTheTables) {
  start(MatchRules{});
  ASSERT_TRUE(until_action(2.0));
  tick();
  // The Goal events are lost (a referee missed samples): the score still counts both goals.
  state.score = {2, 0};
  state.ball.in_play = false;
  const Action a = match.update(model, state, {});
  EXPECT_EQ(match.score()[0], 2);
  int goals = 0;
  for (const MatchEvent& e : match.events()) goals += e.type == MatchEventType::Goal && e.side == 0;
  EXPECT_EQ(goals, 2);
  EXPECT_EQ(match.phase(), MatchPhase::GoalPause);
  EXPECT_EQ(a.kind, Action::Kind::None);
  // In a played match the two counts never part.
  start(MatchRules{});
  state = initial_state(model);
  raise_all_rods();
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(until_action(3.0));
    tick();
    shoot_at(i % 2);
    run_for(0.2);
    EXPECT_EQ(match.score(), state.score);
  }
}

TEST_F(Refereed, LostServeIsAskedAgain) {
  start(MatchRules{});
  run_for(1.1, /*apply_actions=*/false);  // the serve never reaches the simulator
  ASSERT_EQ(actions.size(), 2u);
  EXPECT_NEAR(actions[1].time_s - actions[0].time_s, rules.serve.retry_s, 1e-9);
  EXPECT_EQ(actions[1].action.vy_mps, actions[0].action.vy_mps);  // the same serve
  EXPECT_EQ(match.snapshot().serves, 1);                          // retries not counted
  EXPECT_EQ(match.phase(), MatchPhase::Serving);
  tick();  // now it arrives
  apply(actions[1].action, state);
  tick();
  EXPECT_EQ(match.phase(), MatchPhase::InPlay);
}

TEST(Match, ServesAreDeterministicFromTheSeed) {
  const TableModel model = build_model(TableConfig::defaults());
  auto first_serve = [&](uint64_t seed) {
    MatchRules r;
    r.seed = seed;
    Match m(r);
    TableState s = initial_state(model);
    for (int i = 0; i < 1000; ++i) {
      s.time_s += model.step_s;
      const Action a = m.update(model, s, {});
      if (a.serve()) return a;
    }
    return Action{};
  };
  const Action a = first_serve(4), b = first_serve(4), c = first_serve(5);
  EXPECT_EQ(a.vy_mps, b.vy_mps);
  EXPECT_EQ(a.vx_mps, b.vx_mps);
  EXPECT_NE(a.vy_mps, c.vy_mps);
}

TEST_F(Refereed, StateRoundTripsThroughItsPlainStructAndText) {
  MatchRules r;
  r.first_to = 3;
  start(r);
  ASSERT_TRUE(until_action(2.0));
  tick();
  shoot_at(0);
  run_for(0.3);  // in the goal pause
  const MatchSnapshot snap = match.snapshot();
  EXPECT_EQ(snap.phase, MatchPhase::GoalPause);
  const std::string text = encode(snap);
  const MatchSnapshot back = decode_match_snapshot(text);
  EXPECT_TRUE(back == snap);
  EXPECT_EQ(encode(back), text);
  EXPECT_EQ(back.serve_due_s, snap.serve_due_s);  // exact, not rounded
  EXPECT_EQ(back.rng, snap.rng);

  // A referee restarted from the snapshot does what the original does, step for step.
  Match resumed(r, back);
  TableState twin = state;
  for (int i = 0; i < 3000; ++i) {
    std::vector<Event> e1, e2;
    step(model, state, commands, &e1);
    step(model, twin, commands, &e2);
    const Action a1 = match.update(model, state, e1), a2 = resumed.update(model, twin, e2);
    ASSERT_EQ(a1.kind, a2.kind) << "step " << i;
    ASSERT_EQ(a1.vy_mps, a2.vy_mps);
    apply(a1, state), apply(a2, twin);
    if (i == 1000) shoot_at(1), twin = state;
  }
  EXPECT_TRUE(match.snapshot() == resumed.snapshot());
  EXPECT_GE(match.snapshot().serves, 2);
}

TEST(Match, SnapshotTextRefusalsNameTheKey) {
  std::string text = encode(MatchSnapshot{});
  EXPECT_THROW(decode_match_snapshot(text + ";extra=1"), std::invalid_argument);
  try {
    decode_match_snapshot(text.substr(text.find(';') + 1));  // phase missing
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("phase: missing"), std::string::npos) << e.what();
  }
  const size_t at = text.find("serve_due_s=");
  text.replace(at, text.find(';', at) - at, "serve_due_s=soon");
  try {
    decode_match_snapshot(text);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("serve_due_s: cannot read 'soon'"), std::string::npos)
        << e.what();
  }
}

TEST(MatchRules, LoadFromYamlWithEveryKeyChecked) {
  const auto root = config::Node::load_string(R"(
match:
  first_to: 7
  time_limit_s: 120
  goal_pause_s: 2
  stuck_reserve_s: 0.25
  idle_reserve_s: 0
  seed: 9
  serve: {to: alternate, x_offset_m: 0.03, min_speed_mps: 0.8, max_speed_mps: 1.2}
)",
                                              "rules.yaml");
  const MatchRules r = parse_match_rules(root.child("match"));
  EXPECT_EQ(r.first_to, 7);
  EXPECT_EQ(r.time_limit_s, 120);
  EXPECT_EQ(r.goal_pause_s, 2);
  EXPECT_EQ(r.stuck_reserve_s, 0.25);
  EXPECT_EQ(r.idle_reserve_s, 0);
  EXPECT_EQ(r.seed, 9u);
  EXPECT_EQ(r.serve.to, ServeTo::Alternate);
  EXPECT_EQ(r.serve.x_offset_m, 0.03);
  EXPECT_EQ(r.serve.max_vx_mps, ServeRules{}.max_vx_mps);  // absent: the default

  auto refusal = [](const std::string& yaml) {
    try {
      parse_match_rules(config::Node::load_string(yaml, "rules.yaml").child("match"));
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refusal("match: {serve: {speed_mps: 1}}").find("match.serve.speed_mps: unknown key"),
            std::string::npos);
  EXPECT_NE(refusal("match: {first_to: -1}").find("match.first_to: must be >= 0"),
            std::string::npos);
  EXPECT_NE(refusal("match: {serve: {min_speed_mps: 2, max_speed_mps: 1}}")
                .find("match.serve.max_speed_mps: must be >= min_speed_mps"),
            std::string::npos);
  EXPECT_NE(refusal("match: {serve: {to: winner}}").find("match.serve.to: must be one of"),
            std::string::npos);

  MatchRules bad;
  bad.goal_pause_s = -1;
  EXPECT_THROW(validate(bad), config::ConfigError);
  EXPECT_THROW(Match{bad}, config::ConfigError);
}

}  // namespace
}  // namespace foos::sim2d

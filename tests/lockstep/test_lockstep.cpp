// The lockstep protocol without processes: who owes which tick (periods, sensors, lost
// agents), how acks count, the wire bytes' typed values, and one side's control answering a
// tick only once its players have (lockstep::SideControl, what foos-control runs).
#include <gtest/gtest.h>

#include <cmath>

#include "foos/lockstep/roster.h"
#include "foos/lockstep/side_control.h"

namespace foos::lockstep {
namespace {

TEST(Lockstep, WireBytesHaveTypedValuesAndOthersNone) {
  EXPECT_EQ(kind_of(0), Kind::Register);
  EXPECT_EQ(kind_of(4), Kind::Resume);
  EXPECT_FALSE(kind_of(5).has_value());
  EXPECT_FALSE(kind_of(255).has_value());
  EXPECT_EQ(action_of(3), Action::Reset);
  EXPECT_FALSE(action_of(4).has_value());
  EXPECT_EQ(role_of(4), Role::Sensor);
  EXPECT_FALSE(role_of(5).has_value());
  EXPECT_STREQ(to_string(Role::Referee), "referee");
  EXPECT_STREQ(to_string(Action::PlaceBall), "place ball");
  EXPECT_STREQ(to_string(Kind::Ack), "ack");
}

TEST(Roster, AnAgentOwesTheTicksOfItsPeriodUntilItAnswers) {
  Roster r({Role::Control, Role::Referee});
  EXPECT_TRUE(r.add("ref", Role::Referee, kNoSide, 2));
  EXPECT_FALSE(r.add("ref", Role::Referee, kNoSide, 2));  // again: not new
  EXPECT_TRUE(r.answered(1));                             // not one of its ticks
  EXPECT_FALSE(r.answered(2));
  EXPECT_EQ(r.ack("ref", 2, 2), AckResult::Counted);
  EXPECT_TRUE(r.answered(2));
  EXPECT_TRUE(r.answered(3));
  EXPECT_FALSE(r.answered(4));
  r.add("player", Role::Player, 0, 1);  // listed, not waited for
  EXPECT_EQ(r.waited_count(), 1);
  EXPECT_EQ(r.count(Role::Player), 1);
  EXPECT_TRUE(r.answered(3));
  r.remove("ref");
  EXPECT_TRUE(r.answered(4));
}

TEST(Roster, APeriodOfZeroCountsAsOne) {
  Roster r({Role::Control});
  r.add("c", Role::Control, 0, 0);
  EXPECT_EQ(r.find("c")->period_ticks, 1u);
  EXPECT_FALSE(r.answered(7));
}

TEST(Roster, RepeatedAndFutureAcksDoNotCount) {
  Roster r({Role::Referee});
  r.add("ref", Role::Referee, kNoSide, 1);
  EXPECT_EQ(r.ack("ref", 5, 5), AckResult::Counted);
  EXPECT_EQ(r.ack("ref", 5, 6), AckResult::Repeated);
  EXPECT_EQ(r.ack("ref", 4, 6), AckResult::Repeated);
  EXPECT_EQ(r.ack("ref", 9, 6), AckResult::Future);  // a previous run's tick
  EXPECT_EQ(r.ack("nobody", 6, 6), AckResult::Unknown);
  EXPECT_EQ(r.ack("ref", 6, 6), AckResult::Counted);
  // A restarted table counts from 0 again: an answer beyond the current tick is no repeat.
  EXPECT_EQ(r.ack("ref", 0, 0), AckResult::Counted);
  EXPECT_EQ(r.find("ref")->answered_tick, 0u);
}

TEST(Roster, ASensorOwesOnlyTicksWithFrames) {
  Roster r({Role::Sensor});
  r.add("vision", Role::Sensor, kNoSide, 1);
  EXPECT_TRUE(r.answered(3, /*tick_has_frames=*/false));
  EXPECT_FALSE(r.answered(3, true));
}

TEST(Roster, ASilentAgentIsGivenUpOnAndWaitedForAgainOnceItAnswers) {
  Roster r({Role::Control, Role::Referee});
  r.add("home", Role::Control, 0, 1);
  r.add("ref", Role::Referee, kNoSide, 1);
  r.ack("ref", 1, 1);
  EXPECT_EQ(r.give_up(1), std::vector<std::string>{"home"});
  EXPECT_TRUE(r.find("home")->lost);
  EXPECT_TRUE(r.answered(2 - 1));
  EXPECT_FALSE(r.answered(2));  // the referee owes 2; the lost control does not
  r.ack("ref", 2, 2);
  EXPECT_TRUE(r.answered(2));
  r.answer_all(Role::Control, 0, 3);  // home's motor command for tick 3
  EXPECT_FALSE(r.find("home")->lost);
  EXPECT_FALSE(r.answered(4));
}

TEST(Roster, AMotorCommandAnswersOnlyItsSidesControl) {
  Roster r({Role::Control});
  r.add("home", Role::Control, 0, 1);
  r.add("away", Role::Control, 1, 1);
  r.answer_all(Role::Control, 1, 8);
  EXPECT_EQ(r.find("away")->answered_tick, 8u);
  EXPECT_EQ(r.find("home")->answered_tick, kNever);
  EXPECT_FALSE(r.answered(8));
}

class SideControlTest : public ::testing::Test {
 protected:
  using Clock = SideControl::Clock;
  sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  SideControl control{control::SideController(model, 1), 1.0};
  Clock::time_point t0 = Clock::now();
  control::TableFeedback at(double time_s) {
    control::TableFeedback f;
    f.time_s = time_s;
    return f;
  }
  static control::RodCommand power(double lateral) {
    control::RodCommand c;
    c.mode = control::Mode::Power;
    c.lateral = lateral;
    return c;
  }
};

TEST_F(SideControlTest, WithoutPlayersEveryTickIsAnsweredAtOnce) {
  EXPECT_FALSE(control.try_answer());
  control.on_feedback(0, at(0), t0);
  const auto a = control.try_answer();
  ASSERT_TRUE(a);
  EXPECT_EQ(a->tick, 0u);
  for (const auto& m : a->motors) EXPECT_TRUE(m.lateral.hold && m.rotary.hold);
  EXPECT_FALSE(control.try_answer());  // once
}

TEST_F(SideControlTest, ADecisionTickWaitsForThePlayerAndItsCommandIsMirrored) {
  control.on_player("p", Kind::Register, 2);
  control.on_feedback(0, at(0), t0);
  EXPECT_FALSE(control.try_answer());
  control.on_commands("p", 0, {{control::Role::Defense, power(0.4)}});
  const auto a = control.try_answer();
  ASSERT_TRUE(a);
  // Away: +0.4 in its side frame is -0.4 on the table.
  EXPECT_FALSE(a->motors[1].lateral.hold);
  EXPECT_FLOAT_EQ(a->motors[1].lateral.u, -0.4f);
  EXPECT_TRUE(a->motors[0].lateral.hold);
  // Tick 1 is not one of the player's: answered at once, the command still in force.
  control.on_feedback(1, at(0.01), t0);
  const auto b = control.try_answer();
  ASSERT_TRUE(b);
  EXPECT_FLOAT_EQ(b->motors[1].lateral.u, -0.4f);
  // Tick 2 waits again.
  control.on_feedback(2, at(0.02), t0);
  EXPECT_FALSE(control.try_answer());
  control.on_player("p", Kind::Unregister, 0);
  EXPECT_TRUE(control.try_answer());
}

TEST_F(SideControlTest, ARefusedCommandIsReportedAndTheRodHolds) {
  control.on_player("p", Kind::Register, 1);
  control.on_feedback(0, at(0), t0);
  control.on_commands("p", 0, {{control::Role::Attack, power(std::nan(""))}});
  const auto a = control.try_answer();
  ASSERT_TRUE(a);
  ASSERT_EQ(a->refusals.size(), 1u);
  EXPECT_NE(a->refusals[0].find("rod 3: lateral"), std::string::npos) << a->refusals[0];
  EXPECT_TRUE(a->motors[3].lateral.hold);
}

TEST_F(SideControlTest, ASilentPlayerIsGivenUpOnAfterTheTimeout) {
  control.on_player("p", Kind::Register, 1);
  control.on_feedback(4, at(0.04), t0);
  EXPECT_TRUE(control.give_up(t0 + std::chrono::milliseconds(999)).empty());
  EXPECT_EQ(control.give_up(t0 + std::chrono::milliseconds(1001)), std::vector<std::string>{"p"});
  const auto a = control.try_answer();
  ASSERT_TRUE(a);
  EXPECT_EQ(a->tick, 4u);
  // Lost: tick 5 is not waited for; its answer brings it back.
  control.on_feedback(5, at(0.05), t0);
  EXPECT_TRUE(control.try_answer());
  control.on_commands("p", 5, {});
  control.on_feedback(6, at(0.06), t0);
  EXPECT_FALSE(control.try_answer());
}

// A resumed simulator (epoch 1, its ticks from the saved 40 on, below the 60 answered): the
// player's old answers do not answer the new run's ticks, its commands of the new epoch that
// came before the new feedback are kept for it, the old run's are dropped as stale, and the
// answer carries the new epoch.
TEST_F(SideControlTest, ANewEpochRestartsThePlayersAnswers) {
  control.on_player("p", Kind::Register, 1);
  control.on_feedback(60, at(0.6), t0);
  control.on_commands("p", 60, {});
  ASSERT_TRUE(control.try_answer());
  control.on_commands("p", 40, {{control::Role::Attack, power(0.5)}}, 1);  // heard it first
  control.on_feedback(40, at(0.4), t0, 1);
  const auto a = control.try_answer();
  ASSERT_TRUE(a);
  EXPECT_EQ(a->tick, 40u);
  EXPECT_EQ(a->epoch, 1u);
  EXPECT_FLOAT_EQ(a->motors[3].lateral.u, -0.5f);  // away: mirrored
  control.on_commands("p", 61, {}, 0);  // the old run's, late: kept aside, answers nothing
  control.on_feedback(41, at(0.41), t0, 1);
  EXPECT_FALSE(control.try_answer());  // 41 waits for the player, whatever it answered before
  control.on_commands("p", 41, {}, 1);
  EXPECT_TRUE(control.try_answer());
  // A simulator started afresh (same epoch, ticks from 0): a new run too; the old run's
  // command is dropped then.
  control.on_feedback(0, at(0), t0, 1);
  EXPECT_FALSE(control.try_answer());
  EXPECT_EQ(control.stale_commands(), 1u);
}

TEST_F(SideControlTest, ANewerTickReplacesAPendingOne) {
  control.on_player("p", Kind::Register, 1);
  control.on_feedback(7, at(0.07), t0);
  control.on_feedback(8, at(0.08), t0);
  EXPECT_EQ(control.pending_tick(), 8u);
  control.on_commands("p", 7, {});
  EXPECT_FALSE(control.try_answer());  // 7's answer does not answer 8
  control.on_commands("p", 8, {});
  const auto a = control.try_answer();
  ASSERT_TRUE(a);
  EXPECT_EQ(a->tick, 8u);
  EXPECT_DOUBLE_EQ(a->time_s, 0.08);
}

}  // namespace
}  // namespace foos::lockstep

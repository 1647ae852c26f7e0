// service::TableReset, the experiments' side of a table reset: it holds until the simulator's
// Reset event for the latest reset comes back, and sends the reset again (acking the current
// tick) every resend_after_s of table time until then.
#include <gtest/gtest.h>

#include <mutex>
#include <vector>

#include "child_process.h"
#include "foos/service/convert.h"
#include "foos/service/table_reset.h"
#include "foos/sim2d/step.h"
#include "foos/sim2d/table_model.h"

namespace foos {
namespace {

using namespace std::chrono_literals;

msg::TableState state_at(uint64_t tick, std::vector<double> reset_events = {}) {
  msg::TableState m;
  m.table_id("t1");
  m.tick(tick);
  m.time_s(0.01 * static_cast<double>(tick));
  for (double acked : reset_events) {
    msg::SimEvent e;
    e.type(static_cast<uint8_t>(sim2d::EventType::Reset));
    e.time_s(m.time_s() - 0.01);
    e.value(acked);
    m.events().push_back(e);
  }
  return m;
}

class TableResetTest : public ::testing::Test {
 protected:
  void SetUp() override { testing::use_private_domain(); }
};

TEST_F(TableResetTest, HoldsUntilTheLatestResetsEventAndSendsItAgainMeanwhile) {
  bus::Participant p("test");
  service::SimControlWriter writer(p, bus::kSimControlTopic);
  std::mutex mutex;
  std::vector<msg::SimControl> sent;
  bus::Reader<msg::SimControl, msg::SimControlPubSubType> reader(p, bus::kSimControlTopic,
                                                                 [&](msg::SimControl&& m) {
                                                                   std::lock_guard l(mutex);
                                                                   sent.push_back(std::move(m));
                                                                 });
  ASSERT_TRUE(writer.wait_for_readers(1, 10000ms));
  auto sent_ticks = [&] {
    std::lock_guard l(mutex);
    std::vector<uint64_t> ticks;
    for (const auto& c : sent) ticks.push_back(c.tick());
    return ticks;
  };

  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  sim2d::TableState s = sim2d::initial_state(model);
  sim2d::place_ball(s, 0.1, -0.05, 0.3, 0.0);
  sim2d::place_rod(model, s, 2, 0.02, 0.4);
  const msg::SimControl registration =
      service::registration("t1", "foos-agent.home", lockstep::Role::Player, 0, 2);
  service::TableReset reset(writer, 0.5);
  EXPECT_FALSE(reset.pending());
  reset.send(service::reset_message(registration, s, 10, 0), 0.10);
  EXPECT_TRUE(reset.pending());
  ASSERT_TRUE(testing::eventually([&] { return sent_ticks().size() == 1; }, 5s));
  {
    std::lock_guard l(mutex);
    const msg::SimControl& c = sent[0];
    EXPECT_EQ(c.agent_id(), "foos-agent.home");
    EXPECT_EQ(c.kind(), 2);
    EXPECT_EQ(c.action(), 3);
    EXPECT_TRUE(c.ball_in_play());
    EXPECT_EQ(c.x_m(), 0.1);
    EXPECT_EQ(c.y_m(), -0.05);
    EXPECT_EQ(c.vx_mps(), 0.3);
    EXPECT_EQ(c.rod_lateral_m()[2], s.rods[2].lateral.position);
    EXPECT_EQ(c.rod_angle_rad()[2], s.rods[2].rotary.position);
  }

  // No event yet, 0.48 s after: still pending, nothing sent again.
  std::string what;
  double at = -1;
  EXPECT_FALSE(reset.arrived(state_at(58), &at, &what));
  EXPECT_TRUE(what.empty());
  EXPECT_TRUE(reset.pending());
  // 0.5 s after: sent again, acking tick 60, and said once.
  EXPECT_FALSE(reset.arrived(state_at(60), &at, &what));
  EXPECT_NE(what.find("the reset of tick 10 is not in"), std::string::npos) << what;
  EXPECT_FALSE(reset.arrived(state_at(110), &at, &what));
  EXPECT_TRUE(what.empty());  // the second resend is not logged again
  EXPECT_EQ(reset.resends(), 2u);
  ASSERT_TRUE(testing::eventually([&] { return sent_ticks().size() == 3; }, 5s));
  EXPECT_EQ(sent_ticks(), std::vector<uint64_t>({10, 60, 110}));
  // The first reset's event arriving late does not count: the latest would reset again.
  EXPECT_FALSE(reset.arrived(state_at(112, {10.0}), &at, &what));
  EXPECT_TRUE(reset.pending());
  // The latest's does, with the event's time.
  EXPECT_TRUE(reset.arrived(state_at(114, {60.0, 110.0}), &at, &what));
  EXPECT_DOUBLE_EQ(at, 1.13);
  EXPECT_FALSE(reset.pending());
  // Not pending: nothing arrives, nothing is sent.
  EXPECT_FALSE(reset.arrived(state_at(300), &at, &what));
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(sent_ticks().size(), 3u);
}

}  // namespace
}  // namespace foos

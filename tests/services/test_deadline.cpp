// DEADLINE on the state and command topics in real time (FOOS_CLOCK=realtime, bus/qos.h): a
// reader counts each period that passes without a sample of its table, and foos/diagnostics
// carries the count; in lockstep there is no deadline.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <thread>

#include "child_process.h"
#include "foos/bus/bus.h"
#include "foos/service/convert.h"
#include "foos/service/validate.h"

namespace foos {
namespace {

using namespace std::chrono_literals;

uint64_t missed(const std::string& topic) {
  for (const bus::GuardCounts& c : bus::guard_counts())
    if (c.topic == topic) return c.deadlines_missed;
  return 0;
}

TEST(Deadline, InRealTimeAReaderCountsEachPeriodWithoutASampleOfItsTable) {
  testing::use_private_domain();
  ::setenv("FOOS_CLOCK", "realtime", 1);
  bus::Participant sim("deadline-sim"), player("deadline-player");
  bus::Writer<msg::TableState, msg::TableStatePubSubType> writer(sim, bus::kTableStateTopic);
  std::atomic<int> got{0};
  bus::Reader<msg::TableState, msg::TableStatePubSubType> reader(
      player, bus::kTableStateTopic, [&](msg::TableState&&) { ++got; }, false,
      service::checked<msg::TableState>("t"));
  ::unsetenv("FOOS_CLOCK");
  ASSERT_TRUE(writer.wait_for_readers(1, 20000ms));
  const uint64_t before = missed(bus::kTableStateTopic);
  msg::TableState m;
  m.table_id("t");
  // 20 states at 50 Hz, twice the deadline's rate: none missed.
  for (int i = 0; i < 20; ++i) {
    m.tick(2 * i);
    writer.write(m);
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_TRUE(testing::eventually([&] { return got.load() == 20; }));
  EXPECT_EQ(missed(bus::kTableStateTopic) - before, 0u);
  // A silence of 0.45 s: 4 periods of 0.1 s pass without a state (the table stalled).
  const auto silence = 450ms;
  std::this_thread::sleep_for(silence);
  m.tick(40);
  writer.write(m);
  ASSERT_TRUE(testing::eventually([&] { return got.load() == 21; }));
  const uint64_t periods = missed(bus::kTableStateTopic) - before;
  const double expected = std::chrono::duration<double>(silence).count() / bus::kDeadlinePeriodS;
  EXPECT_NEAR(static_cast<double>(periods), expected, 1.0);  // 4 ± 1: the timer's phase
  // foos/diagnostics carries it by topic.
  const msg::Diagnostics d = service::diagnostics("t", "deadline-player", 0.0,
                                                  service::DropCounter("deadline-player"), 0.0, 0);
  bool listed = false;
  for (const msg::DropKind& k : d.deadlines_missed())
    listed |= k.kind() == bus::kTableStateTopic && k.count() >= periods;
  EXPECT_TRUE(listed);
}

TEST(Deadline, LockstepHasNone) {
  ::unsetenv("FOOS_CLOCK");
  EXPECT_EQ(bus::reader_qos(bus::kTableStateTopic).deadline().period,
            eprosima::fastrtps::c_TimeInfinite);
  ::setenv("FOOS_CLOCK", "realtime", 1);
  EXPECT_EQ(bus::reader_qos(bus::kTableStateTopic).deadline().period.to_ns(), 100000000);
  EXPECT_EQ(bus::writer_qos(bus::motor_command_topic(0)).deadline().period.to_ns(), 100000000);
  // Not on topics without a rate: registrations, the match.
  EXPECT_EQ(bus::reader_qos(bus::kSimControlTopic).deadline().period,
            eprosima::fastrtps::c_TimeInfinite);
  ::unsetenv("FOOS_CLOCK");
}

}  // namespace
}  // namespace foos

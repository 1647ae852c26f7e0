// service::Announcer: when a service resends its registration on foos/sim_control.
#include <gtest/gtest.h>

#include "foos/service/announcer.h"

namespace foos::service {
namespace {

using namespace std::chrono_literals;

TEST(Announcer, DueAtOnceOnEveryNewReaderCountAndEveryPeriod) {
  Announcer a(2s);
  const Announcer::Clock::time_point t0{};
  EXPECT_TRUE(a.due(0, t0));        // the first check
  EXPECT_FALSE(a.due(0, t0 + 1s));  // nothing new within the period
  EXPECT_TRUE(a.due(1, t0 + 1s));   // a reader matched: at once
  EXPECT_FALSE(a.due(1, t0 + 2500ms));
  EXPECT_TRUE(a.due(1, t0 + 3001ms));  // the period ran out
  EXPECT_TRUE(a.due(0, t0 + 3002ms));  // a reader left (a restarted simulator rejoins next)
}

}  // namespace
}  // namespace foos::service

// Physical quantities of the table model against their expected values, each with its tolerance.
#include <gtest/gtest.h>

#include <cmath>

#include "foos/sim2d/step.h"

namespace foos::sim2d {
namespace {

class Table : public ::testing::Test {
 protected:
  TableModel model = build_model(TableConfig::defaults());
  TableState state = initial_state(model);
  MotorCommands hold = hold_all();
  std::vector<Event> events;

  // Rods out of the way: every figure raised horizontal, so the ball rolls under all of them.
  void raise_all_rods() {
    for (int r = 0; r < kRods; ++r) place_rod(model, state, r, 0.0, M_PI / 2);
  }
  void run(double seconds, const MotorCommands& c) {
    const int n = static_cast<int>(std::lround(seconds / model.step_s));
    for (int i = 0; i < n; ++i) step(model, state, c, &events);
  }
  void run(double seconds) { run(seconds, hold); }
  int count(EventType t) const {
    int n = 0;
    for (const Event& e : events) n += e.type == t;
    return n;
  }
};

TEST_F(Table, WallRebound) {
  raise_all_rods();
  place_ball(state, 0.0, 0.0, 0.0, 2.0);
  run(0.3);
  EXPECT_LT(state.ball.vy_mps, 0.0) << "ball went through the wall";
}

}  // namespace
}  // namespace foos::sim2d

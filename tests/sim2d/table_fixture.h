// A default table with helpers to set up and run a situation, shared by the sim2d tests.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "foos/sim2d/step.h"

namespace foos::sim2d::testing {

class Table : public ::testing::Test {
 protected:
  TableModel model = build_model(TableConfig::defaults());
  TableState state = initial_state(model);
  MotorCommands commands = hold_all();
  std::vector<Event> events;

  void use(const TableConfig& config) {
    model = build_model(config);
    state = initial_state(model);
  }
  // Every figure raised horizontal, so the ball rolls under all of them.
  void raise_all_rods() {
    for (int r = 0; r < kRods; ++r) place_rod(model, state, r, 0.0, M_PI / 2);
  }
  // Steps for `seconds`; `each` (if given) sees the state after every step.
  void run(double seconds, const std::function<void()>& each = {}) {
    const int n = static_cast<int>(std::lround(seconds / model.step_s));
    for (int i = 0; i < n; ++i) {
      step(model, state, commands, &events);
      if (each) each();
    }
  }
  int count(EventType t) const {
    int n = 0;
    for (const Event& e : events) n += e.type == t;
    return n;
  }
  double ball_speed() const { return std::hypot(state.ball.vx_mps, state.ball.vy_mps); }
  static int rod(int side, Role role) { return side * kRodsPerSide + static_cast<int>(role); }
};

}  // namespace foos::sim2d::testing

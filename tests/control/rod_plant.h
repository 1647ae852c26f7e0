// A model of one rod's two drives as the simulator runs them, for closed-loop controller tests:
// actuation latency, first-order lag on the power, acceleration-limited speed servo, hold as
// braking at full deceleration, and the bumpers at the ends of the lateral travel.
#pragma once

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "foos/control/rod_command.h"
#include "foos/control/rod_controller.h"

namespace foos::control::testing {

struct AxisPlantParams {
  double max_speed = 3.5;    // per s at u = 1 (m/s or rad/s)
  double max_accel = 100.0;  // per s²
  double latency_s = 0.010;  // from command to the drive acting on it
  double lag_s = 0.005;      // first-order lag on the power
  double travel = std::numeric_limits<double>::infinity();  // ± bumper position
};

class AxisPlant {
 public:
  explicit AxisPlant(const AxisPlantParams& p) : p_(p) {}

  void command(const AxisOutput& out, double now_s) {
    queue_.push_back({now_s + p_.latency_s, out});
  }

  void step(double dt_s) {
    // Half a step of slack so that a command due "now" is not lost to rounding.
    while (!queue_.empty() && queue_.front().due_s <= time_s_ + 0.5 * dt_s) {
      active_ = queue_.front().out;
      queue_.pop_front();
    }
    double speed_setpoint = 0;
    if (active_.hold) {
      u_lagged_ = 0;
    } else {
      u_lagged_ += (active_.u - u_lagged_) * (1 - std::exp(-dt_s / p_.lag_s));
      speed_setpoint = u_lagged_ * p_.max_speed;
    }
    const double dv_max = p_.max_accel * dt_s;
    speed_ += std::clamp(speed_setpoint - speed_, -dv_max, dv_max);
    position_ += speed_ * dt_s;
    if (std::abs(position_) >= p_.travel) {
      position_ = std::copysign(p_.travel, position_);
      if (speed_ * position_ > 0) speed_ = 0;
    }
    time_s_ += dt_s;
  }

  double position() const { return position_; }
  double speed() const { return speed_; }
  void set_position(double x) { position_ = x; }

 private:
  struct Pending {
    double due_s;
    AxisOutput out;
  };
  AxisPlantParams p_;
  std::deque<Pending> queue_;
  AxisOutput active_;  // hold until the first command is due
  double u_lagged_ = 0;
  double speed_ = 0;
  double position_ = 0;
  double time_s_ = 0;
};

inline AxisPlantParams lateral_plant(double travel_m) {
  return {.max_speed = 3.5, .max_accel = 100.0, .travel = travel_m};
}
inline AxisPlantParams rotary_plant() {
  return {.max_speed = 80.0, .max_accel = 4000.0};
}

// The controller at 1 kHz on the plant at 10 kHz.
class ClosedLoop {
 public:
  static constexpr double kControl_s = 0.001;
  static constexpr int kSubsteps = 10;

  ClosedLoop(const ControllerConfig& config, const AxisPlantParams& lateral,
             const AxisPlantParams& rotary)
      : controller(config), lateral_plant(lateral), rotary_plant(rotary) {}

  // One control period: feedback, controller, command to the plant, plant steps.
  RodOutput tick() {
    const RodFeedback fb{time_s, lateral_plant.position(), rotary_plant.position()};
    const RodOutput out = controller.update(fb);
    lateral_plant.command(out.lateral, time_s);
    rotary_plant.command(out.rotary, time_s);
    for (int i = 0; i < kSubsteps; ++i) {
      lateral_plant.step(kControl_s / kSubsteps);
      rotary_plant.step(kControl_s / kSubsteps);
    }
    ++ticks_;
    time_s = ticks_ * kControl_s;  // counted, not summed, so that times stay exact
    return out;
  }

  RodController controller;
  AxisPlant lateral_plant, rotary_plant;
  double time_s = 0;

 private:
  long ticks_ = 0;
};

}  // namespace foos::control::testing

#include "foos/control/pid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace foos::control {

namespace {

void demand_gain(const char* name, double v) {
  if (!(std::isfinite(v) && v >= 0))
    throw std::invalid_argument(std::string("Pid: ") + name + " must be finite and >= 0");
}

}  // namespace

Pid::Pid(const PidGains& gains, double output_limit) : gains_(gains), output_limit_(output_limit) {
  demand_gain("kp", gains.kp);
  demand_gain("ki", gains.ki);
  demand_gain("kd", gains.kd);
  demand_gain("integral_limit", gains.integral_limit);
  if (!(output_limit > 0 && output_limit <= 1))
    throw std::invalid_argument("Pid: output_limit must be in (0, 1]");
}

void Pid::reset() {
  integral_term_ = 0;
  last_measurement_ = 0;
  last_rate_ = 0;
  has_measurement_ = false;
}

double Pid::update(double target, double measurement, double dt_s) {
  if (!std::isfinite(target) || !std::isfinite(measurement)) return 0.0;
  const bool dt_ok = std::isfinite(dt_s) && dt_s > 0;
  if (has_measurement_ && dt_ok) last_rate_ = (measurement - last_measurement_) / dt_s;
  if (!has_measurement_ || dt_ok) last_measurement_ = measurement;
  has_measurement_ = true;
  return update_error(target - measurement, last_rate_, dt_s);
}

double Pid::update_error(double error, double measurement_rate, double dt_s) {
  if (!std::isfinite(error) || !std::isfinite(measurement_rate)) return 0.0;
  const double p = gains_.kp * error;
  const double d = -gains_.kd * measurement_rate;
  if (std::isfinite(dt_s) && dt_s > 0) {
    const double candidate = std::clamp(integral_term_ + gains_.ki * error * dt_s,
                                        -gains_.integral_limit, gains_.integral_limit);
    // Conditional integration: while the output saturates, integrate only what pulls it back.
    const double unclamped = p + candidate + d;
    const bool winding_up = std::abs(unclamped) > output_limit_ && error * unclamped > 0;
    if (!winding_up) integral_term_ = candidate;
  }
  const double out = p + integral_term_ + d;
  // Absurd but finite inputs can still overflow to inf - inf.
  if (std::isnan(out)) return 0.0;
  return std::clamp(out, -output_limit_, output_limit_);
}

}  // namespace foos::control

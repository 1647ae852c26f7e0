// PID for one rod axis: derivative on the measurement, conditional-integration anti-windup,
// output clamped to the normalised motor power.
#pragma once

namespace foos::control {

// Gains in output units (normalised power) per unit of error: per metre for the lateral axis,
// per radian for the rotary axis.
struct PidGains {
  double kp = 0;              // 1/unit
  double ki = 0;              // 1/(unit·s)
  double kd = 0;              // s/unit, on the measurement's rate
  double integral_limit = 0;  // max |integral term|, in output units
};

class Pid {
 public:
  // Throws std::invalid_argument for a negative or non-finite gain or an output_limit outside
  // (0, 1].
  explicit Pid(const PidGains& gains, double output_limit = 1.0);

  void reset();

  // Differentiates the measurement itself (no rate on the first call after reset()).
  double update(double target, double measurement, double dt_s);
  // For errors computed by the caller (a wrapped angle) with the measurement's rate from
  // elsewhere. The output is in [-output_limit, output_limit]; dt_s <= 0 or non-finite skips
  // the integration; a non-finite error or rate gives 0 and leaves the state alone.
  double update_error(double error, double measurement_rate, double dt_s);

  const PidGains& gains() const { return gains_; }
  double output_limit() const { return output_limit_; }
  double integral_term() const { return integral_term_; }  // output units

 private:
  PidGains gains_;
  double output_limit_;
  double integral_term_ = 0;  // ki·∫e dt, kept in output units so it stays bounded
  double last_measurement_ = 0;
  double last_rate_ = 0;  // measurement units per s
  bool has_measurement_ = false;
};

}  // namespace foos::control

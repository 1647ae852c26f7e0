#include <gtest/gtest.h>

#include <string>

#include "foos/control/controller_config.h"

namespace foos::control {
namespace {

using foos::config::ConfigError;
using foos::config::Node;

ControllerConfig load(const std::string& yaml) {
  return load_controller_config(Node::load_string(yaml, "table.yaml").child("control"));
}

std::string error_of(const std::string& yaml) {
  try {
    load(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ControllerConfig, AbsentKeysKeepTheDefaults) {
  const ControllerConfig c = load("other: 1\n");
  const ControllerConfig d;
  EXPECT_EQ(c.lateral_pid.kp, d.lateral_pid.kp);
  EXPECT_EQ(c.rotary_pid.kd, d.rotary_pid.kd);
  EXPECT_EQ(c.watchdog_s, d.watchdog_s);
  EXPECT_EQ(c.limits.max_lateral_speed_mps, d.motor.lateral_mps);
  EXPECT_EQ(c.limits.travel_margin_m, d.limits.travel_margin_m);
  EXPECT_NO_THROW(validate_controller_config(c));
}

TEST(ControllerConfig, ReadsEveryKey) {
  const ControllerConfig c = load(R"(
control:
  watchdog_s: 0.2
  travel_margin_m: 0.003
  lateral: {kp: 6, ki: 1, kd: 0.02, integral_limit: 0.1, motor_speed_mps: 3.0, max_speed_mps: 2.5}
  rotary: {kp: 0.3, ki: 0.5, kd: 0.001, integral_limit: 0.05, motor_speed_radps: 60,
           max_speed_radps: 40}
)");
  EXPECT_EQ(c.watchdog_s, 0.2);
  EXPECT_EQ(c.limits.travel_margin_m, 0.003);
  EXPECT_EQ(c.lateral_pid.kp, 6);
  EXPECT_EQ(c.lateral_pid.ki, 1);
  EXPECT_EQ(c.lateral_pid.kd, 0.02);
  EXPECT_EQ(c.lateral_pid.integral_limit, 0.1);
  EXPECT_EQ(c.motor.lateral_mps, 3.0);
  EXPECT_EQ(c.limits.max_lateral_speed_mps, 2.5);
  EXPECT_EQ(c.rotary_pid.kp, 0.3);
  EXPECT_EQ(c.rotary_pid.integral_limit, 0.05);
  EXPECT_EQ(c.motor.angular_radps, 60);
  EXPECT_EQ(c.limits.max_angular_speed_radps, 40);
}

TEST(ControllerConfig, ASlowerMotorLowersTheDefaultSpeedLimit) {
  const ControllerConfig c = load("control: {lateral: {motor_speed_mps: 2.0}}\n");
  EXPECT_EQ(c.limits.max_lateral_speed_mps, 2.0);
}

TEST(ControllerConfig, ErrorsNameFileAndKeyPath) {
  EXPECT_EQ(error_of("control: {lateral: {kp: -1}}\n"),
            "table.yaml: control.lateral.kp: must be >= 0, got -1");
  EXPECT_EQ(error_of("control: {watchdog_s: 0}\n"),
            "table.yaml: control.watchdog_s: must be > 0, got 0");
  EXPECT_EQ(
      error_of("control: {rotary: {max_speed_radps: 90}}\n"),
      "table.yaml: control.rotary.max_speed_radps: must be <= motor_speed_radps (80), got 90");
  EXPECT_EQ(error_of("control: {rotary: {kpp: 1}}\n"),
            "table.yaml: control.rotary.kpp: unknown key (did you mean 'kp'?)");
  EXPECT_EQ(error_of("control: {lateral: {kd: fast}}\n"),
            "table.yaml: control.lateral.kd: must be a number, got 'fast'");
  // travel_m belongs to the table's rods, not to the controller.
  EXPECT_EQ(error_of("control: {travel_m: 0.1}\n"), "table.yaml: control.travel_m: unknown key");
}

}  // namespace
}  // namespace foos::control

#include "foos/control/side_controller.h"

#include <stdexcept>
#include <string>

#include "foos/config/yaml_config.h"

namespace foos::control {

namespace {

int checked_side(int side) {
  if (side != 0 && side != 1)
    throw std::invalid_argument("SideController: side must be 0 (home) or 1 (away), got " +
                                std::to_string(side));
  return side;
}

std::array<ControllerConfig, kRodsPerSide> side_configs(const sim2d::TableModel& model, int side,
                                                        const ControllerConfig& base) {
  std::array<ControllerConfig, kRodsPerSide> c;
  for (int role = 0; role < kRodsPerSide; ++role)
    c[role] = rod_controller_config(model, sim2d::rod_of(side, static_cast<Role>(role)), base);
  return c;
}

AxisPrimitives mirrored(int side, AxisPrimitives p) {
  for (Primitive& s : p.steps) s.u = sim2d::rod_value_to_table_frame(side, s.u);
  return p;
}

}  // namespace

TableFeedback feedback_of(const sim2d::TableState& state) {
  TableFeedback f;
  f.time_s = state.time_s;
  for (int rod = 0; rod < sim2d::kRods; ++rod) {
    f.lateral_m[rod] = state.rods[rod].lateral.position;
    f.angle_rad[rod] = state.rods[rod].rotary.position;
  }
  return f;
}

sim2d::AxisCommand to_motor(const AxisOutput& a) {
  return a.hold ? sim2d::AxisCommand::hold_position() : sim2d::AxisCommand::power(a.u);
}

SideMotors to_motors(const SideOutput& output) {
  SideMotors m;
  for (int role = 0; role < kRodsPerSide; ++role)
    m[role] = {to_motor(output[role].lateral), to_motor(output[role].rotary)};
  return m;
}

ControllerConfig rod_controller_config(const sim2d::TableModel& model, int rod,
                                       const ControllerConfig& base) {
  if (rod < 0 || rod >= sim2d::kRods)
    throw std::invalid_argument("rod_controller_config: rod index " + std::to_string(rod) +
                                " is not in 0.." + std::to_string(sim2d::kRods - 1));
  ControllerConfig c = base;
  c.limits.travel_m = model.rods[rod].travel_m;
  try {
    validate_controller_config(c);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(e.what()) + " (rod " + sim2d::rod_id(rod) +
                                ", travel_m " + config::format_number(c.limits.travel_m) + ")");
  }
  return c;
}

RodCommand command_to_table_frame(int side, const RodCommand& c) {
  RodCommand t = c;
  switch (c.mode) {
    case Mode::Hold:
      break;
    case Mode::Power:
    case Mode::Discrete:
    case Mode::Target:
      t.lateral = sim2d::rod_value_to_table_frame(side, c.lateral);
      t.rotary = sim2d::rod_value_to_table_frame(side, c.rotary);
      break;
    case Mode::Primitives:
      t.lateral_primitives = mirrored(side, c.lateral_primitives);
      t.rotary_primitives = mirrored(side, c.rotary_primitives);
      break;
  }
  return t;
}

SideController::SideController(const sim2d::TableModel& model, int side,
                               const ControllerConfig& config)
    : side_(checked_side(side)),
      configs_(side_configs(model, side_, config)),
      rods_{RodController(configs_[0]), RodController(configs_[1]), RodController(configs_[2]),
            RodController(configs_[3])} {}

std::array<CommandResult, kRodsPerSide> SideController::command(
    const std::array<RodCommand, kRodsPerSide>& side_commands, double now_s) {
  std::array<CommandResult, kRodsPerSide> results;
  for (int role = 0; role < kRodsPerSide; ++role)
    results[role] = command(static_cast<Role>(role), side_commands[role], now_s);
  return results;
}

CommandResult SideController::command(Role role, const RodCommand& side_command, double now_s) {
  return command_table_frame(role, command_to_table_frame(side_, side_command), now_s);
}

CommandResult SideController::command_table_frame(Role role, const RodCommand& table_command,
                                                  double now_s) {
  return rod(role).set_command(table_command, now_s);
}

SideOutput SideController::update(const TableFeedback& fb) {
  SideOutput out;
  for (int role = 0; role < kRodsPerSide; ++role) {
    const int r = sim2d::rod_of(side_, static_cast<Role>(role));
    out[role] = rods_[role].update({fb.time_s, fb.lateral_m[r], fb.angle_rad[r]});
  }
  return out;
}

void SideController::reset(Role role) {
  const int k = static_cast<int>(role);
  rods_[k] = RodController(configs_[k]);
}

void SideController::reset() {
  for (int role = 0; role < kRodsPerSide; ++role) reset(static_cast<Role>(role));
}

std::uint64_t SideController::watchdog_trips() const {
  std::uint64_t n = 0;
  for (const RodController& r : rods_) n += r.watchdog_trips();
  return n;
}

std::uint64_t SideController::refused_commands() const {
  std::uint64_t n = 0;
  for (const RodController& r : rods_) n += r.refused_commands();
  return n;
}

}  // namespace foos::control

// One table's control loop in process: the two sides' controllers -> the motors -> the
// physics step, the controllers running every `control_steps` physics steps and their outputs
// held in between. The model and the state are the caller's, as in sim2d::step; the loop keeps
// the controllers and the motor commands. On DDS the same pieces run as separate processes:
// foos-control is one SideController per side, foos-sim the MotorInputs and the step.
//
// Used by the in-process match (PlayerTable), the learning tasks (RodTask), Star-Kick's rig and
// the scenario runner.
#pragma once

#include <array>
#include <vector>

#include "foos/control/side_controller.h"
#include "foos/sim2d/motor_inputs.h"

namespace foos::control {

struct LoopRates {
  // The controllers run every this many physics steps and their output is held in between: 1
  // is a 1 kHz controller at the default 1 ms step; 10 is foos-control over DDS at the default
  // --tick-steps 10.
  int control_steps = 1;
  // Players decide every this many physics steps (20: 50 Hz, Star-Kick's 20 ms cycle).
  int decision_steps = 20;
};

class TableLoop {
 public:
  // Throws std::invalid_argument for rates below 1 or a controller config invalid for one of
  // the model's rods.
  TableLoop(const sim2d::TableModel& model, const ControllerConfig& control = {},
            const LoopRates& rates = {});

  SideController& side(int side) { return sides_[side]; }
  const SideController& side(int side) const { return sides_[side]; }
  // Table rod `rod`'s controller (table frame).
  RodController& rod(int rod);
  const LoopRates& rates() const { return rates_; }

  // Whether the players decide before the step that starts from `state`.
  bool decision_due(const sim2d::TableState& state) const {
    return state.step_count % static_cast<uint64_t>(rates_.decision_steps) == 0;
  }

  // One physics step of (model, state): on a control step every controller reads the rods'
  // positions and its output becomes its motors' command; then sim2d::step, whose events are
  // appended to `events`.
  void step(const sim2d::TableModel& model, sim2d::TableState& state,
            std::vector<sim2d::Event>* events = nullptr);

  // Which rods the loop drives (all by default). An undriven rod's controller is not run and
  // its motors hold: a learning task that commands one rod pays for one controller a step.
  void drive_only(const std::vector<int>& rods);
  bool drives(int rod) const { return (driven_ >> rod) & 1u; }

  // Fresh controllers (no command, hold) and every motor holding: an episode's start.
  void reset();
  const sim2d::MotorCommands& motors() const { return motors_.commands(); }
  std::uint64_t watchdog_trips() const;

 private:
  LoopRates rates_;
  std::array<SideController, sim2d::kSides> sides_;
  sim2d::MotorInputs motors_;
  uint32_t driven_ = (1u << sim2d::kRods) - 1;  // bit r: rod r is driven
};

}  // namespace foos::control

#include "foos/control/table_loop.h"

#include <stdexcept>
#include <string>

namespace foos::control {

namespace {

const LoopRates& checked(const LoopRates& r) {
  if (r.control_steps < 1)
    throw std::invalid_argument("LoopRates.control_steps: must be >= 1, got " +
                                std::to_string(r.control_steps));
  if (r.decision_steps < 1)
    throw std::invalid_argument("LoopRates.decision_steps: must be >= 1, got " +
                                std::to_string(r.decision_steps));
  return r;
}

}  // namespace

TableLoop::TableLoop(const sim2d::TableModel& model, const ControllerConfig& control,
                     const LoopRates& rates)
    : rates_(checked(rates)),
      sides_{SideController(model, 0, control), SideController(model, 1, control)} {}

RodController& TableLoop::rod(int rod) {
  if (rod < 0 || rod >= sim2d::kRods)
    throw std::out_of_range("TableLoop::rod: no rod " + std::to_string(rod));
  return sides_[sim2d::rod_side(rod)].rod(sim2d::rod_role(rod));
}

void TableLoop::step(const sim2d::TableModel& model, sim2d::TableState& state,
                     std::vector<sim2d::Event>* events) {
  if (state.step_count % static_cast<uint64_t>(rates_.control_steps) == 0) {
    for (int r = 0; r < sim2d::kRods; ++r) {
      if (!drives(r)) continue;
      const sim2d::RodState& rs = state.rods[r];
      const RodOutput out = rod(r).update({state.time_s, rs.lateral.position, rs.rotary.position});
      motors_.set_rod(r, {to_motor(out.lateral), to_motor(out.rotary)}, state.time_s);
    }
  }
  sim2d::step(model, state, motors_.commands(), events);
}

void TableLoop::drive_only(const std::vector<int>& rods) {
  driven_ = 0;
  for (int r : rods) {
    if (r < 0 || r >= sim2d::kRods)
      throw std::out_of_range("TableLoop::drive_only: no rod " + std::to_string(r));
    driven_ |= 1u << r;
  }
  motors_.hold_all();
}

void TableLoop::reset() {
  for (SideController& s : sides_) s.reset();
  motors_.hold_all();
}

std::uint64_t TableLoop::watchdog_trips() const {
  return sides_[0].watchdog_trips() + sides_[1].watchdog_trips();
}

}  // namespace foos::control

// The paper's Fig. 8 set-up in sim2d: a pass from the midfield toward the middle figure of
// home.attack, the opponent's goalie blocking the direct shot, every other rod raised, and the
// rod driven through the control library's table loop. The robot sees the ball through
// BallSensor only.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <random>
#include <vector>

#include "foos/control/table_loop.h"
#include "foos/sim2d/step.h"
#include "foos/starkick/ball_model.h"

namespace foos::starkick {

// How a person passes the ball by hand (documented in docs/starkick.md): speed at release drawn
// from a normal distribution truncated to [min, max], straight along +x from the midfield. The
// spread is the paper's "intentional variations of speed": from a soft roll that barely reaches
// the rod to a firm one faster than the pin's capture speed (sim2d PinConfig, 1.0 m/s), which no
// waiting parameters can lock.
struct PassConfig {
  double x_m = -0.075;  // released at home.midfield's line (that rod raised)
  double y_m = 0.0;     // the lane of home.attack's middle figure
  double speed_mean_mps = 0.75;
  double speed_sigma_mps = 0.30;
  double speed_min_mps = 0.35;  // slower stops short of the waiting figure (0.15 m/s^2 rolling)
  double speed_max_mps = 1.30;  // faster is a throw, not a pass
  double vy_sigma_mps = 0.0;    // sideways drift of the pass
};

struct RepeatabilityConfig {
  // A command starts between 0 and this late (uniform): the drive electronics run their own
  // cycle, asynchronous to the learner's, and a motor's response depends on its state.
  double command_delay_max_s = 0.004;
  // Where the lateral drive actually stops when it positions the rod (Gaussian, sigma).
  double lateral_sigma_m = 0.001;
  // Where the rotary drive actually holds the waiting angle (Gaussian, sigma): gear backlash.
  double angle_sigma_rad = 0.01;
};

struct RigConfig {
  // Per-figure mechanical errors, uniform in [-range, range] per seed (the learner never reads
  // them); the defaults give the spread of right waiting parameters the paper measured.
  double angle_error_range_rad = 0.20;
  double x_error_range_m = 0.020;
  double y_error_range_m = 0.0;
  PassConfig pass;
  BallSensorConfig sensor;
  RepeatabilityConfig repeatability;
  double decision_period_s = 0.005;  // the learner acts at the camera's frame rate
  int rod = 3;                       // home.attack
  int figure_on_rod = 1;             // its middle figure
  double goalie_lateral_m = 0.0;     // away goalie's middle figure blocks the straight shot
};

// One table, one rod under a controller, the rest placed. Not copyable state is kept simple:
// a trial resets everything but the model.
class TableRig {
 public:
  TableRig(const RigConfig& config, uint64_t seed);

  const sim2d::TableModel& model() const { return model_; }
  const RigConfig& config() const { return config_; }
  const sim2d::TableState& state() const { return state_; }
  sim2d::TableState& state() { return state_; }
  const BallSensor& sensor() const { return sensor_; }
  // The rod's theoretical (calibrated) x and the figure's nominal y on the rod: what the robot
  // believes, errors excluded.
  double rod_x_m() const { return model_.rods[config_.rod].x_m; }
  double figure_nominal_y_m() const;
  // Index into model().figures of the active figure.
  int figure() const { return model_.rods[config_.rod].first_figure + config_.figure_on_rod; }

  // Resets the table: rods placed (the active one at lateral_m, angle_rad, each off by the
  // drives' drawn positioning error), no ball.
  void reset(double lateral_m, double angle_rad);
  // Puts the ball in play (true state); the sensor starts from scratch.
  void pass(double speed_mps, double vy_mps);
  double draw_pass_speed(std::mt19937_64& rng) const;

  // Sends a command to the active rod's controller. It is checked now and starts after a drawn
  // delay (RepeatabilityConfig::command_delay_max_s) while run() steps the table.
  control::CommandResult command(const control::RodCommand& c);
  control::RodFeedback feedback() const;
  // Runs physics for `duration_s`; calls on_tick every decision period (from the first step).
  // Returns the events of those steps. on_tick may return false to stop early.
  std::vector<sim2d::Event> run(double duration_s, const std::function<bool()>& on_tick = {});
  double time_s() const { return state_.time_s; }

 private:
  RigConfig config_;
  sim2d::TableModel model_;
  sim2d::TableState state_;
  control::TableLoop loop_;
  BallSensor sensor_;
  std::mt19937_64 rng_;  // the drives' non-repeatability
  double next_tick_s_ = 0;
  std::optional<control::RodCommand> pending_;  // sent, not started yet
  double pending_start_s_ = 0;
};

// The model a rig config and seed build (errors included); for tests and the error spread.
sim2d::TableModel rig_model(const RigConfig& config, uint64_t seed);

// A trial's table before the pass: every rod raised (every ball rolls under), the learning rod
// at (lateral_m, angle_rad), the away goalie upright at the rig's lateral, at rest. The
// in-process rig (with its repeatability errors added) and foos-starkick's reset on DDS both
// start a trial from it.
sim2d::TableState trial_table(const sim2d::TableModel& model, const RigConfig& config,
                              double lateral_m, double angle_rad);

}  // namespace foos::starkick

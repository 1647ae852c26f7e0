// Rule-based players, the common part: what a player sees (PlayerView), what it knows of the
// table (PlayerGeometry), the interfaces of a one-rod policy and of a side's player, and the
// side-frame conversions. Everything a player reads or writes is in its SIDE frame (docs/spec.md):
// its own goal at -x, attacking toward +x, so one player plays either side.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "foos/control/rod_command.h"
#include "foos/control/side_controller.h"
#include "foos/sim2d/frames.h"
#include "foos/sim2d/table_state.h"

namespace foos::control {

using sim2d::kRodsPerSide;
using sim2d::Role;

// Players decide at 50 Hz (Star-Kick's 20 ms cycle); the rod controllers run at 1 kHz.
inline constexpr double kDecisionPeriod_s = 0.02;

// One rod as a player knows it: nominal geometry from the table config (the mechanical errors
// of the model are what a calibration does not know, so a player does not see them).
struct RodGeometry {
  double x_m = 0;       // rod axis, side frame
  double travel_m = 0;  // ± centre to bumper
  int figures = 0;
  // Figure centres relative to the rod's lateral position, side frame, ascending.
  std::array<double, sim2d::kMaxFiguresPerRod> figure_y_m{};
};

struct PlayerGeometry {
  double half_length_m = 0, half_width_m = 0, goal_half_width_m = 0;
  double ball_radius_m = 0;
  double rolling_deceleration_mps2 = 0;  // the ball's constant slowing
  double contact_depth_m = 0;            // ball centre below the rod axis: the kick's lever
  double foot_length_m = 0;              // axis to toe
  double foot_half_width_m = 0, foot_half_thickness_m = 0;
  double block_angle_rad = 0;       // |angle| below which a foot blocks and kicks
  double roll_under_angle_rad = 0;  // |angle| above which the ball rolls under a foot
  double block_reach_x_m = 0;       // farthest ball centre from the axis a blocking foot hits
  double lateral_speed_mps = 0;     // lateral motor at power 1
  double angular_speed_radps = 0;   // rotary motor at power 1
  double latency_s = 0;             // actuation latency
  std::array<RodGeometry, kRodsPerSide> own, opponent;  // by role
};
// The table seen from `side`.
PlayerGeometry player_geometry(const sim2d::TableModel& model, int side);

// The one ball estimate of the project: what a player sees (side frame, in PlayerView), what
// Star-Kick's ball model predicts from (table frame) and what the vision service publishes on
// foos/ball; vision's tracker adds its covariance (vision::BallEstimateV).
struct BallEstimate {
  bool visible = false;  // false: no ball in play (or the tracker lost it)
  double x_m = 0, y_m = 0;
  double vx_mps = 0, vy_mps = 0;
  double capture_time_s = 0;  // of the newest detection used (table clock); the truth's: now
};

struct RodView {
  double lateral_m = 0;  // rod position, 0 = centred
  double angle_rad = 0;  // not wrapped; 0 hanging down, + swings the foot toward +x
};

// All a player may read, in its side frame. Over DDS the ball is the simulator's true ball or
// the vision service's estimate (foos/ball), so a player must not look at anything else of the
// table.
struct PlayerView {
  double time_s = 0;
  BallEstimate ball;
  std::array<RodView, kRodsPerSide> own;       // by role
  std::array<RodView, kRodsPerSide> opponent;  // the opponent's rods by their role
};

// What a table shows at one instant, table frame: the ball (if in play) and every rod's
// encoders; the same whether it comes from the simulator's state or from foos/table_state.
struct TableReading {
  double time_s = 0;
  bool ball_in_play = false;
  double ball_x_m = 0, ball_y_m = 0, ball_vx_mps = 0, ball_vy_mps = 0;
  std::array<double, sim2d::kRods> lateral_m{}, angle_rad{};
};
// The one conversion to a side's view.
PlayerView view_of(const TableReading& reading, int side);
// Ground truth: the ball as the simulator has it, the rods' encoders.
PlayerView view_of(const sim2d::TableModel& model, const sim2d::TableState& state, int side);
// A ball estimate in the table frame (a camera's) as `side` sees it; `visible` false: no ball.
BallEstimate ball_in_side_frame(bool visible, double x_m, double y_m, double vx_mps, double vy_mps,
                                int side);

// A target-mode command: lateral in [-1, 1] of the travel, angle in rad (side frame).
RodCommand target_command(double lateral_fraction, double angle_rad);

// One rod's policy (the paper-001 opponents). Seeded: reset(seed) then the same views give the
// same commands.
class RodPolicy {
 public:
  virtual ~RodPolicy() = default;
  virtual void reset(uint64_t seed) = 0;
  // Called every kDecisionPeriod_s with the newest view; the command is for this policy's rod.
  virtual RodCommand decide(const PlayerView& view) = 0;
  // Where the rod should start an episode (fraction of travel), drawn by reset(); an episode
  // set-up may place_rod there ("initialised at a random position", paper 001).
  virtual double start_lateral() const { return 0.0; }
  virtual std::string name() const = 0;
};

// A whole side: one command per own rod, by role.
class Player {
 public:
  virtual ~Player() = default;
  virtual void reset(uint64_t seed) = 0;
  // Called every kDecisionPeriod_s of table time.
  virtual std::array<RodCommand, kRodsPerSide> decide(const PlayerView& view) = 0;
  virtual std::string name() const = 0;
};

}  // namespace foos::control

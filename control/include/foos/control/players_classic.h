// A hand-coded full-table player in the style of KiRo and Star-Kick (paper 000): per rod it
// blocks, kicks, clears and gets out of the way, from the ball's position and velocity alone.
// Skills (reaction delay, aim noise, speed) make a strong and a weak preset.
#pragma once

#include <array>
#include <string>

#include "foos/control/players.h"
#include "foos/control/policy_random.h"

namespace foos::control {

struct ClassicSkill {
  std::string name = "custom";
  // The ball estimate it acts on is this old (vision, thinking); rounded to decisions.
  double reaction_delay_s = 0.02;
  bool compensates_delay = true;    // extrapolates the old estimate to now
  bool predicts_crossing = true;    // blocks where the ball will cross the rod, not where it is
  double aim_noise_rad = 0.03;      // std dev of a shot's direction
  bool aims_at_gaps = true;         // shoots through the widest gap (false: at the goal centre)
  double kick_power = 1.0;          // rotary power of a kick, fraction of the motor's max speed
  double lateral_speed = 1.0;       // positioning moves at most this fraction of the lateral max
  double position_noise_m = 0.002;  // std dev of a lateral placement error, redrawn every 0.2 s
  double max_kick_ball_speed_mps = 1.5;  // a faster ball is blocked, not kicked
  double wind_angle_rad = 0.6;           // how far a foot is drawn back before a kick
};

// Quick and accurate: 20 ms delay it compensates, aims through gaps, full-power kicks.
ClassicSkill classic_strong();
// Slow and sloppy: 100 ms delay it does not compensate, blocks where the ball is, aims at the
// goal centre with 0.15 rad of noise, kicks at 60 % and moves at half speed.
ClassicSkill classic_weak();
// "strong" or "weak"; throws std::invalid_argument.
ClassicSkill classic_skill(const std::string& name);

class ClassicPlayer : public Player {
 public:
  // What a rod is doing.
  enum class RodAction {
    Cover,    // upright, a figure between the ball and the own goal (or on the ball's path)
    Raise,    // the ball is behind it: horizontal, so the ball rolls under
    Align,    // a kick: moving to the aimed lateral position, foot drawn back
    Swing,    // a kick: rotary power forward until the foot has met the ball
    Recover,  // after a kick: back upright
  };

  ClassicPlayer(const PlayerGeometry& geometry, const ClassicSkill& skill);
  void reset(uint64_t seed) override;
  std::array<RodCommand, kRodsPerSide> decide(const PlayerView& view) override;
  std::string name() const override { return "classic_" + skill_.name; }

  const ClassicSkill& skill() const { return skill_; }
  RodAction action(Role role) const { return rods_[static_cast<int>(role)].action; }
  int kicks() const { return kicks_; }  // swings started since reset

 private:
  struct RodPlan {
    RodAction action = RodAction::Cover;
    double since_s = 0;         // when the action began
    double lateral_m = 0;       // the lateral target last sent (speed-limited)
    double noise_m = 0;         // the placement error in force
    double noise_until_s = -1;  // when it is drawn again
    double aim_offset_m = 0;    // Align/Swing: ball y minus foot centre y at impact
    double swing_end_rad = 0;   // Swing: the unwrapped angle where the foot meets the ball
    double swing_power = 0;     // Swing: rotary power
  };

  BallEstimate perceived_ball(const PlayerView& view) const;
  bool can_kick(int role, const BallEstimate& ball) const;
  void start_kick(int role, const BallEstimate& ball, const PlayerView& view);
  RodCommand kick_step(int role, const BallEstimate& ball, const PlayerView& view);
  RodCommand cover(int role, const BallEstimate& ball);
  double aim_angle(int role, const BallEstimate& ball, const PlayerView& view) const;
  RodCommand move_to(int role, double lateral_m, double angle_rad);
  RodCommand recover_command(int role, const RodView& rod) const;
  void start_swing(RodPlan& plan, double now_s, double end_rad, double power);

  PlayerGeometry geo_;
  ClassicSkill skill_;
  PolicyRandom random_;
  std::array<RodPlan, kRodsPerSide> rods_;
  int kicks_ = 0;

  // Past views for the reaction delay, newest at history_[(head_ - 1) mod size].
  static constexpr int kHistory = 32;  // 0.64 s at 50 Hz
  std::array<PlayerView, kHistory> history_;
  int head_ = 0, stored_ = 0;
};

// The lateral offset (m) of the ball's centre from the kicking foot's centre that sends the
// ball off at `angle_rad` from straight ahead (+ toward +y): a foot's corner deflects the
// ball. Measured on the default table's kick (PLAYERS.md); 0 below 0.01 rad, |angle| capped
// at 0.6 rad.
double kick_offset_for_angle(const PlayerGeometry& geometry, double angle_rad);

// Where the ball will be after dt_s: rolling resistance, side walls folded in (no loss), end
// walls ignored. Side frame.
BallEstimate predict_ball(const PlayerGeometry& geometry, const BallEstimate& ball, double dt_s);
// The ball's y when it reaches x_m, or its y where it stops when it never does.
double crossing_y(const PlayerGeometry& geometry, const BallEstimate& ball, double x_m);

}  // namespace foos::control

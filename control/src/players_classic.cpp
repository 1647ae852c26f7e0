#include "foos/control/players_classic.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "foos/control/policy_paper.h"
#include "foos/control/rod_controller.h"

namespace foos::control {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kGoalie = static_cast<int>(Role::Goalie);
constexpr int kDefense = static_cast<int>(Role::Defense);

// Kick zone along x, ball centre from the rod axis. In front, a drawn-back foot swinging
// forward meets the ball anywhere the blocking band reaches (block_reach_x, 0.068 m by
// default); just behind, a fast forward spin brings the foot down behind the ball. Farther
// back its toe only pins the ball (measured on the default table, PLAYERS.md). Tapping such a
// ball back with the back of the foot was tried and lost more goals than it made: a ball that
// stops there is left to the referee's re-serve.
constexpr double kKickBehind_m = -0.035;
constexpr double kKickAhead_m = 0.062;
// A ball this far behind the rod is out of its play: the rod is raised so it rolls under.
constexpr double kBehind_m = -0.04;
// From a swing's command to the foot meeting the ball: latency plus about 25 ms of swing.
constexpr double kSwingLead_s = 0.025;
// Lateral error that still counts as aligned for a kick, and more for a ball rolling along the
// rod, which the rod follows some 20 ms behind.
constexpr double kAligned_m = 0.004;
constexpr double kAlignedPerSpeed_s = 0.03;
// The least run-up (rad) a swing starts with; less gives a soft push or pins the ball.
constexpr double kRunUp_rad = 0.6;
// A foot coming down on a ball from above knocks it away only when fast: slower, it pins it.
constexpr double kMinSpinPower = 0.9;
constexpr double kRecover_s = 0.06;
constexpr double kMaxRecover_s = 0.3;
constexpr double kRecoverPower = 0.5;
constexpr double kMaxAlign_s = 0.5;
constexpr double kMaxSwing_s = 0.2;
constexpr double kNoiseHold_s = 0.2;
// A ball coming at a rod faster than this along x is blocked first, not kicked: a swing at it
// often misses with the foot drawn back. Without this rule the strong preset scored 124 and
// conceded 14 in 80 one-minute matches against the weak one; with it 176 and 6.
constexpr double kMaxKickApproach_mps = 0.5;
// A ball slower than this along x is not coming at the rod.
constexpr double kApproach_mps = 0.05;

double fold(double y, double limit) {
  // Mirror y into [-limit, limit], as a side wall reflects the ball.
  const double period = 4 * limit;
  double u = std::fmod(y + limit, period);
  if (u < 0) u += period;
  return u <= 2 * limit ? u - limit : 3 * limit - u;
}

// Measured: ball offset beyond the foot's edge, in ball radii, against the angle it leaves at
// (default table, 4-7 m/s kicks, wind-up 0.6 rad; the angle does not depend on the power).
constexpr std::array<double, 9> kOffsetRadii = {0.0,   0.057, 0.171, 0.286, 0.4,
                                                0.514, 0.629, 0.743, 0.857};
constexpr std::array<double, 9> kAngleDeg = {0.0, 1.1, 3.3, 5.4, 7.4, 9.2, 15.0, 24.1, 35.2};

RodCommand power_command(double lateral_u, double rotary_u) {
  RodCommand c;
  c.mode = Mode::Power;
  c.lateral = lateral_u;
  c.rotary = rotary_u;
  return c;
}

}  // namespace

double kick_offset_for_angle(const PlayerGeometry& g, double angle_rad) {
  const double deg = std::min(std::abs(angle_rad), 0.6) * 180.0 / kPi;
  if (deg < 0.01 * 180.0 / kPi) return 0.0;
  size_t i = 1;
  while (i + 1 < kAngleDeg.size() && kAngleDeg[i] < deg) ++i;
  const double f =
      std::clamp((deg - kAngleDeg[i - 1]) / (kAngleDeg[i] - kAngleDeg[i - 1]), 0.0, 1.0);
  const double radii = kOffsetRadii[i - 1] + f * (kOffsetRadii[i] - kOffsetRadii[i - 1]);
  return std::copysign(g.foot_half_width_m + radii * g.ball_radius_m, angle_rad);
}

BallEstimate predict_ball(const PlayerGeometry& g, const BallEstimate& b, double dt_s) {
  const double v = std::hypot(b.vx_mps, b.vy_mps);
  if (!b.visible || v < 1e-9 || dt_s <= 0) return b;
  const double a = g.rolling_deceleration_mps2;
  const double t = a > 0 ? std::min(dt_s, v / a) : dt_s;
  const double s = v * t - 0.5 * a * t * t;
  const double v_after = std::max(0.0, v - a * t);
  const double limit = g.half_width_m - g.ball_radius_m;
  BallEstimate p = b;
  p.x_m = b.x_m + b.vx_mps / v * s;
  const double y = b.y_m + b.vy_mps / v * s;
  p.y_m = fold(y, limit);
  // An odd number of wall bounces turns the y velocity round.
  const double bounces = std::floor((y + limit) / (2 * limit));
  const double vy_sign = std::fmod(std::abs(bounces), 2.0) == 1.0 ? -1.0 : 1.0;
  p.vx_mps = b.vx_mps / v * v_after;
  p.vy_mps = vy_sign * b.vy_mps / v * v_after;
  return p;
}

double crossing_y(const PlayerGeometry& g, const BallEstimate& b, double x_m) {
  const double v = std::hypot(b.vx_mps, b.vy_mps);
  const double limit = g.half_width_m - g.ball_radius_m;
  if (v < 1e-9 || (x_m - b.x_m) * b.vx_mps <= 0) return b.y_m;
  double s = (x_m - b.x_m) / (b.vx_mps / v);  // path length to the plane
  if (g.rolling_deceleration_mps2 > 0) s = std::min(s, v * v / (2 * g.rolling_deceleration_mps2));
  return fold(b.y_m + b.vy_mps / v * s, limit);
}

ClassicSkill classic_strong() {
  ClassicSkill s;
  s.name = "strong";
  return s;
}

ClassicSkill classic_weak() {
  ClassicSkill s;
  s.name = "weak";
  s.reaction_delay_s = 0.10;
  s.compensates_delay = false;
  s.predicts_crossing = false;
  s.aim_noise_rad = 0.15;
  s.aims_at_gaps = false;
  s.kick_power = 0.6;
  s.lateral_speed = 0.5;
  s.position_noise_m = 0.008;
  s.max_kick_ball_speed_mps = 1.0;
  return s;
}

ClassicSkill classic_skill(const std::string& name) {
  if (name == "strong") return classic_strong();
  if (name == "weak") return classic_weak();
  throw std::invalid_argument("unknown classic skill '" + name + "' (strong, weak)");
}

ClassicPlayer::ClassicPlayer(const PlayerGeometry& geometry, const ClassicSkill& skill)
    : geo_(geometry), skill_(skill) {
  reset(0);
}

void ClassicPlayer::reset(uint64_t seed) {
  random_.seed(seed);
  rods_ = {};
  kicks_ = 0;
  head_ = stored_ = 0;
}

BallEstimate ClassicPlayer::perceived_ball(const PlayerView& view) const {
  // The newest stored view at least reaction_delay_s old, else the oldest there is.
  const double wanted_s = view.time_s - skill_.reaction_delay_s + 1e-6;
  const PlayerView* seen = nullptr;
  for (int i = 1; i <= stored_; ++i) {
    const PlayerView& v = history_[(head_ - i + kHistory) % kHistory];
    seen = &v;
    if (v.time_s <= wanted_s) break;
  }
  if (!seen) return view.ball;
  if (!skill_.compensates_delay) return seen->ball;
  return predict_ball(geo_, seen->ball, view.time_s - seen->time_s);
}

double ClassicPlayer::aim_angle(int role, const BallEstimate& b, const PlayerView& view) const {
  const double goal_x = geo_.half_length_m;
  auto angle_to = [&](double y) { return std::atan2(y - b.y_m, goal_x - b.x_m); };
  if (!skill_.aims_at_gaps) return angle_to(0.0);
  // A shot needs the foot beside the ball; near a side wall the rod cannot get there.
  const RodGeometry& own = geo_.own[role];
  auto reachable = [&](double angle) {
    const double foot_y = b.y_m - kick_offset_for_angle(geo_, angle);
    for (int k = 0; k < own.figures; ++k)
      if (std::abs(foot_y - own.figure_y_m[k]) <= own.travel_m - kTravelMargin_m) return true;
    return false;
  };
  // The aim point on the goal line whose straight path passes farthest from every opponent
  // figure that stands in the way.
  double best_angle = 0.0, best_clearance = -1e9;
  const double clear = geo_.foot_half_width_m + geo_.ball_radius_m;
  for (int i = -4; i <= 4; ++i) {
    const double y_aim = i / 4.0 * 0.8 * geo_.goal_half_width_m;
    const double angle = angle_to(y_aim);
    if (std::abs(angle) > 0.6 || !reachable(angle)) continue;
    double clearance = 1.0;
    for (int role_o = 0; role_o < kRodsPerSide; ++role_o) {
      const RodGeometry& rod = geo_.opponent[role_o];
      const RodView& rv = view.opponent[role_o];
      if (rod.x_m < b.x_m + 0.03) continue;  // behind the ball
      if (std::abs(wrap_angle(rv.angle_rad)) > geo_.roll_under_angle_rad) continue;  // raised
      const double y_at = b.y_m + std::tan(angle) * (rod.x_m - b.x_m);
      for (int k = 0; k < rod.figures; ++k)
        clearance =
            std::min(clearance, std::abs(y_at - (rv.lateral_m + rod.figure_y_m[k])) - clear);
    }
    // Ties go to the aim nearer the centre: a miss there still finds the goal.
    clearance -= 0.001 * std::abs(i);
    if (clearance > best_clearance) best_clearance = clearance, best_angle = angle;
  }
  return best_angle;  // straight on when no aim point can be reached
}

bool ClassicPlayer::can_kick(int role, const BallEstimate& b) const {
  const RodGeometry& rod = geo_.own[role];
  if (std::hypot(b.vx_mps, b.vy_mps) > skill_.max_kick_ball_speed_mps) return false;
  // Swinging at a ball that comes at the rod risks missing it with the foot drawn back.
  if (b.vx_mps < -kMaxKickApproach_mps) return false;
  const BallEstimate at_impact = predict_ball(geo_, b, geo_.latency_s + kSwingLead_s);
  const double dx = at_impact.x_m - rod.x_m;
  if (dx < kKickBehind_m || dx > kKickAhead_m) return false;
  // Some figure must get its foot to the ball.
  const double reach_m = rod.travel_m - kTravelMargin_m + geo_.foot_half_width_m;
  for (int k = 0; k < rod.figures; ++k)
    if (std::abs(at_impact.y_m - rod.figure_y_m[k]) <= reach_m) return true;
  return false;
}

void ClassicPlayer::start_kick(int role, const BallEstimate& b, const PlayerView& view) {
  RodPlan& p = rods_[role];
  p.action = RodAction::Align;
  p.since_s = view.time_s;
  const double angle = aim_angle(role, b, view) + random_.normal(0.0, skill_.aim_noise_rad);
  p.aim_offset_m = kick_offset_for_angle(geo_, angle);
}

RodCommand ClassicPlayer::recover_command(int role, const RodView& rv) const {
  // Back upright the way the swing went: turning back would sweep the foot through a ball
  // the kick missed and pin it, so a foot still forward of upright keeps spinning forward.
  // Near the top either way round would do; forward keeps it from dithering there.
  const double foot = wrap_angle(rv.angle_rad);
  if (foot > 0.3 || foot < -2.5) return power_command(0.0, kRecoverPower);
  return target_command(rods_[role].lateral_m / geo_.own[role].travel_m, 0.0);
}

RodCommand ClassicPlayer::move_to(int role, double lateral_m, double angle_rad) {
  RodPlan& p = rods_[role];
  const double step_m = skill_.lateral_speed * geo_.lateral_speed_mps * kDecisionPeriod_s;
  p.lateral_m += std::clamp(lateral_m - p.lateral_m, -step_m, step_m);
  return target_command(p.lateral_m / geo_.own[role].travel_m, angle_rad);
}

RodCommand ClassicPlayer::kick_step(int role, const BallEstimate& b, const PlayerView& view) {
  RodPlan& p = rods_[role];
  const RodGeometry& rod = geo_.own[role];
  const RodView& rv = view.own[role];
  const double now = view.time_s;
  switch (p.action) {
    case RodAction::Align: {
      const BallEstimate at_impact = predict_ball(geo_, b, geo_.latency_s + kSwingLead_s);
      const double dx = at_impact.x_m - rod.x_m;
      const bool lost = !b.visible || dx < kKickBehind_m - 0.01 || dx > kKickAhead_m + 0.01 ||
                        std::hypot(b.vx_mps, b.vy_mps) > skill_.max_kick_ball_speed_mps + 0.3 ||
                        now - p.since_s > kMaxAlign_s;
      if (lost) {
        p.action = RodAction::Cover;
        return cover(role, b);
      }
      // A ball that will not line up (one the foot holds pinned follows the rod) is shot
      // straight instead: no offset to line up.
      if (now - p.since_s > kMaxAlign_s / 2) p.aim_offset_m = 0;
      const double want_m =
          lateral_to_cover(rod, at_impact.y_m - p.aim_offset_m + p.noise_m, rv.lateral_m);
      const double tolerance_m = kAligned_m + kAlignedPerSpeed_s * std::abs(b.vy_mps);
      const bool aligned = std::abs(rv.lateral_m - want_m) < tolerance_m;
      p.lateral_m = rv.lateral_m;  // the speed limit counts from where the rod is
      const double foot = wrap_angle(rv.angle_rad);
      const double r = geo_.ball_radius_m + geo_.foot_half_thickness_m;
      // The foot meets the ball where it cuts the ball's plane just behind it.
      const double contact = std::clamp(std::atan((dx - r) / geo_.contact_depth_m),
                                        -geo_.block_angle_rad, geo_.block_angle_rad);
      // A foot behind the ball's contact angle swings forward into it, after drawing back if it
      // has too little run-up (drawing back moves it away from the ball, and lifts it off a
      // ball it pins). A foot past it is over the ball: turning back would sweep through the
      // ball, so it spins forward over the top and comes down behind the ball.
      const double run_up_rad = std::max(kRunUp_rad, contact + skill_.wind_angle_rad - 0.15);
      const bool draw_back = foot <= contact && foot > contact - run_up_rad;
      if (draw_back || !aligned)
        return move_to(role, want_m, draw_back ? contact - run_up_rad - 0.2 : rv.angle_rad);
      // Down onto the ball from above (a spin, or a ball under the rod) needs speed.
      const bool from_above = foot > contact || dx < r;
      const double power =
          from_above ? std::max(skill_.kick_power, kMinSpinPower) : skill_.kick_power;
      const double turns = std::ceil((rv.angle_rad - contact) / (2 * kPi));
      start_swing(p, now, contact + 2 * kPi * std::max(0.0, turns), power);
      return power_command(0.0, p.swing_power);
    }
    case RodAction::Swing: {
      const bool short_of_ball = rv.angle_rad < p.swing_end_rad + 0.1;
      if (short_of_ball && now - p.since_s < kMaxSwing_s) return power_command(0.0, p.swing_power);
      p.action = RodAction::Recover;
      p.since_s = now;
      p.lateral_m = rv.lateral_m;
      return recover_command(role, rv);
    }
    case RodAction::Recover: {
      const bool upright = std::abs(wrap_angle(rv.angle_rad)) < 0.3;
      if ((now - p.since_s >= kRecover_s && upright) || now - p.since_s >= kMaxRecover_s) {
        p.action = RodAction::Cover;
        return cover(role, b);
      }
      return recover_command(role, rv);
    }
    case RodAction::Cover:
    case RodAction::Raise:
      break;
  }
  return cover(role, b);
}

void ClassicPlayer::start_swing(RodPlan& p, double now_s, double end_rad, double power) {
  p.action = RodAction::Swing;
  p.since_s = now_s;
  p.swing_end_rad = end_rad;
  p.swing_power = power;
  ++kicks_;
}

RodCommand ClassicPlayer::cover(int role, const BallEstimate& b) {
  RodPlan& p = rods_[role];
  const RodGeometry& rod = geo_.own[role];
  const double y_noisy = b.y_m + p.noise_m;
  const double dx = b.x_m - rod.x_m;
  if (dx < kBehind_m && role != kGoalie) {
    // Out of this rod's play; raised, the ball can pass under toward the own attackers. It
    // follows the ball so it is in line when the ball comes out in front, and it is drawn
    // back so the foot is ready to swing (raised forward instead, rods that had to turn over
    // to kick lost two thirds of their goals).
    p.action = RodAction::Raise;
    return move_to(role, lateral_to_cover(rod, y_noisy, p.lateral_m), -kPi / 2);
  }
  p.action = RodAction::Cover;
  double y = y_noisy;
  if (b.vx_mps < -kApproach_mps && dx > 0) {
    // Coming at the rod: a figure where it will cross the front of the feet.
    if (skill_.predicts_crossing)
      y = crossing_y(geo_, b, rod.x_m + geo_.block_reach_x_m * 0.5) + p.noise_m;
  } else if (role == kGoalie || role == kDefense) {
    // Between the ball and the centre of the own goal.
    const double from_goal_m = b.x_m + geo_.half_length_m;
    if (from_goal_m > 0.01) y = y_noisy * (rod.x_m + geo_.half_length_m) / from_goal_m;
  }
  return move_to(role, lateral_to_cover(rod, y, p.lateral_m), 0.0);
}

std::array<RodCommand, kRodsPerSide> ClassicPlayer::decide(const PlayerView& view) {
  history_[head_] = view;
  head_ = (head_ + 1) % kHistory;
  stored_ = std::min(stored_ + 1, kHistory);
  const double now = view.time_s;
  for (RodPlan& p : rods_) {
    if (now >= p.noise_until_s) {
      p.noise_m = random_.normal(0.0, skill_.position_noise_m);
      p.noise_until_s = now + kNoiseHold_s;
    }
  }

  std::array<RodCommand, kRodsPerSide> out;
  const BallEstimate b = perceived_ball(view);
  if (!b.visible) {
    for (int role = 0; role < kRodsPerSide; ++role) {
      rods_[role].action = RodAction::Cover;
      out[role] = move_to(role, 0.0, 0.0);
    }
    return out;
  }

  bool kicking = false;
  for (const RodPlan& p : rods_)
    kicking |= p.action == RodAction::Align || p.action == RodAction::Swing;
  if (!kicking) {
    for (int role = 0; role < kRodsPerSide; ++role) {
      if (rods_[role].action == RodAction::Recover || !can_kick(role, b)) continue;
      start_kick(role, b, view);
      break;
    }
  }
  for (int role = 0; role < kRodsPerSide; ++role) out[role] = kick_step(role, b, view);
  return out;
}

}  // namespace foos::control

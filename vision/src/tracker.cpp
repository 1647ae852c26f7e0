#include "foos/vision/tracker.h"

#include <Eigen/LU>
#include <cmath>
#include <limits>

namespace foos::vision {

namespace {

using Eigen::Matrix2d;
using Eigen::Matrix4d;
using Eigen::Vector2d;
using Eigen::Vector4d;

// A wall the ball's centre can meet: at |coordinate `axis`| = at_m, on both sides.
enum class WallKind { End, Side, PocketSide, PocketBack, GoalLine };
struct Wall {
  WallKind kind;
  int axis;  // 0 = x, 1 = y
  double at_m;
};

}  // namespace

TrackerGeometry TrackerGeometry::of(const sim2d::TableModel& m) {
  TrackerGeometry g;
  g.half_length_m = m.half_length_m;
  g.half_width_m = m.half_width_m;
  g.goal_half_width_m = m.goal_half_width_m;
  g.goal_depth_m = m.goal_depth_m;
  g.ball_radius_m = m.ball_radius_m;
  g.wall_restitution = m.config.ball.wall_restitution;
  return g;
}

TrackerConfig load_tracker_config(const config::Node& n) {
  using config::in_range;
  using config::non_negative;
  using config::positive;
  TrackerConfig c;
  c.accel_psd_m2ps3 = n.number("accel_psd_m2ps3", c.accel_psd_m2ps3, positive());
  c.measurement_sigma_m = n.number("measurement_sigma_m", c.measurement_sigma_m, positive());
  c.pixel_noise_px = n.number("pixel_noise_px", c.pixel_noise_px, positive());
  c.initial_speed_sigma_mps =
      n.number("initial_speed_sigma_mps", c.initial_speed_sigma_mps, positive());
  c.restitution_sigma = n.number("restitution_sigma", c.restitution_sigma, in_range(0, 1));
  c.gate_mahalanobis = n.number("gate_mahalanobis", c.gate_mahalanobis, positive());
  c.reinit_after_outliers =
      n.integer("reinit_after_outliers", c.reinit_after_outliers, in_range(1, 1000));
  c.lost_after_s = n.number("lost_after_s", c.lost_after_s, positive());
  c.outside_margin_m = n.number("outside_margin_m", c.outside_margin_m, non_negative());
  n.finish();
  return c;
}

BallTracker::BallTracker(const TrackerConfig& config, const TrackerGeometry& geometry)
    : config_(config), geometry_(geometry) {
  reset();
}

void BallTracker::reset() {
  initialised_ = false;
  time_s_ = 0;
  last_detection_s_ = 0;
  detected_ = false;
  outliers_ = 0;
  x_.setZero();
  // Anywhere on the field, at any speed.
  const double sv = config_.initial_speed_sigma_mps;
  p_ = Vector4d(geometry_.half_length_m * geometry_.half_length_m,
                geometry_.half_width_m * geometry_.half_width_m, sv * sv, sv * sv)
           .asDiagonal();
}

bool BallTracker::lost_at(double t) const {
  return !initialised_ || t - last_detection_s_ > config_.lost_after_s;
}

void BallTracker::propagate(Vector4d& x, Matrix4d& p, double dt) const {
  if (!(dt > 0)) return;
  const TrackerGeometry& g = geometry_;
  const double r = g.ball_radius_m, e = g.wall_restitution;
  const Wall walls[] = {
      {WallKind::End, 0, g.half_length_m - r},
      {WallKind::Side, 1, g.half_width_m - r},
      {WallKind::PocketSide, 1, g.goal_half_width_m - r},
      {WallKind::PocketBack, 0, g.half_length_m + g.goal_depth_m - r},
      {WallKind::GoalLine, 0, g.half_length_m},
  };
  // Whether a wall is there at the point (px, py) where the ball's centre meets its line: the
  // end walls have the goal mouth in them, the side walls end at the goal lines, and behind a
  // goal line the pocket has its own walls.
  auto present = [&g](WallKind kind, double px, double py) {
    const bool in_mouth = std::abs(py) < g.goal_half_width_m;
    const bool on_field = std::abs(px) <= g.half_length_m;
    switch (kind) {
      case WallKind::End:
        return !in_mouth;
      case WallKind::Side:
        return on_field;
      case WallKind::PocketSide:
        return std::abs(px) >= g.half_length_m;  // from the goal line on
      case WallKind::PocketBack:
        return in_mouth;
      case WallKind::GoalLine:
        return in_mouth;  // not a wall: the ball enters the pocket (checked below)
    }
    return false;
  };

  Vector2d pos = x.head<2>(), vel = x.tail<2>();
  double flip[2] = {1, 1};  // each rebound multiplies its axis (position and speed) by -e
  Matrix4d bounce_q = Matrix4d::Zero();
  const double se2 = config_.restitution_sigma * config_.restitution_sigma;
  auto rebound = [&](int axis, double wall_at, double remaining_s) {
    const double v = vel[axis];
    pos[axis] = wall_at - e * (pos[axis] - wall_at);
    vel[axis] = -e * v;
    flip[axis] *= -e;
    // The restitution is not known exactly: its error scales the speed after the rebound and
    // the distance travelled since.
    const double s = se2 * v * v;
    bounce_q(axis, axis) += s * remaining_s * remaining_s;
    bounce_q(axis, axis + 2) += s * remaining_s;
    bounce_q(axis + 2, axis) += s * remaining_s;
    bounce_q(axis + 2, axis + 2) += s;
  };
  // A centre already past a wall and still moving out (a noisy start, a squeezed ball) is sent
  // back as a rebound would, like the simulator's keep_inside_walls.
  auto keep_inside = [&](double remaining_s) {
    for (const Wall& w : walls) {
      if (w.kind == WallKind::GoalLine) continue;
      const int a = w.axis;
      const double side = pos[a] > 0 ? 1.0 : -1.0;
      if (std::abs(pos[a]) > w.at_m && vel[a] * side > 0 && present(w.kind, pos.x(), pos.y()))
        rebound(a, side * w.at_m, remaining_s);
    }
  };

  double remaining = dt;
  keep_inside(remaining);
  constexpr int kMaxEvents = 32;  // a ball trapped in a corner bounces ever faster
  for (int event = 0; event < kMaxEvents && remaining > 0; ++event) {
    double t_hit = remaining;
    const Wall* hit = nullptr;
    double hit_at = 0;
    for (const Wall& w : walls) {
      const int a = w.axis;
      for (const double side : {1.0, -1.0}) {
        if (vel[a] * side <= 0) continue;
        const double at = side * w.at_m;
        const double t = (at - pos[a]) / vel[a];
        if (!(t > 1e-12) || t >= t_hit) continue;
        const Vector2d q = pos + vel * t;
        if (!present(w.kind, q.x(), q.y())) continue;
        t_hit = t;
        hit = &w;
        hit_at = at;
      }
    }
    pos += vel * t_hit;
    remaining -= t_hit;
    if (!hit) break;
    pos[hit->axis] = hit_at;  // exactly on the line, whatever the rounding
    if (hit->kind != WallKind::GoalLine) rebound(hit->axis, hit_at, remaining);
    keep_inside(remaining);
  }
  if (remaining > 0) pos += vel * remaining;  // more events than kMaxEvents: fly on
  x << pos, vel;

  // Constant velocity with white-noise acceleration; rebounds scale their axis by -e, which
  // commutes with the constant-velocity transition.
  Matrix4d f = Matrix4d::Identity();
  f(0, 2) = f(1, 3) = dt;
  const double q = config_.accel_psd_m2ps3;
  Matrix4d qm = Matrix4d::Zero();
  for (int a = 0; a < 2; ++a) {
    qm(a, a) = q * dt * dt * dt / 3;
    qm(a, a + 2) = qm(a + 2, a) = q * dt * dt / 2;
    qm(a + 2, a + 2) = q * dt;
  }
  const Vector4d d(flip[0], flip[1], flip[0], flip[1]);
  p = d.asDiagonal() * (f * p * f.transpose() + qm) * d.asDiagonal();
  p += bounce_q;
  p = 0.5 * (p + p.transpose()).eval();
}

void BallTracker::predict(double t) {
  if (!std::isfinite(t)) return;
  if (!initialised_) {
    time_s_ = t;  // no track: only the clock moves
    return;
  }
  if (!(t > time_s_)) return;
  propagate(x_, p_, t - time_s_);
  time_s_ = t;
  detected_ = false;
}

void BallTracker::start_track(double t, const Vector2d& xy, const Matrix2d& r) {
  initialised_ = true;
  time_s_ = t;
  last_detection_s_ = t;
  detected_ = true;
  outliers_ = 0;
  x_ << xy, 0, 0;
  const double sv = config_.initial_speed_sigma_mps;
  p_.setZero();
  p_.topLeftCorner<2, 2>() = r;
  p_(2, 2) = p_(3, 3) = sv * sv;
}

UpdateOutcome BallTracker::update(double t, const Vector2d& xy) {
  const double s = config_.measurement_sigma_m;
  return update(t, xy, Matrix2d::Identity() * s * s);
}

UpdateOutcome BallTracker::update(double t, const Vector2d& xy, const Matrix2d& r) {
  if (!std::isfinite(t) || !xy.allFinite() || !r.allFinite()) return UpdateOutcome::Refused;
  const double scale = r(0, 0) + r(1, 1);
  if (!(r(0, 0) > 0) || !(r(1, 1) > 0) || !(r.determinant() > 0) ||
      std::abs(r(0, 1) - r(1, 0)) > 1e-9 * scale)
    return UpdateOutcome::Refused;
  const TrackerGeometry& g = geometry_;
  const double margin = config_.outside_margin_m;
  if (std::abs(xy.x()) > g.half_length_m + g.goal_depth_m + margin ||
      std::abs(xy.y()) > g.half_width_m + margin)
    return UpdateOutcome::Refused;
  if (initialised_ && t < time_s_ - 1e-9) return UpdateOutcome::Refused;

  if (lost_at(t)) {
    start_track(t, xy, r);
    return UpdateOutcome::Initialised;
  }
  predict(t);
  const Vector2d nu = xy - x_.head<2>();
  const Matrix2d s_inv = (p_.topLeftCorner<2, 2>() + r).inverse();
  const double d2 = nu.dot(s_inv * nu);
  if (!(d2 <= config_.gate_mahalanobis * config_.gate_mahalanobis)) {
    if (++outliers_ >= config_.reinit_after_outliers) {
      start_track(t, xy, r);
      return UpdateOutcome::Reinitialised;
    }
    detected_ = false;
    return UpdateOutcome::Rejected;
  }
  // H = [I 0]: P H^T is P's first two columns.
  const Eigen::Matrix<double, 4, 2> k = p_.leftCols<2>() * s_inv;
  x_ += k * nu;
  Matrix4d i_kh = Matrix4d::Identity();
  i_kh.leftCols<2>() -= k;
  p_ = i_kh * p_ * i_kh.transpose() + k * r * k.transpose();  // Joseph form: stays symmetric PD
  p_ = 0.5 * (p_ + p_.transpose()).eval();
  outliers_ = 0;
  last_detection_s_ = t;
  detected_ = true;
  return UpdateOutcome::Updated;
}

BallEstimateV BallTracker::estimate() const {
  BallEstimateV e;
  e.capture_time_s = time_s_;
  e.state = x_;
  e.covariance = p_;
  e.detected = initialised_ && detected_;
  e.lost = lost_at(time_s_);
  return e;
}

BallEstimateV BallTracker::estimate_at(double t) const {
  if (!std::isfinite(t) || !initialised_ || !(t > time_s_)) {
    BallEstimateV e = estimate();
    if (!initialised_ && std::isfinite(t)) e.capture_time_s = t;
    return e;
  }
  BallEstimateV e;
  e.capture_time_s = t;
  e.state = x_;
  e.covariance = p_;
  propagate(e.state, e.covariance, t - time_s_);
  e.detected = false;
  e.lost = lost_at(t);
  return e;
}

}  // namespace foos::vision

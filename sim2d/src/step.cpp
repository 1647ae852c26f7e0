#include "foos/sim2d/step.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "foot_geometry.h"
#include "physics_world.h"

namespace foos::sim2d {

using detail::contact_distance;
using detail::foot_contact;
using detail::kUnitsPerMetre;

MotorCommands hold_all() {
  MotorCommands c;
  for (auto& r : c) r = {AxisCommand::hold_position(), AxisCommand::hold_position()};
  return c;
}

const char* to_string(EventType type) {
  switch (type) {
    case EventType::Touch:
      return "touch";
    case EventType::Goal:
      return "goal";
    case EventType::Pinned:
      return "pinned";
    case EventType::Released:
      return "released";
    case EventType::Stuck:
      return "stuck";
    case EventType::Bumper:
      return "bumper";
    case EventType::Reset:
      return "reset";
  }
  return "?";
}

std::string describe(const Event& e) {
  char buf[160];
  switch (e.type) {
    case EventType::Goal:
      std::snprintf(buf, sizeof buf, "%8.3f s  goal for %s (%.2f m/s)", e.time_s,
                    e.side == 0 ? "home" : "away", e.value);
      break;
    case EventType::Bumper:
      std::snprintf(buf, sizeof buf, "%8.3f s  bumper %s (%.2f m/s)", e.time_s,
                    rod_id(e.rod).c_str(), e.value);
      break;
    case EventType::Stuck:
      std::snprintf(buf, sizeof buf, "%8.3f s  stuck (ball at rest out of reach)", e.time_s);
      break;
    case EventType::Reset:
      std::snprintf(buf, sizeof buf, "%8.3f s  table reset (ack of tick %.0f)", e.time_s, e.value);
      break;
    case EventType::Released:
      std::snprintf(buf, sizeof buf, "%8.3f s  released by %s figure %d (%s)", e.time_s,
                    rod_id(e.rod).c_str(), e.figure,
                    e.value == 0   ? "lifted"
                    : e.value == 1 ? "slipped"
                                   : "squeezed out");
      break;
    default:
      std::snprintf(buf, sizeof buf, "%8.3f s  %s %s figure %d (%.2f m/s)", e.time_s,
                    to_string(e.type), rod_id(e.rod).c_str(), e.figure, e.value);
  }
  return buf;
}

namespace {

constexpr double S = kUnitsPerMetre;

void emit(std::vector<Event>* events, Event e) {
  if (events) events->push_back(e);
}

float encode(const AxisCommand& c) {
  if (c.hold || !std::isfinite(c.u)) return LatencyQueue::kHoldCode;
  return std::clamp(c.u, -1.0f, 1.0f);
}

// One motor axis over one step: hold brakes at full deceleration and then locks; a power
// command is a speed setpoint, lagged, reached within the acceleration limit. Returns the
// bumper impact speed when the axis hit a travel limit (lateral axes), else 0.
double advance_axis(const AxisModel& am, AxisState& a, float code, double dt, double travel,
                    double bumper_restitution) {
  const double dv_max = am.max_accel * dt;
  if (code == LatencyQueue::kHoldCode) {
    a.holding = true;
    a.drive = 0;
    a.velocity =
        std::abs(a.velocity) <= dv_max ? 0.0 : a.velocity - std::copysign(dv_max, a.velocity);
  } else {
    a.holding = false;
    a.drive += (code - a.drive) * (dt / (am.lag_s + dt));  // implicit Euler: exact at lag 0
    a.velocity += std::clamp(a.drive * am.max_speed - a.velocity, -dv_max, dv_max);
  }
  a.position += a.velocity * dt;
  if (travel > 0 && std::abs(a.position) > travel) {
    const double limit = std::copysign(travel, a.position);
    const double impact = std::abs(a.velocity);
    a.position = limit - (a.position - limit) * bumper_restitution;
    a.velocity = -a.velocity * bumper_restitution;
    return impact;
  }
  return 0.0;
}

struct RodStart {
  double lateral_m, angle_rad;
};

bool near_rod_x(const TableModel& m, int rod, double x, double margin) {
  return std::abs(x - m.rods[rod].x_m) < m.reach_x_m + margin;
}

// Applies a contact impulse on the ball (N s, table frame) to the figure's rod: an axis that is
// not holding is pushed; a holding one keeps its position.
void react(const TableModel& m, TableState& s, int figure, double jx_ball, double jy_ball) {
  const int rod = m.figures[figure].rod;
  RodState& r = s.rods[rod];
  if (!r.rotary.holding)
    r.rotary.velocity += -jx_ball * m.contact_depth_m / m.rods[rod].rotary_inertia_kgm2;
  if (!r.lateral.holding) r.lateral.velocity += -jy_ball / m.rods[rod].lateral_mass_kg;
}

// Turns the pinning figure back until its foot rests on the ball instead of inside it, and
// stops the rotation that pressed it in. Returns the foot's distance from the ball afterwards;
// *pressed tells whether the rotation had to be stopped.
double rest_foot_on_ball(const TableModel& m, TableState& s, int figure, bool* pressed = nullptr) {
  const FigureModel& f = m.figures[figure];
  AxisState& rot = s.rods[f.rod].rotary;
  const double dx = s.ball.x_m - (m.rods[f.rod].x_m + f.x_offset_m);
  const double touch = contact_distance(m);
  auto dist = [&](double phi) { return foot_contact(m, phi, dx).distance_m; };
  const double phi = rot.position + f.angle_offset_rad;
  const double d = dist(phi);
  if (d >= touch) return d;
  const double lift = dist(phi + 1e-4) > dist(phi - 1e-4) ? 1.0 : -1.0;
  double far = 0.005;
  while (far < 1.0 && dist(phi + lift * far) < touch) far *= 2;
  double lo = 0, hi = far;  // penetrating at lo, clear at hi
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (dist(phi + lift * mid) < touch ? lo : hi) = mid;
  }
  rot.position += lift * hi;
  if (rot.velocity * lift < 0) rot.velocity = 0;
  if (pressed) *pressed = rot.drive * lift < -0.05;  // driven into it, not just resting
  return dist(phi + lift * hi);
}

void release(TableState& s, const TableModel& m, std::vector<Event>* events, double t, double how) {
  const int fig = s.ball.pinned_by;
  s.ball.pinned_by = -1;
  s.ball.pin_press_s = 0;
  s.touching_mask &= ~(uint64_t{1} << fig);
  emit(events, {EventType::Released, t, m.figures[fig].rod, m.figures[fig].index_on_rod, -1, how});
}

void follow_pin(const TableModel& m, TableState& s, double dt, std::vector<Event>* events,
                double t) {
  BallState& b = s.ball;
  const int fig = b.pinned_by;
  const FigureModel& f = m.figures[fig];
  const AxisState& lat = s.rods[f.rod].lateral;
  // Friction drags the ball with the rod up to a limit; a faster rod slips under it.
  const double dv_max = m.config.pin.max_drag_accel_mps2 * dt;
  b.vx_mps = 0;
  b.vy_mps += std::clamp(lat.velocity - b.vy_mps, -dv_max, dv_max);
  b.y_m += b.vy_mps * dt;
  const double y_wall = m.half_width_m - m.ball_radius_m;
  if (std::abs(b.y_m) > y_wall) b.y_m = std::copysign(y_wall, b.y_m), b.vy_mps = 0;
  b.pin_dy_m = b.y_m - figure_y(m, s, fig);
  if (std::abs(b.pin_dy_m) > m.foot_half_width_m + m.config.pin.lateral_margin_m) {
    release(s, m, events, t, 1);
    return;
  }
  const double phi = figure_angle(m, s, fig);
  bool pressed = false;
  if (figure_blocks(m, phi) ||
      rest_foot_on_ball(m, s, fig, &pressed) > contact_distance(m) + m.config.pin.release_gap_m) {
    release(s, m, events, t, 0);
    return;
  }
  // A motor that keeps turning the foot into the ball squeezes it out of the wedge, as a
  // pressed ball squirts from under a real figure: off along the contact normal.
  b.pin_press_s = pressed ? b.pin_press_s + dt : 0.0;
  if (b.pin_press_s >= m.config.pin.squeeze_time_s) {
    const detail::FootContact fc = foot_contact(m, phi, b.x_m - (m.rods[f.rod].x_m + f.x_offset_m));
    b.vx_mps = std::copysign(m.config.pin.squeeze_speed_mps, fc.normal_x);
    release(s, m, events, t, 2);
    b.squeezed_by = fig;
  }
}

// A figure tilted past the blocking band whose foot touches the ball. The foot presses the
// ball into the field along its contact normal: within the wedge's friction cone (2 atan(mu)
// from straight down) a slow ball jams under it, pinned; otherwise, or when it comes in faster
// than the capture speed, it bounces off with restitution.
void capture_or_bounce(const TableModel& m, TableState& s, std::vector<Event>* events, double t) {
  BallState& b = s.ball;
  const double touch = contact_distance(m);
  const double cone_cos = std::cos(2 * std::atan(m.config.pin.jam_friction));
  if (b.squeezed_by >= 0 && !near_rod_x(m, m.figures[b.squeezed_by].rod, b.x_m, 0.005))
    b.squeezed_by = -1;
  for (int rod = 0; rod < kRods; ++rod) {
    if (!near_rod_x(m, rod, b.x_m, 0.005)) continue;
    const RodModel& rm = m.rods[rod];
    RodState& rs = s.rods[rod];
    for (int fig = rm.first_figure; fig < rm.first_figure + rm.figure_count; ++fig) {
      const FigureModel& f = m.figures[fig];
      const double phi = rs.rotary.position + f.angle_offset_rad;
      if (figure_blocks(m, phi)) continue;  // Box2D's contact
      const double dy = b.y_m - (rs.lateral.position + f.y_on_rod_m);
      if (std::abs(dy) > m.foot_half_width_m + m.config.pin.lateral_margin_m) continue;
      const double dx = b.x_m - (rm.x_m + f.x_offset_m);
      const detail::FootContact fc = foot_contact(m, phi, dx);
      // The ball this foot squeezed out is leaving it: not caught again until well clear.
      if (b.squeezed_by == fig) {
        if (fc.distance_m > touch + m.ball_radius_m) b.squeezed_by = -1;
        continue;
      }
      if (fc.distance_m > touch) continue;
      // The field keeps the ball on the plane, so what counts is the horizontal approach: the
      // ball's speed into the foot relative to the foot point's, omega * depth.
      const double foot_vx = rs.rotary.velocity * fc.depth_m;
      const double rel_x = b.vx_mps - foot_vx;
      const double approach = -rel_x * (fc.normal_x >= 0 ? 1.0 : -1.0);
      const uint64_t bit = uint64_t{1} << fig;
      const bool was_touching = s.touching_mask & bit;
      s.touching_mask |= bit;
      if (-fc.normal_z >= cone_cos && approach <= m.config.pin.capture_speed_mps) {
        react(m, s, fig, -m.ball_mass_kg * b.vx_mps, 0);
        b.pinned_by = fig;
        b.pin_dy_m = dy;
        b.vx_mps = 0;
        b.vy_mps = rs.lateral.velocity;
        rest_foot_on_ball(m, s, fig);
        if (!was_touching) emit(events, {EventType::Touch, t, rod, f.index_on_rod, -1, 0.0});
        emit(events, {EventType::Pinned, t, rod, f.index_on_rod, -1, 0.0});
        return;
      }
      if (approach > 0) {
        const double vx_before = b.vx_mps;
        b.vx_mps = foot_vx - m.config.ball.figure_restitution * rel_x;
        react(m, s, fig, m.ball_mass_kg * (b.vx_mps - vx_before), 0);
      }
      if (std::abs(fc.normal_x) > 0.2)
        b.x_m += std::copysign((touch - fc.distance_m) / std::abs(fc.normal_x), fc.normal_x);
      else
        rest_foot_on_ball(m, s, fig);
      if (!was_touching)
        emit(events,
             {EventType::Touch, t, rod, f.index_on_rod, -1, std::hypot(b.vx_mps, b.vy_mps)});
      return;
    }
  }
}

// A kinematic foot wins against a wall in Box2D: a ball squeezed between the two is pushed
// through. The walls are rigid, so put such a ball back on the field side and send it off the
// wall as a wall bounce would.
void keep_inside_walls(const TableModel& m, BallState& b) {
  const double r = m.ball_radius_m, e = m.config.ball.wall_restitution;
  const double y_max = m.half_width_m - r;
  const bool in_mouth = std::abs(b.y_m) < m.goal_half_width_m;
  auto push_back = [e](double& pos, double& vel, double limit) {
    const double side = pos > 0 ? 1.0 : -1.0;
    pos = side * limit;
    if (vel * side > 0) vel = -e * vel;
  };
  if (std::abs(b.y_m) > y_max && std::abs(b.x_m) <= m.half_length_m)
    push_back(b.y_m, b.vy_mps, y_max);
  if (!in_mouth && std::abs(b.x_m) > m.half_length_m - r)
    push_back(b.x_m, b.vx_mps, m.half_length_m - r);
  if (in_mouth && std::abs(b.x_m) > m.half_length_m) {  // in a pocket
    if (std::abs(b.y_m) > m.goal_half_width_m - r)
      push_back(b.y_m, b.vy_mps, m.goal_half_width_m - r);
    if (std::abs(b.x_m) > m.half_length_m + m.goal_depth_m - r)
      push_back(b.x_m, b.vx_mps, m.half_length_m + m.goal_depth_m - r);
  }
}

// Whether the ball may touch a wall or a blocking figure during this step; when not, it flies
// free and Box2D is not needed.
bool contact_possible(const TableModel& m, const TableState& s, const RodStart* start, double dt) {
  const BallState& b = s.ball;
  const double sweep = std::hypot(b.vx_mps, b.vy_mps) * dt + 0.003;
  const double r = m.ball_radius_m;
  if (std::abs(b.x_m) > m.half_length_m - r - sweep || std::abs(b.y_m) > m.half_width_m - r - sweep)
    return true;
  for (int rod = 0; rod < kRods; ++rod) {
    const RodState& rs = s.rods[rod];
    const double margin = sweep + 0.02 + std::abs(rs.rotary.velocity) * dt * m.contact_depth_m * 2;
    if (std::abs(b.x_m - m.rods[rod].x_m) > m.block_reach_x_m + margin) continue;
    const RodModel& rm = m.rods[rod];
    const double y_margin = m.foot_half_width_m + r + sweep + std::abs(rs.lateral.velocity) * dt;
    for (int fig = rm.first_figure; fig < rm.first_figure + rm.figure_count; ++fig) {
      const FigureModel& f = m.figures[fig];
      if (!figure_blocks(m, start[rod].angle_rad + f.angle_offset_rad)) continue;
      if (std::abs(b.y_m - (start[rod].lateral_m + f.y_on_rod_m)) < y_margin) return true;
    }
  }
  return false;
}

void box2d_step(const TableModel& m, TableState& s, const RodStart* start, double dt,
                std::vector<Event>* events, double t) {
  detail::PhysicsWorld& w = detail::physics_world_for(m);
  BallState& b = s.ball;
  const double v0x = b.vx_mps, v0y = b.vy_mps;
  w.reset_ball(b.x_m, b.y_m, b.vx_mps, b.vy_mps);
  for (int rod = 0; rod < kRods; ++rod) {
    const RodModel& rm = m.rods[rod];
    const bool near = std::abs(b.x_m - rm.x_m) <= m.reach_x_m + 0.05;
    const RodState& rs = s.rods[rod];
    for (int fig = rm.first_figure; fig < rm.first_figure + rm.figure_count; ++fig) {
      const FigureModel& f = m.figures[fig];
      const double phi = start[rod].angle_rad + f.angle_offset_rad;
      w.active[fig] = near && figure_blocks(m, phi);
      if (!w.active[fig]) {
        // Asleep, a kinematic body costs the solver nothing (its contacts are disabled anyway).
        if (w.figures[fig]->IsAwake()) w.figures[fig]->SetAwake(false);
        continue;
      }
      // The foot's section at the ball's centre height, where it cuts that plane; it moves
      // with the foot's material speed there, (h - r) * omega, not the cut point's.
      auto* box = static_cast<b2PolygonShape*>(w.figure_fixtures[fig]->GetShape());
      box->SetAsBox(static_cast<float>(m.foot_half_thickness_m / std::cos(phi) * S),
                    static_cast<float>(m.foot_half_width_m * S));
      const double x = rm.x_m + f.x_offset_m + m.contact_depth_m * std::tan(phi);
      const double y = start[rod].lateral_m + f.y_on_rod_m;
      w.figures[fig]->SetTransform(b2Vec2(static_cast<float>(x * S), static_cast<float>(y * S)), 0);
      w.figures[fig]->SetLinearVelocity(
          b2Vec2(static_cast<float>(m.contact_depth_m * rs.rotary.velocity * S),
                 static_cast<float>(rs.lateral.velocity * S)));
    }
  }
  w.world.Step(static_cast<float>(dt), m.config.physics.velocity_iterations,
               m.config.physics.position_iterations);
  const b2Vec2 p = w.ball->GetPosition();
  const b2Vec2 v = w.ball->GetLinearVelocity();
  b.x_m = p.x / S;
  b.y_m = p.y / S;
  b.vx_mps = v.x / S;
  b.vy_mps = v.y / S;

  // Box2D solves fast impacts in its time-of-impact pass, which keeps no impulses, so the
  // impulse the figures gave is read off the ball's change of momentum instead.
  uint64_t touching = 0;
  int figures_touching = 0;
  for (b2ContactEdge* e = w.ball->GetContactList(); e; e = e->next) {
    b2Contact* c = e->contact;
    if (!c->IsTouching() || !c->IsEnabled()) continue;
    const bool ball_is_a = c->GetFixtureA() == w.ball_fixture;
    const uintptr_t tag = (ball_is_a ? c->GetFixtureB() : c->GetFixtureA())->GetUserData().pointer;
    if (tag == 0) continue;  // a wall
    touching |= uint64_t{1} << (tag - 1);
    ++figures_touching;
  }
  if (touching) {
    const double jx = m.ball_mass_kg * (b.vx_mps - v0x) / figures_touching;
    const double jy = m.ball_mass_kg * (b.vy_mps - v0y) / figures_touching;
    for (int fig = 0; fig < m.figure_count(); ++fig) {
      const uint64_t bit = uint64_t{1} << fig;
      if (!(touching & bit)) continue;
      react(m, s, fig, jx, jy);
      if (!(s.touching_mask & bit))
        emit(events, {EventType::Touch, t, m.figures[fig].rod, m.figures[fig].index_on_rod, -1,
                      std::hypot(b.vx_mps, b.vy_mps)});
    }
  }
  s.touching_mask = touching;
}

}  // namespace

void step(const TableModel& m, TableState& s, const MotorCommands& commands,
          std::vector<Event>* events) {
  const double dt = m.step_s;
  const double t = s.time_s + dt;  // events carry the time at the end of the step

  // Motors: commands enter the latency queue; each axis acts on the one given latency ago.
  RodStart start[kRods];
  LatencyQueue& q = s.pending;
  for (int rod = 0; rod < kRods; ++rod) {
    const RodModel& rm = m.rods[rod];
    RodState& rs = s.rods[rod];
    start[rod] = {rs.lateral.position, rs.rotary.position};
    const int li = 2 * rod, ri = 2 * rod + 1;
    q.slots[li][q.head] = encode(commands[rod].lateral);
    q.slots[ri][q.head] = encode(commands[rod].rotary);
    const float lat_cmd =
        q.slots[li][(q.head - rm.lateral.latency_steps + kMaxLatencySteps) % kMaxLatencySteps];
    const float rot_cmd =
        q.slots[ri][(q.head - rm.rotary.latency_steps + kMaxLatencySteps) % kMaxLatencySteps];
    const double impact =
        advance_axis(rm.lateral, rs.lateral, lat_cmd, dt, rm.travel_m, rm.bumper_restitution);
    if (impact > 0) emit(events, {EventType::Bumper, t, rod, -1, rm.side, impact});
    advance_axis(rm.rotary, rs.rotary, rot_cmd, dt, 0, 0);
  }
  q.head = (q.head + 1) % kMaxLatencySteps;

  BallState& b = s.ball;
  if (b.in_play) {
    if (b.pinned_by >= 0) {
      follow_pin(m, s, dt, events, t);
    } else {
      // Rolling resistance (constant deceleration) and optional viscous loss, then motion.
      const double speed = std::hypot(b.vx_mps, b.vy_mps);
      if (speed > 0) {
        double slower = std::max(0.0, speed - m.config.ball.rolling_deceleration_mps2 * dt);
        slower /= 1.0 + m.config.ball.linear_damping_per_s * dt;
        b.vx_mps *= slower / speed;
        b.vy_mps *= slower / speed;
      }
      if (contact_possible(m, s, start, dt)) {
        box2d_step(m, s, start, dt, events, t);
        ++s.contact_steps;
      } else {
        b.x_m += b.vx_mps * dt;
        b.y_m += b.vy_mps * dt;
        s.touching_mask = 0;
      }
      capture_or_bounce(m, s, events, t);
      keep_inside_walls(m, s.ball);
    }

    // A goal once the whole ball is past the line, through the mouth.
    if (std::abs(b.x_m) > m.half_length_m + m.ball_radius_m &&
        std::abs(b.y_m) < m.goal_half_width_m) {
      const int scorer = b.x_m < 0 ? 1 : 0;
      ++s.score[scorer];
      emit(events, {EventType::Goal, t, -1, -1, scorer, std::hypot(b.vx_mps, b.vy_mps)});
      b.in_play = false;
      b.pinned_by = -1;
      b.vx_mps = b.vy_mps = 0;
      s.touching_mask = 0;
    } else if (std::hypot(b.vx_mps, b.vy_mps) < m.config.physics.rest_speed_mps &&
               b.pinned_by < 0 && !ball_reachable(m, b.x_m, b.y_m)) {
      s.rest_time_s += dt;
      if (s.rest_time_s >= m.config.physics.stuck_time_s && !s.stuck_reported) {
        s.stuck_reported = true;
        emit(events, {EventType::Stuck, t, -1, -1, -1, 0.0});
      }
    } else {
      s.rest_time_s = 0;
      s.stuck_reported = false;
    }
  }
  s.time_s = t;
  ++s.step_count;
}

bool ball_reachable(const TableModel& m, double x, double y) {
  for (int rod = 0; rod < kRods; ++rod) {
    const RodModel& rm = m.rods[rod];
    for (int fig = rm.first_figure; fig < rm.first_figure + rm.figure_count; ++fig) {
      const FigureModel& f = m.figures[fig];
      // Reachable means a figure can strike it; a toe that only grazes its top does not count.
      if (std::abs(x - (rm.x_m + f.x_offset_m)) > m.block_reach_x_m) continue;
      const double reach_y = rm.travel_m + m.foot_half_width_m + m.ball_radius_m;
      if (std::abs(y - f.y_on_rod_m) <= reach_y) return true;
    }
  }
  return false;
}

}  // namespace foos::sim2d

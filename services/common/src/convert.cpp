#include "foos/service/convert.h"

#include <cmath>

#include "foos/bus/guard.h"
#include "foos/sim2d/frames.h"

namespace foos::service {

namespace {

msg::AxisState axis_msg(const sim2d::AxisState& a) {
  msg::AxisState m;
  m.position(a.position);
  m.velocity(a.velocity);
  m.holding(a.holding);
  return m;
}

void axis_from(const msg::AxisState& m, sim2d::AxisState& a) {
  a.position = m.position();
  a.velocity = m.velocity();
  a.holding = m.holding();
}

}  // namespace

msg::TableState to_msg(const std::string& table_id, uint64_t tick, uint32_t epoch,
                       const sim2d::TableState& s, const std::vector<sim2d::Event>& events) {
  msg::TableState m;
  m.table_id(table_id);
  m.tick(tick);
  m.epoch(epoch);
  m.time_s(s.time_s);
  msg::BallState b;
  b.x_m(s.ball.x_m);
  b.y_m(s.ball.y_m);
  b.vx_mps(s.ball.vx_mps);
  b.vy_mps(s.ball.vy_mps);
  b.in_play(s.ball.in_play);
  b.pinned_by(s.ball.pinned_by);
  m.ball(b);
  for (int r = 0; r < sim2d::kRods; ++r) {
    m.rods()[r].lateral(axis_msg(s.rods[r].lateral));
    m.rods()[r].rotary(axis_msg(s.rods[r].rotary));
  }
  m.score()[0] = s.score[0];
  m.score()[1] = s.score[1];
  // The sequence is bounded; a burst beyond it (never seen in a 5 ms tick) keeps the first.
  for (size_t i = 0; i < events.size() && i < 256; ++i) {
    const sim2d::Event& e = events[i];
    msg::SimEvent me;
    me.type(static_cast<uint8_t>(e.type));
    me.time_s(e.time_s);
    me.rod(e.rod);
    me.figure(e.figure);
    me.side(e.side);
    me.value(e.value);
    m.events().push_back(me);
  }
  return m;
}

msg::RodFeedback feedback_msg(const std::string& table_id, uint64_t tick, uint32_t epoch,
                              const sim2d::TableState& s) {
  msg::RodFeedback m;
  m.table_id(table_id);
  m.tick(tick);
  m.epoch(epoch);
  m.time_s(s.time_s);
  for (int r = 0; r < sim2d::kRods; ++r) {
    m.lateral_m()[r] = s.rods[r].lateral.position;
    m.angle_rad()[r] = s.rods[r].rotary.position;
  }
  return m;
}

control::TableFeedback feedback_of(const msg::RodFeedback& m) {
  control::TableFeedback f;
  f.time_s = m.time_s();
  for (int r = 0; r < sim2d::kRods; ++r) {
    f.lateral_m[r] = m.lateral_m()[r];
    f.angle_rad[r] = m.angle_rad()[r];
  }
  return f;
}

msg::MotorCommand motor_msg(const std::string& table_id, int side, uint64_t tick, uint32_t epoch,
                            const control::SideMotors& motors) {
  msg::MotorCommand out;
  out.table_id(table_id);
  out.side(static_cast<uint8_t>(side));
  out.tick(tick);
  out.epoch(epoch);
  auto axis = [](const sim2d::AxisCommand& a) {
    msg::AxisDrive d;
    d.hold(a.hold);
    d.u(a.hold ? 0.0f : a.u);
    return d;
  };
  for (int role = 0; role < sim2d::kRodsPerSide; ++role) {
    out.rods()[role].lateral(axis(motors[role].lateral));
    out.rods()[role].rotary(axis(motors[role].rotary));
  }
  return out;
}

std::optional<control::SideMotors> decode_motors(const msg::MotorCommand& m, std::string* error) {
  if (m.side() > 1) {
    *error = "motor_command side " + std::to_string(m.side()) + " (0 home, 1 away)";
    return std::nullopt;
  }
  control::SideMotors out;
  for (int r = 0; r < sim2d::kRodsPerSide; ++r) {
    for (const msg::AxisDrive* a : {&m.rods()[r].lateral(), &m.rods()[r].rotary()})
      if (!a->hold() && !(std::isfinite(a->u()) && std::abs(a->u()) <= 1.0f)) {
        *error = "motor_command power " + std::to_string(a->u()) + " is not in [-1, 1]";
        return std::nullopt;
      }
    auto axis = [](const msg::AxisDrive& a) {
      return a.hold() ? sim2d::AxisCommand::hold_position() : sim2d::AxisCommand::power(a.u());
    };
    out[r] = {axis(m.rods()[r].lateral()), axis(m.rods()[r].rotary())};
  }
  return out;
}

control::PlayerView view_of(const msg::TableState& m, int side) {
  control::TableReading t;
  t.time_s = m.time_s();
  t.ball_in_play = m.ball().in_play();
  t.ball_x_m = m.ball().x_m(), t.ball_y_m = m.ball().y_m();
  t.ball_vx_mps = m.ball().vx_mps(), t.ball_vy_mps = m.ball().vy_mps();
  for (int r = 0; r < sim2d::kRods; ++r) {
    t.lateral_m[r] = m.rods()[r].lateral().position();
    t.angle_rad[r] = m.rods()[r].rotary().position();
  }
  return control::view_of(t, side);
}

sim2d::TableState from_msg(const sim2d::TableModel& model, const msg::TableState& m) {
  sim2d::TableState s = sim2d::initial_state(model);
  s.time_s = m.time_s();
  s.step_count = static_cast<uint64_t>(std::llround(m.time_s() / model.step_s));
  s.ball.x_m = m.ball().x_m();
  s.ball.y_m = m.ball().y_m();
  s.ball.vx_mps = m.ball().vx_mps();
  s.ball.vy_mps = m.ball().vy_mps();
  s.ball.in_play = m.ball().in_play();
  s.ball.pinned_by = m.ball().pinned_by();
  for (int r = 0; r < sim2d::kRods; ++r) {
    axis_from(m.rods()[r].lateral(), s.rods[r].lateral);
    axis_from(m.rods()[r].rotary(), s.rods[r].rotary);
  }
  s.score = {m.score()[0], m.score()[1]};
  return s;
}

std::vector<sim2d::Event> events_of(const msg::TableState& m) {
  std::vector<sim2d::Event> out;
  for (const msg::SimEvent& e : m.events())
    out.push_back({static_cast<sim2d::EventType>(e.type()), e.time_s(), e.rod(), e.figure(),
                   e.side(), e.value()});
  return out;
}

DecodedRodCommand decode(const msg::RodCommand& m) {
  DecodedRodCommand d;
  auto refuse = [&](std::string why) {
    d.error = std::move(why);
    return d;
  };
  if (m.role() > 3) return refuse("role " + std::to_string(m.role()) + " is not a rod (0..3)");
  if (m.mode() > static_cast<uint8_t>(control::Mode::Primitives))
    return refuse("mode " + std::to_string(m.mode()) + " is unknown (0..4)");
  d.role = m.role();
  control::RodCommand& c = d.command;
  c.mode = static_cast<control::Mode>(m.mode());
  c.lateral = m.lateral();
  c.rotary = m.rotary();
  auto prims = [](const msg::AxisPrimitives& p, control::AxisPrimitives& out) {
    for (const msg::Primitive& s : p.steps()) out.steps.push_back({s.start_s(), s.u()});
    out.end_s = p.end_s();
  };
  prims(m.lateral_primitives(), c.lateral_primitives);
  prims(m.rotary_primitives(), c.rotary_primitives);
  const control::CommandResult v = control::validate_command(c);
  if (!v.ok) return refuse(v.reason);
  return d;
}

msg::RodCommand encode(int role, const control::RodCommand& c) {
  msg::RodCommand m;
  m.role(static_cast<uint8_t>(role));
  m.mode(static_cast<uint8_t>(c.mode));
  m.lateral(c.lateral);
  m.rotary(c.rotary);
  auto prims = [](const control::AxisPrimitives& p, msg::AxisPrimitives& out) {
    for (const control::Primitive& s : p.steps) {
      msg::Primitive mp;
      mp.start_s(s.start_s);
      mp.u(s.u);
      out.steps().push_back(mp);
    }
    out.end_s(p.end_s);
  };
  prims(c.lateral_primitives, m.lateral_primitives());
  prims(c.rotary_primitives, m.rotary_primitives());
  return m;
}

msg::SimControl registration(const std::string& table_id, const std::string& agent_id,
                             lockstep::Role role, int side, int period_ticks) {
  msg::SimControl r;
  r.table_id(table_id);
  r.agent_id(agent_id);
  r.kind(static_cast<uint8_t>(lockstep::Kind::Register));
  r.role(static_cast<uint8_t>(role));
  r.side(static_cast<uint8_t>(side));
  r.period_ticks(static_cast<uint32_t>(period_ticks));
  return r;
}

msg::Diagnostics diagnostics(const std::string& table_id, const std::string& process, double time_s,
                             const DropCounter& drops, double rate_hz, uint64_t watchdog_trips) {
  msg::Diagnostics d;
  d.table_id(table_id);
  d.process(process);
  d.time_s(time_s);
  d.received(drops.received_count());
  for (const bus::GuardCounts& g : bus::guard_counts()) {
    if (d.guards().size() >= 16) break;  // the IDL's bound; we read fewer topics
    msg::TopicGuard t;
    t.topic(g.topic);
    t.accepted(g.accepted);
    t.foreign(g.foreign);
    for (const auto& [kind, count] : g.dropped) {
      if (t.dropped().size() >= 16) break;
      msg::DropKind k;
      k.kind(kind);
      k.count(count);
      t.dropped().push_back(k);
    }
    d.guards().push_back(std::move(t));
    if (g.deadlines_missed > 0 && d.deadlines_missed().size() < 16) {
      msg::DropKind k;
      k.kind(g.topic);
      k.count(g.deadlines_missed);
      d.deadlines_missed().push_back(k);
    }
  }
  for (const auto& [kind, count] : drops.by_kind()) {
    if (d.drop_kinds().size() >= 32) break;
    msg::DropKind k;
    k.kind(kind);
    k.count(count);
    d.drop_kinds().push_back(k);
  }
  d.dropped(drops.dropped_count());
  d.last_drop_reason(drops.last_reason());
  d.rate_hz(rate_hz);
  d.watchdog_trips(watchdog_trips);
  return d;
}

}  // namespace foos::service

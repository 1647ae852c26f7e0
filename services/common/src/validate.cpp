#include "foos/service/validate.h"

#include <cmath>
#include <cstdio>

#include "foos/lockstep/roster.h"
#include "foos/service/convert.h"
#include "foos/sim2d/step.h"

namespace foos::service {

namespace {

using bus::Verdict;

// The first check that fails, or accept: `ok(name, value)` for numbers in a bound.
struct Checker {
  Verdict verdict;
  bool failed() const { return !verdict.accepted(); }
  void finite(const char* what, double v) {
    if (!failed() && !std::isfinite(v)) verdict = Verdict::drop(kNotFinite, what);
  }
  void within(const char* what, double v, double bound) {
    finite(what, v);
    if (!failed() && std::abs(v) > bound) verdict = Verdict::drop(kOutOfRange, value(what, v));
  }
  void between(const char* what, double v, double lo, double hi) {
    finite(what, v);
    if (!failed() && (v < lo || v > hi)) verdict = Verdict::drop(kOutOfRange, value(what, v));
  }
  void known(const char* what, unsigned v, unsigned max) {
    if (!failed() && v > max) verdict = Verdict::drop(kUnknownEnum, value(what, v));
  }
  void consistent(bool ok, const std::string& what) {
    if (!failed() && !ok) verdict = Verdict::drop(kInconsistent, what);
  }
  static std::string value(const char* what, double v) {
    char b[96];
    std::snprintf(b, sizeof b, "%s = %g", what, v);
    return b;
  }
};

void axis(Checker& c, const msg::AxisState& a, bool lateral) {
  if (lateral) {
    c.within("rod lateral position", a.position(), kMaxPosition_m);
    c.within("rod lateral velocity", a.velocity(), kMaxSpeed_mps);
  } else {
    c.finite("rod angle", a.position());
    c.within("rod angular velocity", a.velocity(), kMaxAngularSpeed_rad_s);
  }
}

}  // namespace

Verdict validate(const msg::TableState& m) {
  Checker c;
  c.between("time_s", m.time_s(), 0, kMaxTime_s);
  const msg::BallState& b = m.ball();
  c.within("ball x", b.x_m(), kMaxPosition_m);
  c.within("ball y", b.y_m(), kMaxPosition_m);
  c.within("ball vx", b.vx_mps(), kMaxSpeed_mps);
  c.within("ball vy", b.vy_mps(), kMaxSpeed_mps);
  c.between("ball pinned_by", b.pinned_by(), -1, kMaxFigures - 1);
  for (const msg::RodState& r : m.rods()) axis(c, r.lateral(), true), axis(c, r.rotary(), false);
  for (int s = 0; s < 2; ++s) c.between("score", m.score()[s], 0, kMaxScore);
  for (const msg::SimEvent& e : m.events()) {
    c.known("event type", e.type(), static_cast<unsigned>(sim2d::EventType::Reset));
    c.between("event time_s", e.time_s(), 0, kMaxTime_s);
    c.between("event rod", e.rod(), -1, 7);
    c.between("event figure", e.figure(), -1, kMaxFigures - 1);
    c.between("event side", e.side(), -1, 1);
    c.finite("event value", e.value());
  }
  return c.verdict;
}

Verdict validate(const msg::RodFeedback& m) {
  Checker c;
  c.between("time_s", m.time_s(), 0, kMaxTime_s);
  for (double v : m.lateral_m()) c.within("lateral_m", v, kMaxPosition_m);
  for (double v : m.angle_rad()) c.finite("angle_rad", v);
  return c.verdict;
}

Verdict validate(const msg::BallEstimate& m) {
  Checker c;
  for (double t : {m.capture_time_s(), m.estimate_time_s(), m.publish_time_s()})
    c.between("time", t, -kMaxTime_s, kMaxTime_s);  // a real camera's clock may be epoch time
  if (!m.lost()) {  // a lost ball's state is the last one's, or none
    c.within("x_m", m.x_m(), kMaxPosition_m);
    c.within("y_m", m.y_m(), kMaxPosition_m);
    c.within("vx_mps", m.vx_mps(), kMaxSpeed_mps);
    c.within("vy_mps", m.vy_mps(), kMaxSpeed_mps);
    for (double v : m.covariance()) c.finite("covariance", v);
  }
  return c.verdict;
}

Verdict validate(const msg::CameraFrame& m) {
  Checker c;
  c.between("capture_time_s", m.capture_time_s(), -kMaxTime_s, kMaxTime_s);
  c.between("exposure_s", m.exposure_s(), 0, 10);
  c.consistent(m.channels() == 1 || m.channels() == 3,
               "channels " + std::to_string(m.channels()) + " (1 grey or 3 BGR)");
  c.consistent(m.width() > 0 && m.height() > 0, "an empty image");
  const size_t expected = size_t{m.width()} * m.height() * m.channels();
  c.consistent(m.data().size() == expected,
               std::to_string(m.data().size()) + " bytes for " + std::to_string(m.width()) + "x" +
                   std::to_string(m.height()) + "x" + std::to_string(m.channels()));
  return c.verdict;
}

Verdict validate(const msg::RodCommands& m) {
  Checker c;
  c.consistent(m.agent_id().size() <= kMaxIdLength,
               "agent_id of " + std::to_string(m.agent_id().size()) + " characters");
  unsigned roles = 0;
  for (const msg::RodCommand& rc : m.rods()) {
    const DecodedRodCommand d = decode(rc);
    if (!d.error.empty())
      return Verdict::drop(kBadCommand,
                           "from " + m.agent_id().substr(0, kMaxIdLength) + ": " + d.error);
    c.consistent(!(roles & (1u << d.role)), "two commands for role " + std::to_string(d.role));
    roles |= 1u << d.role;
  }
  return c.verdict;
}

Verdict validate(const msg::MotorCommand& m) {
  std::string error;
  if (!decode_motors(m, &error)) return Verdict::drop(kBadCommand, error);
  return Verdict::accept();
}

Verdict validate(const msg::MatchState& m) {
  Checker c;
  c.known("phase", m.phase(), 4);
  for (int s = 0; s < 2; ++s) c.between("score", m.score()[s], 0, kMaxScore);
  c.between("time_s", m.time_s(), 0, kMaxTime_s);
  c.between("time_limit_s", m.time_limit_s(), 0, kMaxTime_s);
  c.between("first_to", m.first_to(), 0, kMaxScore);
  return c.verdict;
}

const char* role_name(uint8_t role) {
  const std::optional<lockstep::Role> r = lockstep::role_of(role);
  return r ? lockstep::to_string(*r) : "unknown";
}

std::optional<int> side_named_by(const std::string& agent_id) {
  auto ends_with = [&](const std::string& tail) {
    return agent_id.size() > tail.size() &&
           agent_id.compare(agent_id.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (ends_with(".home")) return 0;
  if (ends_with(".away")) return 1;
  return std::nullopt;
}

Verdict validate(const msg::SimControl& m) {
  Checker c;
  c.known("kind", m.kind(), static_cast<unsigned>(lockstep::Kind::Resume));
  c.known("role", m.role(), static_cast<unsigned>(lockstep::Role::Sensor));
  c.consistent(m.side() <= 1 || m.side() == lockstep::kNoSide,
               "side " + std::to_string(m.side()) + " (0 home, 1 away, 255 none)");
  c.known("action", m.action(), static_cast<unsigned>(lockstep::Action::Reset));
  c.consistent(m.kind() != static_cast<uint8_t>(lockstep::Kind::Register) || m.period_ticks() >= 1,
               "a registration with period_ticks 0");
  c.consistent(!m.agent_id().empty() && m.agent_id().size() <= kMaxIdLength,
               "agent_id of " + std::to_string(m.agent_id().size()) + " characters");
  // An id that names a side (foos-agent.home) speaks for that side only: under DDS Security
  // the id is the writer's certificate CN, so the away side's identity cannot enlist itself
  // as a home player that home's control would wait for.
  const std::optional<int> named = side_named_by(m.agent_id());
  c.consistent(!named || m.side() == *named,
               m.agent_id().substr(0, kMaxIdLength) + " with side " + std::to_string(m.side()));
  c.within("x_m", m.x_m(), kMaxPosition_m);
  c.within("y_m", m.y_m(), kMaxPosition_m);
  c.within("vx_mps", m.vx_mps(), kMaxSpeed_mps);
  c.within("vy_mps", m.vy_mps(), kMaxSpeed_mps);
  for (double v : m.rod_lateral_m()) c.within("rod_lateral_m", v, kMaxPosition_m);
  for (double v : m.rod_angle_rad()) c.finite("rod_angle_rad", v);
  return c.verdict;
}

Verdict validate(const msg::Diagnostics& m) {
  Checker c;
  c.consistent(!m.process().empty(), "no process");
  return c.verdict;
}

}  // namespace foos::service

// FOOSREC1: IDL <-> protobuf, field by field in the order of idl/foos.idl, for converting old
// recordings (and for tests that make them). A new IDL field needs nothing here: FOOSREC1 files
// were written before it, and converting leaves it at its default.
#include <algorithm>
#include <array>

#include "foos/recording/legacy.h"

namespace foos::recording::legacy {

namespace {

template <class T, size_t N, class Repeated>
void copy_array(const std::array<T, N>& from, Repeated* to) {
  to->Reserve(static_cast<int>(N));
  for (const T& v : from) to->Add(v);
}

template <class T, size_t N, class Repeated>
void copy_array(const Repeated& from, std::array<T, N>& to) {
  to.fill(T{});
  const size_t n = std::min(N, static_cast<size_t>(from.size()));
  for (size_t i = 0; i < n; ++i) to[i] = static_cast<T>(from[static_cast<int>(i)]);
}

// --- table_state ---
pb::AxisState axis_to(const msg::AxisState& m) {
  pb::AxisState p;
  p.set_position(m.position());
  p.set_velocity(m.velocity());
  p.set_holding(m.holding());
  return p;
}
msg::AxisState axis_from(const pb::AxisState& p) {
  msg::AxisState m;
  m.position(p.position());
  m.velocity(p.velocity());
  m.holding(p.holding());
  return m;
}

// --- rod_command ---
pb::AxisPrimitives prims_to(const msg::AxisPrimitives& m) {
  pb::AxisPrimitives p;
  for (const msg::Primitive& s : m.steps()) {
    pb::Primitive* ps = p.add_steps();
    ps->set_start_s(s.start_s());
    ps->set_u(s.u());
  }
  p.set_end_s(m.end_s());
  return p;
}
msg::AxisPrimitives prims_from(const pb::AxisPrimitives& p) {
  msg::AxisPrimitives m;
  // The IDL sequence is bounded at 32; a longer one would not serialize on DDS.
  const int n = std::min(p.steps_size(), 32);
  for (int i = 0; i < n; ++i) {
    msg::Primitive s;
    s.start_s(p.steps(i).start_s());
    s.u(p.steps(i).u());
    m.steps().push_back(s);
  }
  m.end_s(p.end_s());
  return m;
}

// --- motor_command ---
pb::AxisDrive drive_to(const msg::AxisDrive& m) {
  pb::AxisDrive p;
  p.set_hold(m.hold());
  p.set_u(m.u());
  return p;
}
msg::AxisDrive drive_from(const pb::AxisDrive& p) {
  msg::AxisDrive m;
  m.hold(p.hold());
  m.u(p.u());
  return m;
}

}  // namespace

// --- foos/table_state ---------------------------------------------------------------------
pb::TableState to_proto(const msg::TableState& m) {
  pb::TableState p;
  p.set_table_id(m.table_id());
  p.set_tick(m.tick());
  p.set_time_s(m.time_s());
  pb::BallState* b = p.mutable_ball();
  b->set_x_m(m.ball().x_m());
  b->set_y_m(m.ball().y_m());
  b->set_vx_mps(m.ball().vx_mps());
  b->set_vy_mps(m.ball().vy_mps());
  b->set_in_play(m.ball().in_play());
  b->set_pinned_by(m.ball().pinned_by());
  for (const msg::RodState& r : m.rods()) {
    pb::RodState* pr = p.add_rods();
    *pr->mutable_lateral() = axis_to(r.lateral());
    *pr->mutable_rotary() = axis_to(r.rotary());
  }
  copy_array(m.score(), p.mutable_score());
  for (const msg::SimEvent& e : m.events()) {
    pb::SimEvent* pe = p.add_events();
    pe->set_type(e.type());
    pe->set_time_s(e.time_s());
    pe->set_rod(e.rod());
    pe->set_figure(e.figure());
    pe->set_side(e.side());
    pe->set_value(e.value());
  }
  return p;
}

msg::TableState from_proto(const pb::TableState& p) {
  msg::TableState m;
  m.table_id(p.table_id());
  m.tick(p.tick());
  m.time_s(p.time_s());
  m.ball().x_m(p.ball().x_m());
  m.ball().y_m(p.ball().y_m());
  m.ball().vx_mps(p.ball().vx_mps());
  m.ball().vy_mps(p.ball().vy_mps());
  m.ball().in_play(p.ball().in_play());
  m.ball().pinned_by(p.ball().pinned_by());
  const int rods = std::min(p.rods_size(), static_cast<int>(m.rods().size()));
  for (int r = 0; r < rods; ++r) {
    m.rods()[r].lateral(axis_from(p.rods(r).lateral()));
    m.rods()[r].rotary(axis_from(p.rods(r).rotary()));
  }
  copy_array(p.score(), m.score());
  const int events = std::min(p.events_size(), 256);  // the IDL bound
  for (int i = 0; i < events; ++i) {
    const pb::SimEvent& pe = p.events(i);
    msg::SimEvent e;
    e.type(static_cast<uint8_t>(pe.type()));
    e.time_s(pe.time_s());
    e.rod(pe.rod());
    e.figure(pe.figure());
    e.side(pe.side());
    e.value(pe.value());
    m.events().push_back(e);
  }
  return m;
}

// --- foos/rod_feedback --------------------------------------------------------------------
pb::RodFeedback to_proto(const msg::RodFeedback& m) {
  pb::RodFeedback p;
  p.set_table_id(m.table_id());
  p.set_tick(m.tick());
  p.set_time_s(m.time_s());
  copy_array(m.lateral_m(), p.mutable_lateral_m());
  copy_array(m.angle_rad(), p.mutable_angle_rad());
  return p;
}

msg::RodFeedback from_proto(const pb::RodFeedback& p) {
  msg::RodFeedback m;
  m.table_id(p.table_id());
  m.tick(p.tick());
  m.time_s(p.time_s());
  copy_array(p.lateral_m(), m.lateral_m());
  copy_array(p.angle_rad(), m.angle_rad());
  return m;
}

// --- foos/ball ----------------------------------------------------------------------------
pb::BallEstimate to_proto(const msg::BallEstimate& m) {
  pb::BallEstimate p;
  p.set_table_id(m.table_id());
  p.set_capture_time_s(m.capture_time_s());
  p.set_publish_time_s(m.publish_time_s());
  p.set_x_m(m.x_m());
  p.set_y_m(m.y_m());
  p.set_vx_mps(m.vx_mps());
  p.set_vy_mps(m.vy_mps());
  copy_array(m.covariance(), p.mutable_covariance());
  p.set_detected(m.detected());
  p.set_tick(m.tick());
  p.set_estimate_time_s(m.estimate_time_s());
  p.set_lost(m.lost());
  return p;
}

msg::BallEstimate from_proto(const pb::BallEstimate& p) {
  msg::BallEstimate m;
  m.table_id(p.table_id());
  m.capture_time_s(p.capture_time_s());
  m.publish_time_s(p.publish_time_s());
  m.x_m(p.x_m());
  m.y_m(p.y_m());
  m.vx_mps(p.vx_mps());
  m.vy_mps(p.vy_mps());
  copy_array(p.covariance(), m.covariance());
  m.detected(p.detected());
  m.tick(p.tick());
  m.estimate_time_s(p.estimate_time_s());
  m.lost(p.lost());
  return m;
}

// --- foos/<side>/rod_command --------------------------------------------------------------
pb::RodCommands to_proto(const msg::RodCommands& m) {
  pb::RodCommands p;
  p.set_table_id(m.table_id());
  p.set_agent_id(m.agent_id());
  p.set_tick(m.tick());
  for (const msg::RodCommand& r : m.rods()) {
    pb::RodCommand* pr = p.add_rods();
    pr->set_role(r.role());
    pr->set_mode(r.mode());
    pr->set_lateral(r.lateral());
    pr->set_rotary(r.rotary());
    *pr->mutable_lateral_primitives() = prims_to(r.lateral_primitives());
    *pr->mutable_rotary_primitives() = prims_to(r.rotary_primitives());
  }
  return p;
}

msg::RodCommands from_proto(const pb::RodCommands& p) {
  msg::RodCommands m;
  m.table_id(p.table_id());
  m.agent_id(p.agent_id());
  m.tick(p.tick());
  const int rods = std::min(p.rods_size(), 4);  // the IDL bound
  for (int i = 0; i < rods; ++i) {
    const pb::RodCommand& pr = p.rods(i);
    msg::RodCommand r;
    r.role(static_cast<uint8_t>(pr.role()));
    r.mode(static_cast<uint8_t>(pr.mode()));
    r.lateral(pr.lateral());
    r.rotary(pr.rotary());
    r.lateral_primitives(prims_from(pr.lateral_primitives()));
    r.rotary_primitives(prims_from(pr.rotary_primitives()));
    m.rods().push_back(r);
  }
  return m;
}

// --- foos/motor_command -------------------------------------------------------------------
pb::MotorCommand to_proto(const msg::MotorCommand& m) {
  pb::MotorCommand p;
  p.set_table_id(m.table_id());
  p.set_side(m.side());
  p.set_tick(m.tick());
  for (const msg::RodDrive& r : m.rods()) {
    pb::RodDrive* pr = p.add_rods();
    *pr->mutable_lateral() = drive_to(r.lateral());
    *pr->mutable_rotary() = drive_to(r.rotary());
  }
  return p;
}

msg::MotorCommand from_proto(const pb::MotorCommand& p) {
  msg::MotorCommand m;
  m.table_id(p.table_id());
  m.side(static_cast<uint8_t>(p.side()));
  m.tick(p.tick());
  const int rods = std::min(p.rods_size(), static_cast<int>(m.rods().size()));
  for (int r = 0; r < rods; ++r) {
    m.rods()[r].lateral(drive_from(p.rods(r).lateral()));
    m.rods()[r].rotary(drive_from(p.rods(r).rotary()));
  }
  return m;
}

// --- foos/match ---------------------------------------------------------------------------
pb::MatchState to_proto(const msg::MatchState& m) {
  pb::MatchState p;
  p.set_table_id(m.table_id());
  p.set_seq(m.seq());
  p.set_phase(m.phase());
  copy_array(m.score(), p.mutable_score());
  p.set_time_s(m.time_s());
  p.set_time_limit_s(m.time_limit_s());
  p.set_first_to(m.first_to());
  p.set_serves(m.serves());
  p.set_stuck_reserves(m.stuck_reserves());
  p.set_last_event(m.last_event());
  p.set_state_blob(m.state_blob());
  return p;
}

msg::MatchState from_proto(const pb::MatchState& p) {
  msg::MatchState m;
  m.table_id(p.table_id());
  m.seq(p.seq());
  m.phase(static_cast<uint8_t>(p.phase()));
  copy_array(p.score(), m.score());
  m.time_s(p.time_s());
  m.time_limit_s(p.time_limit_s());
  m.first_to(p.first_to());
  m.serves(p.serves());
  m.stuck_reserves(p.stuck_reserves());
  m.last_event(p.last_event());
  m.state_blob(p.state_blob());
  return m;
}

// --- foos/sim_control ---------------------------------------------------------------------
pb::SimControl to_proto(const msg::SimControl& m) {
  pb::SimControl p;
  p.set_table_id(m.table_id());
  p.set_agent_id(m.agent_id());
  p.set_kind(m.kind());
  p.set_role(m.role());
  p.set_side(m.side());
  p.set_period_ticks(m.period_ticks());
  p.set_tick(m.tick());
  p.set_action(m.action());
  p.set_x_m(m.x_m());
  p.set_y_m(m.y_m());
  p.set_vx_mps(m.vx_mps());
  p.set_vy_mps(m.vy_mps());
  p.set_ball_in_play(m.ball_in_play());
  copy_array(m.rod_lateral_m(), p.mutable_rod_lateral_m());
  copy_array(m.rod_angle_rad(), p.mutable_rod_angle_rad());
  return p;
}

msg::SimControl from_proto(const pb::SimControl& p) {
  msg::SimControl m;
  m.table_id(p.table_id());
  m.agent_id(p.agent_id());
  m.kind(static_cast<uint8_t>(p.kind()));
  m.role(static_cast<uint8_t>(p.role()));
  m.side(static_cast<uint8_t>(p.side()));
  m.period_ticks(p.period_ticks());
  m.tick(p.tick());
  m.action(static_cast<uint8_t>(p.action()));
  m.x_m(p.x_m());
  m.y_m(p.y_m());
  m.vx_mps(p.vx_mps());
  m.vy_mps(p.vy_mps());
  m.ball_in_play(p.ball_in_play());
  copy_array(p.rod_lateral_m(), m.rod_lateral_m());
  copy_array(p.rod_angle_rad(), m.rod_angle_rad());
  return m;
}

// --- foos/diagnostics ---------------------------------------------------------------------
pb::Diagnostics to_proto(const msg::Diagnostics& m) {
  pb::Diagnostics p;
  p.set_table_id(m.table_id());
  p.set_process(m.process());
  p.set_time_s(m.time_s());
  p.set_received(m.received());
  p.set_dropped(m.dropped());
  p.set_last_drop_reason(m.last_drop_reason());
  p.set_rate_hz(m.rate_hz());
  p.set_watchdog_trips(m.watchdog_trips());
  p.set_processing_time_s(m.processing_time_s());
  p.set_detection_rate(m.detection_rate());
  return p;
}

msg::Diagnostics from_proto(const pb::Diagnostics& p) {
  msg::Diagnostics m;
  m.table_id(p.table_id());
  m.process(p.process());
  m.time_s(p.time_s());
  m.received(p.received());
  m.dropped(p.dropped());
  m.last_drop_reason(p.last_drop_reason());
  m.rate_hz(p.rate_hz());
  m.watchdog_trips(p.watchdog_trips());
  m.processing_time_s(p.processing_time_s());
  m.detection_rate(p.detection_rate());
  return m;
}

// --- samples ------------------------------------------------------------------------------
void set_payload(pb::Sample& s, const Payload& payload) {
  struct Set {
    pb::Sample& s;
    void operator()(const msg::TableState& m) { *s.mutable_table_state() = to_proto(m); }
    void operator()(const msg::RodFeedback& m) { *s.mutable_rod_feedback() = to_proto(m); }
    void operator()(const msg::BallEstimate& m) { *s.mutable_ball() = to_proto(m); }
    void operator()(const msg::RodCommands& m) { *s.mutable_rod_commands() = to_proto(m); }
    void operator()(const msg::MotorCommand& m) { *s.mutable_motor_command() = to_proto(m); }
    void operator()(const msg::MatchState& m) { *s.mutable_match() = to_proto(m); }
    void operator()(const msg::SimControl& m) { *s.mutable_sim_control() = to_proto(m); }
    void operator()(const msg::Diagnostics& m) { *s.mutable_diagnostics() = to_proto(m); }
  };
  std::visit(Set{s}, payload);
}

std::optional<Payload> payload_of(const pb::Sample& s) {
  switch (s.payload_case()) {
    case pb::Sample::kTableState:
      return from_proto(s.table_state());
    case pb::Sample::kRodFeedback:
      return from_proto(s.rod_feedback());
    case pb::Sample::kBall:
      return from_proto(s.ball());
    case pb::Sample::kRodCommands:
      return from_proto(s.rod_commands());
    case pb::Sample::kMotorCommand:
      return from_proto(s.motor_command());
    case pb::Sample::kMatch:
      return from_proto(s.match());
    case pb::Sample::kSimControl:
      return from_proto(s.sim_control());
    case pb::Sample::kDiagnostics:
      return from_proto(s.diagnostics());
    case pb::Sample::PAYLOAD_NOT_SET:
      break;
  }
  return std::nullopt;
}

}  // namespace foos::recording::legacy

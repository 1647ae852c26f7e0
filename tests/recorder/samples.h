// Samples of every recorded topic type with every field set, for the recording tests.
#pragma once

#include <foos.h>

#include <string>
#include <vector>

#include "foos/recording/recording.h"

namespace foos::recording::test {

// Values that differ per sample and per field, with fractions that are not exact in binary,
// so that a field copied to the wrong place or through a float shows.
inline double v(int i, int field) {
  return (i + 1) * 0.1 + field / 3.0 - 2.5;
}

inline msg::TableState table_state(int i) {
  msg::TableState m;
  m.table_id("table-7");
  m.tick(1000 + i);
  m.time_s(v(i, 0));
  m.ball().x_m(v(i, 1));
  m.ball().y_m(v(i, 2));
  m.ball().vx_mps(v(i, 3));
  m.ball().vy_mps(v(i, 4));
  m.ball().in_play(i % 2 == 0);
  m.ball().pinned_by(i % 5 - 1);
  for (int r = 0; r < 8; ++r) {
    m.rods()[r].lateral().position(v(i, 10 + r));
    m.rods()[r].lateral().velocity(v(i, 20 + r));
    m.rods()[r].lateral().holding(r % 2 == 0);
    m.rods()[r].rotary().position(v(i, 30 + r) * 100);  // angles are not wrapped
    m.rods()[r].rotary().velocity(v(i, 40 + r));
    m.rods()[r].rotary().holding(r % 3 == 0);
  }
  m.score()[0] = i % 7;
  m.score()[1] = i % 4;
  for (int e = 0; e < i % 4; ++e) {
    msg::SimEvent ev;
    ev.type(static_cast<uint8_t>(e + 1));
    ev.time_s(v(i, 50 + e));
    ev.rod(e);
    ev.figure(e - 1);
    ev.side(e % 2);
    ev.value(v(i, 60 + e));
    m.events().push_back(ev);
  }
  return m;
}

inline msg::RodFeedback rod_feedback(int i) {
  msg::RodFeedback m;
  m.table_id("table-7");
  m.tick(2000 + i);
  m.time_s(v(i, 0));
  for (int r = 0; r < 8; ++r) {
    m.lateral_m()[r] = v(i, r);
    m.angle_rad()[r] = -v(i, 10 + r);
  }
  return m;
}

inline msg::BallEstimate ball(int i) {
  msg::BallEstimate m;
  m.table_id("table-7");
  m.capture_time_s(v(i, 0));
  m.publish_time_s(v(i, 1));
  m.x_m(v(i, 2));
  m.y_m(v(i, 3));
  m.vx_mps(v(i, 4));
  m.vy_mps(v(i, 5));
  for (int k = 0; k < 16; ++k) m.covariance()[k] = v(i, 10 + k) * 1e-6;
  m.detected(i % 3 != 0);
  m.tick(static_cast<uint64_t>(i) * 7);
  m.estimate_time_s(v(i, 6));
  m.lost(i % 4 == 0);
  return m;
}

inline msg::RodCommands rod_commands(int i) {
  msg::RodCommands m;
  m.table_id("table-7");
  // Not UTF-8: nothing upstream guarantees it, and the file must still read back.
  m.agent_id(std::string("player.\xff\xfe") + std::to_string(i));
  m.tick(3000 + i);
  for (int r = 0; r < 1 + i % 4; ++r) {
    msg::RodCommand c;
    c.role(static_cast<uint8_t>(r));
    c.mode(static_cast<uint8_t>(i % 5));
    c.lateral(v(i, r));
    c.rotary(v(i, 10 + r));
    for (int k = 0; k < i % 3; ++k) {
      msg::Primitive lat, rot;
      lat.start_s(v(i, 20 + k));
      lat.u(v(i, 30 + k) / 10);
      rot.start_s(v(i, 40 + k));
      rot.u(-v(i, 50 + k) / 10);
      c.lateral_primitives().steps().push_back(lat);
      c.rotary_primitives().steps().push_back(rot);
    }
    c.lateral_primitives().end_s(v(i, 60));
    c.rotary_primitives().end_s(v(i, 61));
    m.rods().push_back(c);
  }
  return m;
}

inline msg::MotorCommand motor_command(int i) {
  msg::MotorCommand m;
  m.table_id("table-7");
  m.side(static_cast<uint8_t>(i % 2));
  m.tick(4000 + i);
  for (int r = 0; r < 4; ++r) {
    m.rods()[r].lateral().hold(r == i % 4);
    m.rods()[r].lateral().u(static_cast<float>(v(i, r) / 10));
    m.rods()[r].rotary().hold(r != i % 4);
    m.rods()[r].rotary().u(static_cast<float>(-v(i, 10 + r) / 10));
  }
  return m;
}

inline msg::MatchState match(int i) {
  msg::MatchState m;
  m.table_id("table-7");
  m.seq(5000 + i);
  m.phase(static_cast<uint8_t>(i % 4));
  m.score()[0] = i % 6;
  m.score()[1] = i % 3;
  m.time_s(v(i, 0));
  m.time_limit_s(300);
  m.first_to(5);
  m.serves(static_cast<uint32_t>(i));
  m.stuck_reserves(static_cast<uint32_t>(i / 2));
  m.last_event(i % 2 ? "goal home" : "kickoff");
  // Not text, but no NUL: CDR strings end at the first NUL (see the test of that).
  m.state_blob(std::string("blob\x01with\xff\x7f bytes") + std::to_string(i));
  return m;
}

inline msg::SimControl sim_control(int i) {
  msg::SimControl m;
  m.table_id("table-7");
  m.agent_id("foos-control.home");
  m.kind(static_cast<uint8_t>(i % 5));
  m.role(static_cast<uint8_t>(i % 4));
  m.side(i % 3 == 2 ? 255 : static_cast<uint8_t>(i % 3));
  m.period_ticks(static_cast<uint32_t>(1 + i % 4));
  m.tick(6000 + i);
  m.action(static_cast<uint8_t>(i % 3));
  m.x_m(v(i, 0));
  m.y_m(v(i, 1));
  m.vx_mps(v(i, 2));
  m.vy_mps(v(i, 3));
  return m;
}

inline msg::Diagnostics diagnostics(int i) {
  msg::Diagnostics m;
  m.table_id("table-7");
  m.process("foos-sim");
  m.time_s(v(i, 0));
  m.received(7000 + i);
  m.dropped(static_cast<uint64_t>(i));
  m.last_drop_reason("motor_command power 2 is not in [-1, 1]");
  m.rate_hz(v(i, 1) * 1000);
  return m;
}

struct Expected {
  std::string topic;
  recording::Payload payload;
  double unix_s, monotonic_s;
};

// N samples of every type, interleaved as a live recording would be.
inline std::vector<Expected> samples_of_every_type(int n) {
  std::vector<Expected> out;
  for (int i = 0; i < n; ++i) {
    const double t = 0.005 * i;
    auto add = [&](const std::string& topic, recording::Payload p) {
      out.push_back({topic, std::move(p), 1.7e9 + t + out.size() * 1e-6, t + out.size() * 1e-7});
    };
    add("foos/table_state", table_state(i));
    add("foos/rod_feedback", rod_feedback(i));
    add("foos/ball", ball(i));
    add(i % 2 ? "foos/away/rod_command" : "foos/home/rod_command", rod_commands(i));
    add("foos/motor_command", motor_command(i));
    add("foos/match", match(i));
    add("foos/sim_control", sim_control(i));
    add("foos/diagnostics", diagnostics(i));
  }
  return out;
}

// A header with every recorded topic, in foos-recorder's order.
inline Header test_header() {
  Header h;
  h.table_id = "table-7";
  h.table_config_yaml = "table:\n  field:\n    length_m: 1.1\n";
  h.seed = 42;
  h.start_unix_s = 1.7e9 + 0.125;
  h.command_line = {"foos-recorder", "--table-id", "table-7", "--out", "x.foosrec"};
  h.idl_sha256 = build_idl_sha256();
  h.idl_text = build_idl_text();
  h.topics = {{"foos/table_state", type_name<msg::TableState>()},
              {"foos/rod_feedback", type_name<msg::RodFeedback>()},
              {"foos/ball", type_name<msg::BallEstimate>()},
              {"foos/home/rod_command", type_name<msg::RodCommands>()},
              {"foos/away/rod_command", type_name<msg::RodCommands>()},
              {"foos/motor_command", type_name<msg::MotorCommand>()},
              {"foos/match", type_name<msg::MatchState>()},
              {"foos/sim_control", type_name<msg::SimControl>()},
              {"foos/diagnostics", type_name<msg::Diagnostics>()}};
  return h;
}

inline Sample to_sample(const Expected& e) {
  Sample s;
  s.receive_unix_s = e.unix_s;
  s.receive_monotonic_s = e.monotonic_s;
  s.topic = e.topic;
  s.type = type_name_of(e.payload);
  encode(e.payload, s.cdr);
  return s;
}

}  // namespace foos::recording::test

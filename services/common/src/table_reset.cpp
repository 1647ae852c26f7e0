#include "foos/service/table_reset.h"

#include "foos/lockstep/roster.h"
#include "foos/sim2d/step.h"

namespace foos::service {

msg::SimControl reset_message(const msg::SimControl& registration, const sim2d::TableState& s,
                              uint64_t tick, uint32_t epoch) {
  msg::SimControl c = registration;
  c.kind(static_cast<uint8_t>(lockstep::Kind::Ack));
  c.tick(tick);
  c.epoch(epoch);
  c.action(static_cast<uint8_t>(lockstep::Action::Reset));
  c.ball_in_play(s.ball.in_play);
  c.x_m(s.ball.x_m);
  c.y_m(s.ball.y_m);
  c.vx_mps(s.ball.vx_mps);
  c.vy_mps(s.ball.vy_mps);
  for (int r = 0; r < sim2d::kRods; ++r) {
    c.rod_lateral_m()[r] = s.rods[r].lateral.position;
    c.rod_angle_rad()[r] = s.rods[r].rotary.position;
  }
  return c;
}

void TableReset::send(const msg::SimControl& reset, double time_s) {
  last_ = reset;
  writer_.write(last_);
  pending_ = true;
  sent_s_ = time_s;
}

bool TableReset::arrived(const msg::TableState& m, double* reset_time_s, std::string* what) {
  if (what) what->clear();
  if (!pending_) return false;
  for (const msg::SimEvent& e : m.events())
    if (e.type() == static_cast<uint8_t>(sim2d::EventType::Reset) &&
        e.value() == static_cast<double>(last_.tick())) {
      pending_ = false;
      if (reset_time_s) *reset_time_s = e.time_s();
      return true;
    }
  if (m.time_s() - sent_s_ >= resend_after_s_ - 1e-9) {
    if (resends_++ == 0 && what)
      *what = "the reset of tick " + std::to_string(last_.tick()) + " is not in after " +
              std::to_string(resend_after_s_) +
              " s of table time: sending it again (has foos-sim matched this agent? "
              "foos-sim --wait-players makes it wait)";
    msg::SimControl again = last_;
    again.tick(m.tick());
    send(again, m.time_s());
  }
  return false;
}

}  // namespace foos::service

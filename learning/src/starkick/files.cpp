#include "foos/starkick/files.h"

#include <cmath>
#include <sstream>

#include "foos/learning/checkpoint.h"
#include "foos/sim2d/table_config.h"
#include "starkick.pb.h"

namespace foos::starkick {

namespace {

constexpr std::string_view kDemoMagic = "FOOSDEM1";
constexpr std::string_view kLearnedMagic = "FOOSSKL1";

[[noreturn]] void fail(const std::string& path, const std::string& reason) {
  throw StarKickFileError(path + ": " + reason);
}

// The framing is checkpoint.h's: one format, one reader for every Foos file.
void write_framed(const std::string& path, std::string_view magic,
                  const google::protobuf::Message& m) {
  std::string payload;
  if (!m.SerializeToString(&payload)) fail(path, "cannot serialise");
  try {
    learning::write_file_atomically(path, learning::frame(magic, payload));
  } catch (const learning::CheckpointError& e) {
    throw StarKickFileError(e.what());
  }
}

void read_framed(const std::string& path, std::string_view magic, const std::string& kind,
                 google::protobuf::Message* m) {
  std::string bytes;
  std::string_view payload;
  try {
    bytes = learning::read_file_bytes(path);
    payload = learning::unframe(path, bytes, {magic}, kind);
  } catch (const learning::CheckpointError& e) {
    throw StarKickFileError(e.what());
  }
  if (!m->ParseFromArray(payload.data(), static_cast<int>(payload.size())))
    fail(path, "payload is not a valid " + kind + " message");
}

void to_pb(const control::AxisPrimitives& p, pb::AxisPrimitives* out) {
  for (const control::Primitive& s : p.steps) {
    pb::Primitive* q = out->add_steps();
    q->set_start_s(s.start_s);
    q->set_u(s.u);
  }
  out->set_end_s(p.end_s);
}

control::AxisPrimitives from_pb(const pb::AxisPrimitives& p, const std::string& path,
                                const std::string& field) {
  control::AxisPrimitives out;
  for (int i = 0; i < p.steps_size(); ++i) {
    const auto& s = p.steps(i);
    const std::string f = field + ".steps[" + std::to_string(i) + "]";
    if (!std::isfinite(s.start_s()) || s.start_s() < 0) fail(path, f + ".start_s: must be >= 0");
    if (!(std::abs(s.u()) <= 1)) fail(path, f + ".u: must be in [-1, 1]");
    if (i > 0 && s.start_s() < p.steps(i - 1).start_s())
      fail(path, f + ".start_s: must not be before the previous step's");
    out.steps.push_back({s.start_s(), s.u()});
  }
  out.end_s = p.end_s();
  if (!(out.end_s >= 0 && out.end_s <= control::kMaxPrimitiveDuration_s))
    fail(path, field + ".end_s: must be in [0, 10] s");
  return out;
}

}  // namespace

std::string check_demonstration(const Demonstration& d) {
  if (d.t_s.size() < 2)
    return "t_s: at least 2 samples needed, got " + std::to_string(d.t_s.size());
  if (d.lateral_m.size() != d.t_s.size())
    return "lateral_m: " + std::to_string(d.lateral_m.size()) + " values, t_s has " +
           std::to_string(d.t_s.size());
  if (d.angle_rad.size() != d.t_s.size())
    return "angle_rad: " + std::to_string(d.angle_rad.size()) + " values, t_s has " +
           std::to_string(d.t_s.size());
  for (size_t i = 0; i < d.t_s.size(); ++i) {
    std::string at = "[";
    at += std::to_string(i);
    at += ']';
    if (!std::isfinite(d.t_s[i]) || !std::isfinite(d.lateral_m[i]) ||
        !std::isfinite(d.angle_rad[i]))
      return "sample" + at + ": not a finite number";
    if (i > 0 && !(d.t_s[i] > d.t_s[i - 1])) return "t_s" + at + ": times must increase";
  }
  if (d.t_s.back() - d.t_s.front() > control::kMaxPrimitiveDuration_s)
    return "t_s: longer than 10 s";
  if (sim2d::rod_index(d.rod) < 0) return "rod: not a rod id (" + d.rod + ")";
  return "";
}

void save_demonstration(const std::string& path, const Demonstration& d) {
  if (auto e = check_demonstration(d); !e.empty()) fail(path, "refused to write: " + e);
  pb::Demonstration m;
  m.set_format_version(kDemonstrationFormatVersion);
  m.set_description(d.description);
  m.set_rod(d.rod);
  for (size_t i = 0; i < d.t_s.size(); ++i) {
    m.add_t_s(d.t_s[i]);
    m.add_lateral_m(d.lateral_m[i]);
    m.add_angle_rad(d.angle_rad[i]);
  }
  write_framed(path, kDemoMagic, m);
}

Demonstration load_demonstration(const std::string& path) {
  pb::Demonstration m;
  read_framed(path, kDemoMagic, "Foos slide-kick demonstration", &m);
  if (m.format_version() != kDemonstrationFormatVersion)
    fail(path, "format_version: " + std::to_string(m.format_version()) + ", this build reads " +
                   std::to_string(kDemonstrationFormatVersion));
  Demonstration d;
  d.description = m.description();
  d.rod = m.rod();
  d.t_s.assign(m.t_s().begin(), m.t_s().end());
  d.lateral_m.assign(m.lateral_m().begin(), m.lateral_m().end());
  d.angle_rad.assign(m.angle_rad().begin(), m.angle_rad().end());
  if (auto e = check_demonstration(d); !e.empty()) fail(path, e);
  return d;
}

void save_learned_state(const std::string& path, const LearnedState& s) {
  pb::LearnedState m;
  m.set_format_version(kLearnedStateFormatVersion);
  m.set_demonstration_description(s.demonstration_description);
  pb::LockState* l = m.mutable_lock();
  l->set_a_w_rad(s.lock.a_w_rad);
  l->set_x_w_m(s.lock.x_w_m);
  l->set_trials(s.lock.trials);
  l->set_locks(s.lock.locks);
  l->set_has_best(s.lock.has_best);
  l->set_best_a_l_rad(s.lock.best_a_l_rad);
  l->set_best_x_l_m(s.lock.best_x_l_m);
  l->set_a0_rad(s.lock.a0_rad);
  l->set_x0_m(s.lock.x0_m);
  for (const auto& [key, n] : s.lock.locks_per_set) {
    pb::LocksPerSet* e = l->add_locks_per_set();
    e->set_angle_index(key.first);
    e->set_x_index(key.second);
    e->set_locks(n);
  }
  pb::SlideKickState* k = m.mutable_slide_kick();
  to_pb(s.slide_kick.lateral, k->mutable_lateral());
  to_pb(s.slide_kick.rotary, k->mutable_rotary());
  to_pb(s.slide_kick.best_lateral, k->mutable_best_lateral());
  to_pb(s.slide_kick.best_rotary, k->mutable_best_rotary());
  k->set_has_best(s.slide_kick.has_best);
  k->set_best_score(s.slide_kick.best_score);
  k->set_first_score(s.slide_kick.first_score);
  k->set_first_d_lateral(s.slide_kick.first_d_lateral);
  k->set_first_d_angle(s.slide_kick.first_d_angle);
  k->set_trials(s.slide_kick.trials);
  k->set_trials_since_best(s.slide_kick.trials_since_best);
  write_framed(path, kLearnedMagic, m);
}

LearnedState load_learned_state(const std::string& path) {
  pb::LearnedState m;
  read_framed(path, kLearnedMagic, "Foos Star-Kick learned state", &m);
  if (m.format_version() != kLearnedStateFormatVersion)
    fail(path, "format_version: " + std::to_string(m.format_version()) + ", this build reads " +
                   std::to_string(kLearnedStateFormatVersion));
  LearnedState s;
  s.demonstration_description = m.demonstration_description();
  const pb::LockState& l = m.lock();
  for (double v : {l.a_w_rad(), l.x_w_m(), l.best_a_l_rad(), l.best_x_l_m(), l.a0_rad(), l.x0_m()})
    if (!std::isfinite(v)) fail(path, "lock: a parameter is not a finite number");
  s.lock.a_w_rad = l.a_w_rad();
  s.lock.x_w_m = l.x_w_m();
  s.lock.trials = static_cast<int>(l.trials());
  s.lock.locks = static_cast<int>(l.locks());
  if (s.lock.locks > s.lock.trials) fail(path, "lock.locks: more locks than trials");
  s.lock.has_best = l.has_best();
  s.lock.best_a_l_rad = l.best_a_l_rad();
  s.lock.best_x_l_m = l.best_x_l_m();
  s.lock.a0_rad = l.a0_rad();
  s.lock.x0_m = l.x0_m();
  for (const auto& e : l.locks_per_set())
    s.lock.locks_per_set[{e.angle_index(), e.x_index()}] = static_cast<int>(e.locks());
  const pb::SlideKickState& k = m.slide_kick();
  s.slide_kick.lateral = from_pb(k.lateral(), path, "slide_kick.lateral");
  s.slide_kick.rotary = from_pb(k.rotary(), path, "slide_kick.rotary");
  s.slide_kick.best_lateral = from_pb(k.best_lateral(), path, "slide_kick.best_lateral");
  s.slide_kick.best_rotary = from_pb(k.best_rotary(), path, "slide_kick.best_rotary");
  s.slide_kick.has_best = k.has_best();
  s.slide_kick.best_score = k.best_score();
  s.slide_kick.first_score = k.first_score();
  s.slide_kick.first_d_lateral = k.first_d_lateral();
  s.slide_kick.first_d_angle = k.first_d_angle();
  s.slide_kick.trials = static_cast<int>(k.trials());
  s.slide_kick.trials_since_best = static_cast<int>(k.trials_since_best());
  return s;
}

}  // namespace foos::starkick

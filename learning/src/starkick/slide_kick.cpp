#include "foos/starkick/slide_kick.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace foos::starkick {

namespace {

double min_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10 - 15 * s + 6 * s * s);
}

double interpolate(const std::vector<double>& t, const std::vector<double>& v, double at) {
  if (at <= t.front()) return v.front();
  if (at >= t.back()) return v.back();
  const auto it = std::upper_bound(t.begin(), t.end(), at);
  const size_t i = static_cast<size_t>(it - t.begin());
  const double f = (at - t[i - 1]) / (t[i] - t[i - 1]);
  return v[i - 1] + f * (v[i] - v[i - 1]);
}

// Starts within [0, end_s] and in order, as control::validate_command wants them.
control::AxisPrimitives ordered(control::AxisPrimitives p) {
  for (size_t i = 0; i < p.steps.size(); ++i) {
    p.steps[i].start_s = std::clamp(p.steps[i].start_s, 0.0, p.end_s);
    if (i > 0) p.steps[i].start_s = std::max(p.steps[i].start_s, p.steps[i - 1].start_s);
  }
  return p;
}

int sign_of(const Segment& s) {
  return s.significant ? (s.slope > 0 ? 1 : -1) : 0;
}

// The segments that became primitives: the significant ones, and the flat stretch after each
// significant one (a stop primitive of power 0).
std::vector<Segment> primitive_segments(const std::vector<Segment>& segments) {
  std::vector<Segment> out;
  bool moving = false;
  for (const Segment& s : segments) {
    if (s.significant) {
      out.push_back(s);
      moving = true;
    } else if (moving) {
      Segment stop = s;
      stop.slope = 0;
      out.push_back(stop);
      moving = false;
    }
  }
  return out;
}

}  // namespace

Demonstration normalised(Demonstration d) {
  if (d.t_s.empty()) return d;
  const double t0 = d.t_s.front(), y0 = d.lateral_m.front(), a0 = d.angle_rad.front();
  for (double& t : d.t_s) t -= t0;
  for (double& y : d.lateral_m) y -= y0;
  for (double& a : d.angle_rad) a -= a0;
  return d;
}

Demonstration synthesise_human_slide_kick(const HumanSlideKickModel& m) {
  Demonstration d;
  char desc[400];
  std::snprintf(desc, sizeof desc,
                "SYNTHESISED, not recorded: a stated motion model of a human slide-kick "
                "(foos::starkick::HumanSlideKickModel): minimum-jerk slide of %.0f mm from %.0f "
                "to %.0f ms, minimum-jerk forward turn of %.2f rad from %.0f to %.0f ms, tremor "
                "sigma %.1f mm / %.3f rad, %d samples at %.0f ms, seed %llu",
                m.slide_m * 1e3, m.slide_start_s * 1e3, m.slide_end_s * 1e3, m.turn_rad,
                m.turn_start_s * 1e3, m.turn_end_s * 1e3, m.tremor_lateral_m * 1e3,
                m.tremor_angle_rad, m.samples, m.sample_period_s * 1e3,
                static_cast<unsigned long long>(m.seed));
  d.description = desc;
  std::mt19937_64 rng(m.seed);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < m.samples; ++i) {
    const double t = i * m.sample_period_s;
    d.t_s.push_back(t);
    const double y =
        m.slide_m * min_jerk((t - m.slide_start_s) / (m.slide_end_s - m.slide_start_s));
    const double a = m.turn_rad * min_jerk((t - m.turn_start_s) / (m.turn_end_s - m.turn_start_s));
    d.lateral_m.push_back(i == 0 ? 0.0 : y + m.tremor_lateral_m * n(rng));
    d.angle_rad.push_back(i == 0 ? 0.0 : a + m.tremor_angle_rad * n(rng));
  }
  return d;
}

control::AxisPrimitives primitives_from_segments(const std::vector<Segment>& segments,
                                                 double motor_max_speed, double end_s) {
  control::AxisPrimitives p;
  for (const Segment& s : primitive_segments(segments))
    p.steps.push_back({s.start_s, std::clamp(s.slope / motor_max_speed, -1.0, 1.0)});
  p.end_s = std::max(end_s, p.steps.empty() ? 0.0 : p.steps.back().start_s);
  return p;
}

double similarity_d_a(const std::vector<double>& robot_t, const std::vector<double>& robot_v,
                      const std::vector<double>& human_t, const std::vector<double>& human_v) {
  if (robot_t.size() != robot_v.size() || human_t.size() != human_v.size() || human_t.empty())
    throw std::invalid_argument("similarity_d_a: times and values differ in count");
  double d = 0;
  for (size_t i = 0; i < robot_t.size(); ++i) {
    const double diff = robot_v[i] - interpolate(human_t, human_v, robot_t[i]);
    d += std::sqrt(diff * diff);  // eq. 3 as the paper writes it
  }
  return d;
}

control::AxisPrimitives refine_primitives(const control::AxisPrimitives& current,
                                          const std::vector<Segment>& human_segments,
                                          const std::vector<Segment>& robot_segments,
                                          const AxisImitationConfig& c, double scale) {
  const std::vector<Segment> human = primitive_segments(human_segments);
  control::AxisPrimitives next = current;
  for (size_t i = 0; i < human.size() && i < next.steps.size(); ++i) {
    const Segment& h = human[i];
    const int sign = h.slope == 0 ? 0 : (h.slope > 0 ? 1 : -1);
    // The robot's segment doing the same thing (same direction, or standing) that overlaps the
    // human's most in time. None: the robot did not perform it (k_i = 0, s_i = s_hi).
    const Segment* match = nullptr;
    size_t match_at = 0;
    double best_overlap = 0;
    for (size_t j = 0; j < robot_segments.size(); ++j) {
      const Segment& r = robot_segments[j];
      if (sign_of(r) != sign) continue;
      const double overlap = std::min(r.end_s, h.end_s) - std::max(r.start_s, h.start_s);
      if (overlap > best_overlap) match = &r, match_at = j, best_overlap = overlap;
    }
    const double k_i = match ? (sign == 0 ? 0.0 : match->slope) : 0.0;
    double s_i = match ? match->start_s : h.start_s;
    // A motion's onset is what its first primitive times: where the human's motion starts, the
    // robot's counts from its own onset, the first of its run of segments in that direction
    // (the filter often cuts a lagging start into a slow and a fast piece).
    const bool human_onset =
        i == 0 || sign == 0 || human[i - 1].slope == 0 || (human[i - 1].slope > 0) != (sign > 0);
    if (match && human_onset)
      while (match_at > 0 && sign_of(robot_segments[match_at - 1]) == sign)
        s_i = robot_segments[--match_at].start_s;
    control::Primitive& p = next.steps[i];
    if (sign != 0)
      p.u = std::clamp(p.u + scale * c.w1 * (h.slope - k_i) / c.motor_max_speed, -1.0, 1.0);
    p.start_s = std::max(0.0, p.start_s + scale * c.w2 * (h.start_s - s_i));
  }
  return ordered(next);
}

namespace {

control::AxisPrimitives blend(const control::AxisPrimitives& from,
                              const control::AxisPrimitives& to, double f) {
  control::AxisPrimitives out = from;
  for (size_t i = 0; i < out.steps.size() && i < to.steps.size(); ++i) {
    out.steps[i].u += f * (to.steps[i].u - from.steps[i].u);
    out.steps[i].start_s += f * (to.steps[i].start_s - from.steps[i].start_s);
  }
  return ordered(out);
}

}  // namespace

SlideKickLearner::SlideKickLearner(const SlideKickConfig& config, const Demonstration& demo)
    : config_(config), demo_(normalised(demo)) {
  const double end_s = demo_.t_s.empty() ? 0.0 : demo_.t_s.back();
  const auto lat = filter_segments(demo_.t_s, demo_.lateral_m, config_.lateral.filter);
  const auto rot = filter_segments(demo_.t_s, demo_.angle_rad, config_.rotary.filter);
  human_lateral_ = lat;
  human_rotary_ = rot;
  state_.lateral = primitives_from_segments(lat, config_.lateral.motor_max_speed, end_s);
  state_.rotary = primitives_from_segments(rot, config_.rotary.motor_max_speed, end_s);
}

SlideKickLearner::SlideKickLearner(const SlideKickConfig& config, const Demonstration& demo,
                                   const SlideKickState& state)
    : SlideKickLearner(config, demo) {
  state_ = state;
}

control::RodCommand SlideKickLearner::command() const {
  control::RodCommand c;
  c.mode = control::Mode::Primitives;
  c.lateral_primitives = state_.lateral;
  c.rotary_primitives = state_.rotary;
  return c;
}

SlideKickUpdate SlideKickLearner::update(const SlideKickFeedback& fb) {
  SlideKickUpdate up;
  up.d_lateral = similarity_d_a(fb.t_s, fb.lateral_m, demo_.t_s, demo_.lateral_m);
  up.d_angle = similarity_d_a(fb.t_s, fb.angle_rad, demo_.t_s, demo_.angle_rad);
  if (state_.trials == 0) {
    state_.first_d_lateral = std::max(up.d_lateral, 1e-9);
    state_.first_d_angle = std::max(up.d_angle, 1e-9);
  }
  up.score = up.d_lateral / state_.first_d_lateral + up.d_angle / state_.first_d_angle;
  if (state_.trials == 0) state_.first_score = up.score;
  ++state_.trials;
  if (!state_.has_best || up.score < state_.best_score) {
    state_.has_best = true;
    state_.best_score = up.score;
    state_.best_lateral = state_.lateral;
    state_.best_rotary = state_.rotary;
    state_.trials_since_best = 0;
  } else {
    ++state_.trials_since_best;
  }
  if (state_.trials > config_.fixed_trials)
    up.discount = std::clamp(up.score / state_.first_score, config_.min_discount, 1.0);
  const auto robot_lat = filter_segments(fb.t_s, fb.lateral_m, config_.lateral.filter);
  const auto robot_rot = filter_segments(fb.t_s, fb.angle_rad, config_.rotary.filter);
  control::AxisPrimitives lat =
      refine_primitives(state_.lateral, human_lateral_, robot_lat, config_.lateral, up.discount);
  control::AxisPrimitives rot =
      refine_primitives(state_.rotary, human_rotary_, robot_rot, config_.rotary, up.discount);
  if (state_.trials_since_best >= config_.patience) {
    // Refining did not help: try commands closer to the best known ones.
    lat = blend(state_.best_lateral, lat, 1 - config_.fallback_fraction);
    rot = blend(state_.best_rotary, rot, 1 - config_.fallback_fraction);
    up.fell_back = true;
  }
  state_.lateral = lat;
  state_.rotary = rot;
  return up;
}

}  // namespace foos::starkick

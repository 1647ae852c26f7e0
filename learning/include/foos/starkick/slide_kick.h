// The slide-kick by imitation (paper 000, eq. 2 and 3): a human demonstration of the rod's
// lateral position and angle, filtered into a few motor primitives (m_i, t_i) per axis, refined
// trial by trial toward the demonstration's segments, with the similarity d_a of eq. 3.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "foos/control/rod_command.h"
#include "foos/starkick/segments.h"

namespace foos::starkick {

// A rod's motion, normalised to start at zero (the paper's Fig. 4).
struct Demonstration {
  std::string description;  // what it is and where it came from
  std::string rod = "home.attack";
  std::vector<double> t_s, lateral_m, angle_rad;

  bool operator==(const Demonstration&) const = default;
};

// Shifts times and values so that the first sample is (0, 0, 0).
Demonstration normalised(Demonstration d);

// A stated motion model of a human slide-kick, synthesised (not recorded): hold the locked
// ball, slide it along the rod by slide_m with a smooth (minimum-jerk) hand motion, pause,
// then a fast forward turn (minimum-jerk) of turn_rad that strikes the ball between about
// 500 and 600 ms, with hand tremor noise. 146 samples at 5 ms, as the paper's Fig. 4.
struct HumanSlideKickModel {
  int samples = 146;
  double sample_period_s = 0.005;
  double slide_start_s = 0.08, slide_end_s = 0.40;
  double slide_m = 0.060;
  double turn_start_s = 0.47, turn_end_s = 0.62;
  double turn_rad = 6.6;  // over the top and down through the ball: a full forward swing
  double tremor_lateral_m = 0.0003, tremor_angle_rad = 0.01;  // sigma per sample
  uint64_t seed = 2007;
};
Demonstration synthesise_human_slide_kick(const HumanSlideKickModel& model = {});

// Per axis: the filter's settings and the motor's full speed (power 1).
struct AxisImitationConfig {
  SegmentFilterConfig filter;
  double motor_max_speed = 1;  // m/s or rad/s at power 1
  double w1 = 0.5;             // eq. 2's rate for m_i, per (units/s) of slope error x max speed
  double w2 = 0.5;             // eq. 2's rate for t_i
};

struct SlideKickConfig {
  AxisImitationConfig lateral{{0.0015, 0.03, 0.02, 0.3, 1}, 3.5, 0.5, 0.5};
  AxisImitationConfig rotary{{0.15, 3.0, 0.02, 0.3, 1}, 80.0, 0.5, 0.5};
  // The first fixed_trials refine at the full rates; after that each step is scaled by the
  // similarity (d_a now / d_a of the first trial, within [min_discount, 1]).
  int fixed_trials = 5;
  double min_discount = 0.2;
  // No better similarity for this many trials: the next primitives are drawn halfway back
  // toward the best known ones.
  int patience = 3;
  double fallback_fraction = 0.5;
};

// The demonstration's primitives per axis: one per significant segment, power = slope / max
// speed (clamped to [-1, 1]), a primitive of power 0 where an irrelevant stretch follows a
// significant one, end_s at the demonstration's end.
control::AxisPrimitives primitives_from_segments(const std::vector<Segment>& segments,
                                                 double motor_max_speed, double end_s);

// Eq. 3 for one axis: sum over the robot's feedback samples of |v_i - v_hi|, the
// demonstration interpolated at each sample's time (both normalised to start at zero).
double similarity_d_a(const std::vector<double>& robot_t, const std::vector<double>& robot_v,
                      const std::vector<double>& human_t, const std::vector<double>& human_v);

// Eq. 2 for one axis: each primitive i (matched to the i-th significant segment of the
// demonstration) moves by w1 (k_hi - k_i) / max_speed and w2 (s_hi - s_i), where k_i, s_i are
// the slope and start of the robot's matching segment (same sign of slope, most overlap in time;
// a segment the robot did not perform counts as k_i = 0, s_i = s_hi). `scale` multiplies both.
control::AxisPrimitives refine_primitives(const control::AxisPrimitives& current,
                                          const std::vector<Segment>& human_significant,
                                          const std::vector<Segment>& robot_significant,
                                          const AxisImitationConfig& config, double scale);

// One performed slide-kick as the robot's encoders saw it, normalised to start at zero.
struct SlideKickFeedback {
  std::vector<double> t_s, lateral_m, angle_rad;
};

struct SlideKickState {
  control::AxisPrimitives lateral, rotary;  // what the next trial performs
  control::AxisPrimitives best_lateral, best_rotary;
  bool has_best = false;
  double best_score = 0;   // lowest d_a (position / first + angle / first) so far
  double first_score = 0;  // d_a of the first trial per axis, for the discount
  double first_d_lateral = 0, first_d_angle = 0;
  int trials = 0, trials_since_best = 0;
};

struct SlideKickUpdate {
  double d_lateral = 0, d_angle = 0;  // eq. 3 of the trial just performed
  double score = 0;                   // normalised sum, 2 on the first trial
  double discount = 1;
  bool fell_back = false;
};

class SlideKickLearner {
 public:
  SlideKickLearner(const SlideKickConfig& config, const Demonstration& demo);
  SlideKickLearner(const SlideKickConfig& config, const Demonstration& demo,
                   const SlideKickState& state);

  const SlideKickState& state() const { return state_; }
  const Demonstration& demonstration() const { return demo_; }
  // The command for the next trial.
  control::RodCommand command() const;
  // Learns from the trial performed with command().
  SlideKickUpdate update(const SlideKickFeedback& feedback);
  const std::vector<Segment>& human_lateral() const { return human_lateral_; }
  const std::vector<Segment>& human_rotary() const { return human_rotary_; }

 private:
  SlideKickConfig config_;
  Demonstration demo_;
  std::vector<Segment> human_lateral_, human_rotary_;  // significant ones
  SlideKickState state_;
};

}  // namespace foos::starkick

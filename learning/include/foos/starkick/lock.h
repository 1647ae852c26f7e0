// Star-Kick's lock (paper 000, eq. 1): the figure waits at angle a_w and turns down onto the ball
// when the ball model's prediction reaches x_w; each trial's ball track around the turn is
// classified (too fast, untouched, locked with a_l and x_l) and feeds the discrete search.
#pragma once

#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace foos::starkick {

// One sample of what the robot saw around the turn: the ball model's filtered x at a capture
// time, relative to the rod's theoretical position (calibration), and the rod's encoder angle.
struct LockTrackSample {
  double t_s = 0;
  double ball_x_m = 0;  // ball x minus the rod's theoretical x
  double rod_angle_rad = 0;
};

enum class LockOutcome { TooFast, Untouched, Locked };
const char* to_string(LockOutcome o);

struct LockFeedback {
  LockOutcome outcome = LockOutcome::Untouched;
  double a_l_rad = 0;  // Locked: the stopped figure's angle (encoder)
  double x_l_m = 0;    // Locked: the ball's x from the rod's theoretical position
};

// Where the figure can touch the ball, from the rod's axis along x: the paper's lines of Fig. 2.
struct LockClassifierConfig {
  double near_line_m = -0.020;  // a ball back behind this after the turn was bounced back
  double far_line_m = 0.075;    // past this the ball is out of the figure's reach: untouched
  double bounce_m = 0.010;      // x falling this far below its peak after the turn: bounced
  // The ball counts as stopped while its x stays within rest_band_m for rest_time_s: locked.
  double rest_band_m = 0.004;
  double rest_time_s = 0.06;
};

// Classifies the track from the turn time on (samples before t_turn are ignored).
LockFeedback classify_lock_track(const std::vector<LockTrackSample>& track, double t_turn_s,
                                 const LockClassifierConfig& config = {});

// The initial guess of the paper: from the figure's length and thickness and the ball's
// diameter, the angle whose toe just clears the top of a passing ball, and the ball's centre
// one radius behind the toe there (x relative to the rod's theoretical position).
std::pair<double, double> initial_lock_guess(double axis_height_m, double foot_length_m,
                                             double foot_thickness_m, double ball_diameter_m);

struct LockLearnerConfig {
  double s_a_rad = 0.02;                      // update unit of a_w
  double s_x_m = 0.002;                       // update unit of x_w
  double a_min_rad = 0.60, a_max_rad = 1.40;  // the predefined angle limits
  double x_min_m = 0.0, x_max_m = 0.080;
  // |x_l - x_l*| at which a locked trial's f_a saturates at 0.5.
  double f_a_scale_m = 0.010;
  // An update adds round(d * f) units; stochastic rounding keeps the expected step d * f.
  bool stochastic_rounding = true;
};

// The learner's state, all of it (saved between sessions).
struct LockState {
  double a_w_rad = 0, x_w_m = 0;
  int trials = 0, locks = 0;
  bool has_best = false;
  double best_a_l_rad = 0;  // highest |a_l| so far
  double best_x_l_m = 0;    // the x_l that gave it
  // n_l per parameter set, keyed by its grid index from the initial guess.
  std::map<std::pair<int, int>, int> locks_per_set;
  double a0_rad = 0, x0_m = 0;  // the grid's origin: the initial guess
};

// What one update did, for the logs and tests.
struct LockUpdate {
  double f_a = 0, d_a = 0;  // eq. 1's feedback and discount for a_w (f_a in units of s_a)
  double f_x = 0, d_x = 0;  // and for x_w (f_x in metres)
  int angle_units = 0;      // units of s_a added
};

class LockLearner {
 public:
  LockLearner(const LockLearnerConfig& config, double a_w0_rad, double x_w0_m, uint64_t seed);
  LockLearner(const LockLearnerConfig& config, const LockState& state, uint64_t seed);

  double a_w() const { return state_.a_w_rad; }
  double x_w() const { return state_.x_w_m; }
  const LockState& state() const { return state_; }
  const LockLearnerConfig& config() const { return config_; }
  // n_l of the current parameter set.
  int locks_here() const;

  // Eq. 1 with the feedback of the trial run at the current (a_w, x_w).
  LockUpdate update(const LockFeedback& feedback);

 private:
  std::pair<int, int> set_key() const;
  int round_units(double v);

  LockLearnerConfig config_;
  LockState state_;
  std::mt19937_64 rng_;
};

}  // namespace foos::starkick

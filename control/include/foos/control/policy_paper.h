// The rule-based opponents of paper 001 (section 4.4), one rod each, driven through target
// (PID) mode: oscillating, tracking, biased random and deceptive; plus a fixed rod and a
// player made of four rod policies. Side frame throughout (players.h).
#pragma once

#include <array>
#include <memory>
#include <string>

#include "foos/control/players.h"
#include "foos/control/policy_random.h"

namespace foos::control {

// Paper 001: "moves according to a sine function with a randomly chosen frequency in [2, 8]
// ... across the entire width of the field". The paper gives no unit; read as an angular
// frequency in rad/s (periods of 0.8 to 3.1 s). Read as Hz, 8 Hz across the midfield's
// ±0.060 m would ask for 3.0 m/s and 150 m/s^2, past the drives' 100 m/s^2, and a PID behind
// 10 ms of latency could not follow it: the rod would not oscillate "across the field".
struct OscillatingParams {
  double min_frequency_radps = 2.0;
  double max_frequency_radps = 8.0;
  double amplitude = 1.0;  // fraction of the travel (the controller stops 5 mm short of it)
  double angle_rad = 0.0;  // figures upright: they block
};

// Paper 001: "tracks the lateral position of the ball ... in front of the ball with the
// closest figure at all times but is not fast enough to catch fast well placed diagonal
// passes": the target follows the ball's y, moving no faster than max_speed_mps.
struct TrackingParams {
  double max_speed_mps = 1.0;
  double angle_rad = 0.0;
};

// Paper 001: "moves to randomly sampled positions ... from a distribution built from two
// Gaussians with a uniform random mean in [-1, 1] ... and uniform random stddev. in
// [0.1, 0.4]". Equal weights; samples outside [-1, 1] are drawn again (a truncated mixture).
struct BiasedRandomParams {
  double min_mean = -1.0, max_mean = 1.0;     // fraction of the travel
  double min_stddev = 0.1, max_stddev = 0.4;  // fraction of the travel
  double reached_m = 0.003;  // a target this close to the rod counts as reached: draw the next
  double hold_s = 1.0;       // draw the next after this long even when not reached
  double angle_rad = 0.0;
};

// Paper 001: "starts out disguised as the oscillating opponent ... once a pass is made, the
// agent transitions to the tracking strategy". A pass: the ball in front of the rod coming at
// it faster than pass_speed_mps along x.
struct DeceptiveParams {
  OscillatingParams oscillating;
  TrackingParams tracking;
  double pass_speed_mps = 0.5;
  // Back to oscillating once no pass has been seen for this long (a match goes on after the
  // pass; the paper's episodes end).
  double rearm_s = 1.0;
};

// The two Gaussians of a biased random rod, in fractions of the travel.
struct GaussianMixture {
  std::array<double, 2> mean{0, 0};
  std::array<double, 2> stddev{1, 1};
  // CDF of the equal-weight mixture truncated to [-1, 1], what the targets are drawn from.
  double truncated_cdf(double x) const;
};

// A rod held at one target (figures raised out of the way, or a stationary opponent).
class FixedPolicy : public RodPolicy {
 public:
  FixedPolicy(double lateral_fraction, double angle_rad)
      : lateral_(lateral_fraction), angle_rad_(angle_rad) {}
  void reset(uint64_t) override {}
  RodCommand decide(const PlayerView&) override { return target_command(lateral_, angle_rad_); }
  double start_lateral() const override { return lateral_; }
  std::string name() const override { return "fixed"; }

 private:
  double lateral_;
  double angle_rad_;
};

class OscillatingPolicy : public RodPolicy {
 public:
  explicit OscillatingPolicy(const OscillatingParams& params = {});
  void reset(uint64_t seed) override;  // draws the frequency and the phase
  RodCommand decide(const PlayerView& view) override;
  double start_lateral() const override;
  std::string name() const override { return "oscillating"; }

  double frequency_radps() const { return omega_radps_; }
  double phase_rad() const { return phase_rad_; }
  // The target (fraction of travel) at a table time: amplitude sin(omega (t - t0) + phase),
  // t0 the time of the first view after reset().
  double target_at(double time_s) const;

 private:
  OscillatingParams params_;
  PolicyRandom random_;
  double omega_radps_ = 0;
  double phase_rad_ = 0;
  double t0_s_ = 0;
  bool started_ = false;
};

class TrackingPolicy : public RodPolicy {
 public:
  TrackingPolicy(const PlayerGeometry& geometry, Role role, const TrackingParams& params = {});
  void reset(uint64_t seed) override;  // draws the start position
  RodCommand decide(const PlayerView& view) override;
  double start_lateral() const override { return start_lateral_; }
  std::string name() const override { return "tracking"; }

  // Continues from a rod position (m) at a time: the deceptive rod hands over with it.
  void take_over(double lateral_m, double time_s);
  double target_m() const { return target_m_; }

 private:
  RodGeometry rod_;
  TrackingParams params_;
  PolicyRandom random_;
  double start_lateral_ = 0;
  double target_m_ = 0;
  double last_time_s_ = 0;
  bool started_ = false;
};

class BiasedRandomPolicy : public RodPolicy {
 public:
  BiasedRandomPolicy(const PlayerGeometry& geometry, Role role,
                     const BiasedRandomParams& params = {});
  void reset(uint64_t seed) override;  // draws the mixture and the first target
  RodCommand decide(const PlayerView& view) override;
  double start_lateral() const override { return start_lateral_; }
  std::string name() const override { return "biased_random"; }

  const GaussianMixture& mixture() const { return mixture_; }
  double target() const { return target_; }  // fraction of travel
  int targets_drawn() const { return targets_drawn_; }

 private:
  double draw_target();

  RodGeometry rod_;
  int role_;
  BiasedRandomParams params_;
  PolicyRandom random_;
  GaussianMixture mixture_;
  double start_lateral_ = 0;
  double target_ = 0;
  double drawn_at_s_ = 0;
  bool started_ = false;
  int targets_drawn_ = 0;
};

class DeceptivePolicy : public RodPolicy {
 public:
  DeceptivePolicy(const PlayerGeometry& geometry, Role role, const DeceptiveParams& params = {});
  void reset(uint64_t seed) override;
  RodCommand decide(const PlayerView& view) override;
  double start_lateral() const override { return oscillating_.start_lateral(); }
  std::string name() const override { return "deceptive"; }

  bool tracking() const { return tracking_; }
  int passes_seen() const { return passes_seen_; }

 private:
  bool pass_in_progress(const PlayerView& view) const;

  RodGeometry rod_;
  int role_;
  DeceptiveParams params_;
  OscillatingPolicy oscillating_;
  TrackingPolicy tracker_;
  bool tracking_ = false;
  double last_pass_s_ = 0;
  int passes_seen_ = 0;
};

enum class PaperPolicy { Oscillating, Tracking, BiasedRandom, Deceptive };
const char* to_string(PaperPolicy policy);
// "oscillating", "tracking", "biased_random", "deceptive"; throws std::invalid_argument.
PaperPolicy parse_paper_policy(const std::string& name);
std::unique_ptr<RodPolicy> make_paper_policy(PaperPolicy policy, const PlayerGeometry& geometry,
                                             Role role);

// A side made of four rod policies; rod i gets the seed derive_seed(seed, i).
class RodPolicyPlayer : public Player {
 public:
  RodPolicyPlayer(std::string name, std::array<std::unique_ptr<RodPolicy>, kRodsPerSide> rods);
  void reset(uint64_t seed) override;
  std::array<RodCommand, kRodsPerSide> decide(const PlayerView& view) override;
  std::string name() const override { return name_; }
  RodPolicy& rod(Role role) { return *rods_[static_cast<int>(role)]; }

 private:
  std::string name_;
  std::array<std::unique_ptr<RodPolicy>, kRodsPerSide> rods_;
};

// Paper 001's forward-pass opponent on a full table: `policy` on the `role` rod, every other
// rod raised horizontal out of the ball's way.
std::unique_ptr<RodPolicyPlayer> make_paper_opponent(PaperPolicy policy,
                                                     const PlayerGeometry& geometry,
                                                     Role role = Role::Midfield);

// The controller's default travel_margin_m: targets are kept this far inside the travel.
inline constexpr double kTravelMargin_m = 0.005;

// The lateral position (m) that puts the centre of one of the rod's figures at y_m: of the
// figures that can get there within the travel (less kTravelMargin_m), the one needing the
// shortest move from from_lateral_m; if none can, the position that gets a figure closest.
// Side frame.
double lateral_to_cover(const RodGeometry& rod, double y_m, double from_lateral_m);

}  // namespace foos::control

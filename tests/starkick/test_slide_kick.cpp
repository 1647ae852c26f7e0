// Paper 000's slide-kick by imitation: the segment filter, eq. 2's refinement on a
// deterministic plant, eq. 3's similarity, and the synthesised demonstration.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "foos/starkick/slide_kick.h"

namespace foos::starkick {
namespace {

TEST(SegmentFilter, RecoversAPiecewiseLinearSignalUnderNoise) {
  // Still until 0.1 s, +0.2 m/s until 0.3 s, still until 0.5 s, -0.5 m/s until 0.6 s, still;
  // 0.3 mm Gaussian noise, 5 ms samples.
  std::mt19937_64 rng(4);
  std::normal_distribution<double> noise(0.0, 0.0003);
  std::vector<double> t, v;
  for (double s = 0; s <= 0.8 + 1e-9; s += 0.005) {
    double y = 0;
    if (s > 0.1) y += 0.2 * (std::min(s, 0.3) - 0.1);
    if (s > 0.5) y -= 0.5 * (std::min(s, 0.6) - 0.5);
    t.push_back(s);
    v.push_back(y + noise(rng));
  }
  SegmentFilterConfig c{0.0015, 0.03, 0.02, 0.3, 1};
  const auto sig = significant_segments(filter_segments(t, v, c));
  ASSERT_EQ(sig.size(), 2u);
  EXPECT_NEAR(sig[0].slope, 0.2, 0.02);  // 10%
  EXPECT_NEAR(sig[0].start_s, 0.10, 0.015);
  EXPECT_NEAR(sig[1].slope, -0.5, 0.05);
  EXPECT_NEAR(sig[1].start_s, 0.50, 0.015);
}

TEST(SegmentFilter, RefusesUnorderedTimes) {
  EXPECT_THROW(filter_segments({0.0, 0.0}, {1.0, 2.0}, {}), std::invalid_argument);
  EXPECT_THROW(filter_segments({0.0}, {1.0}, {}), std::invalid_argument);
}

TEST(SimilarityEq3, SumsAbsoluteDifferencesAgainstTheInterpolatedDemonstration) {
  const std::vector<double> ht{0.0, 0.1, 0.2}, hv{0.0, 1.0, 1.0};
  // At 0.05 the human is at 0.5 (interpolated); the robot is 0.1 off there, 0.2 at 0.2 s.
  EXPECT_NEAR(similarity_d_a({0.0, 0.05, 0.2}, {0.0, 0.6, 0.8}, ht, hv), 0.3, 1e-12);
  EXPECT_NEAR(similarity_d_a({0.0, 0.1}, {0.0, 1.0}, ht, hv), 0.0, 1e-12);
}

TEST(PrimitivesFromSegments, SlopeOverMaxSpeedAtTheSegmentStartThenAStop) {
  std::vector<Segment> s{
      {0.0, 0.1, 0, 0, false}, {0.1, 0.3, 0, 0.35, true}, {0.3, 0.7, 0.07, 0, false}};
  const control::AxisPrimitives p = primitives_from_segments(s, 3.5, 0.7);
  ASSERT_EQ(p.steps.size(), 2u);
  EXPECT_DOUBLE_EQ(p.steps[0].start_s, 0.1);
  EXPECT_DOUBLE_EQ(p.steps[0].u, 0.1);
  EXPECT_DOUBLE_EQ(p.steps[1].start_s, 0.3);
  EXPECT_DOUBLE_EQ(p.steps[1].u, 0.0);
  EXPECT_DOUBLE_EQ(p.end_s, 0.7);
  EXPECT_TRUE(control::validate_command([&] {
                control::RodCommand c;
                c.mode = control::Mode::Primitives;
                c.lateral_primitives = p;
                return c;
              }())
                  .ok);
}

// A deterministic drive: 15 ms dead time, then the speed follows u * max_speed at 2 m/s^2 x
// max_speed at most (a slow drive, so that the first guess is clearly off).
std::vector<double> plant(const control::AxisPrimitives& p, double max_speed,
                          const std::vector<double>& sample_t) {
  std::vector<double> out;
  double x = 0, v = 0, t = 0;
  const double dt = 0.001, dead = 0.015, accel = 20 * max_speed;
  size_t k = 0;
  while (k < sample_t.size()) {
    if (t + 1e-9 >= sample_t[k]) out.push_back(x), ++k;
    double u = 0;
    const double tc = t - dead;
    for (const auto& s : p.steps)
      if (s.start_s <= tc + 1e-9) u = s.u;
    if (tc >= p.end_s) u = 0;
    v += std::clamp(u * max_speed - v, -accel * dt, accel * dt);
    x += v * dt;
    t += dt;
  }
  return out;
}

TEST(RefinementEq2, MovesThePrimitivesTowardTheDemonstration) {
  Demonstration demo;
  for (double t = 0; t <= 0.6 + 1e-9; t += 0.005) {
    demo.t_s.push_back(t);
    demo.lateral_m.push_back(t < 0.1 ? 0 : 0.25 * (std::min(t, 0.35) - 0.1));
    demo.angle_rad.push_back(t < 0.4 ? 0 : 30 * (std::min(t, 0.5) - 0.4));
  }
  SlideKickConfig c;
  c.fixed_trials = 100;  // pure eq. 2
  SlideKickLearner learner(c, demo);
  std::vector<double> t;
  for (double s = 0; s <= 0.6 + 1e-9; s += 0.01) t.push_back(s);
  std::vector<double> d_lat, d_ang;
  for (int trial = 0; trial < 12; ++trial) {
    const control::RodCommand cmd = learner.command();
    SlideKickFeedback fb{t, plant(cmd.lateral_primitives, 3.5, t),
                         plant(cmd.rotary_primitives, 80, t)};
    const SlideKickUpdate up = learner.update(fb);
    d_lat.push_back(up.d_lateral);
    d_ang.push_back(up.d_angle);
  }
  // The dead time and slow acceleration leave the first trial well off; eq. 2 starts the
  // primitives earlier and faster until the slopes and starts match.
  EXPECT_LT(d_lat.back(), 0.5 * d_lat.front());
  EXPECT_LT(d_ang.back(), 0.5 * d_ang.front());
  EXPECT_LT(learner.state().lateral.steps[0].start_s, 0.1);  // earlier than the human's start
}

TEST(SynthesisedDemonstration, StartsAtZeroSlidesThenKicksBetween500And600ms) {
  const Demonstration d = synthesise_human_slide_kick();
  ASSERT_EQ(d.t_s.size(), 146u);
  EXPECT_EQ(d.t_s[0], 0);
  EXPECT_EQ(d.lateral_m[0], 0);
  EXPECT_EQ(d.angle_rad[0], 0);
  EXPECT_NE(d.description.find("SYNTHESISED"), std::string::npos);
  size_t fastest = 1;
  for (size_t i = 1; i < d.t_s.size(); ++i)
    if (d.angle_rad[i] - d.angle_rad[i - 1] > d.angle_rad[fastest] - d.angle_rad[fastest - 1])
      fastest = i;
  EXPECT_GT(d.t_s[fastest], 0.50);
  EXPECT_LT(d.t_s[fastest], 0.60);
  EXPECT_NEAR(d.lateral_m.back(), 0.060, 0.002);
  // The filter keeps few primitives: a handful per axis, as the paper's 3 + 2.
  SlideKickLearner l(SlideKickConfig{}, d);
  EXPECT_LE(l.state().lateral.steps.size(), 5u);
  EXPECT_LE(l.state().rotary.steps.size(), 5u);
  EXPECT_GE(l.state().lateral.steps.size(), 2u);
}

}  // namespace
}  // namespace foos::starkick

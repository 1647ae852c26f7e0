// Shots for the vision tests and benchmark: the simulated table plays a ball from a start
// point at a speed and direction, its rods lifted (horizontal, so the ball rolls under every
// figure and only the walls turn it), and the simulated camera films it. Each frame comes with
// the ball's true position at its capture time.
#pragma once

#include <cmath>
#include <functional>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "foos/sim2d/step.h"
#include "foos/sim2d/table_model.h"
#include "foos/vision/detector.h"
#include "foos/vision/sim_camera.h"

namespace foos::vision::testing {

// The detector a camera's frames want: brightness for the grey camera, colour for the BGR one.
inline DetectorConfig detector_for(const SimCameraConfig& c) {
  return c.colour == SimCameraConfig::ColourMode::Grey ? DetectorConfig::brightness_defaults()
                                                       : DetectorConfig::colour_defaults();
}

struct Shot {
  double x_m, y_m, speed_mps, heading_rad;
};

// Shots from random points of the field at speeds in [min, max] m/s, any heading.
inline std::vector<Shot> random_shots(int n, double min_speed, double max_speed, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> x(-0.45, 0.45), y(-0.25, 0.25), v(min_speed, max_speed),
      a(-M_PI, M_PI);
  std::vector<Shot> shots;
  for (int i = 0; i < n; ++i) shots.push_back({x(rng), y(rng), v(rng), a(rng)});
  return shots;
}

struct Frame {
  double time_s;
  double x_m, y_m, vx_mps, vy_mps;  // truth at the end of the exposure
  bool visible;                     // SimCamera::truth
  bool in_play;
};

// Plays `shot` for `seconds` and calls `on_frame(frame, image)` for each camera frame.
// `lift`: rods horizontal (the ball passes under everything); else they hang down.
inline void film_shot(const sim2d::TableModel& model, SimCamera& camera, const Shot& shot,
                      double seconds,
                      const std::function<void(const Frame&, const cv::Mat&)>& on_frame,
                      bool lift = true) {
  sim2d::TableState state = sim2d::initial_state(model);
  if (lift)
    for (int r = 0; r < sim2d::kRods; ++r) sim2d::place_rod(model, state, r, 0.0, M_PI / 2);
  sim2d::place_ball(state, shot.x_m, shot.y_m, shot.speed_mps * std::cos(shot.heading_rad),
                    shot.speed_mps * std::sin(shot.heading_rad));
  const sim2d::MotorCommands hold = sim2d::hold_all();
  const double period = 1.0 / camera.config().fps;
  double next = period;
  cv::Mat image;
  while (state.time_s < seconds && state.ball.in_play) {
    sim2d::step(model, state, hold);
    if (state.time_s + 1e-9 < next) continue;
    next += period;
    camera.render(state, image);
    const SimCamera::Truth t = camera.truth(state);
    on_frame({state.time_s, state.ball.x_m, state.ball.y_m, state.ball.vx_mps, state.ball.vy_mps,
              t.visible, state.ball.in_play},
             image);
  }
}

}  // namespace foos::vision::testing

// Which balls a figure held still can catch: a ball rolls straight at the home attack's middle
// figure (the forward pass's receiver) at a given speed, the rod held at a given angle; a catch
// is the ball staying within the rod's reach (TableModel::reach_x_m + 1 cm, as the forward-pass
// task counts it) for the hold time. Prints, per angle and arrival speed, the fraction of five
// lateral offsets (-8..8 mm from the figure's centre) caught, and how many of them were pinned.
// usage: catch_map [--hold S] [--config TABLE.yaml]
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "foos/sim2d/frames.h"
#include "foos/sim2d/step.h"
#include "foos/sim2d/table_config.h"
#include "foos/sim2d/table_model.h"
#include "foos/sim2d/table_state.h"

using namespace foos::sim2d;

namespace {

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "catch_map: %s\nusage: catch_map [--hold S] [--give U] [--config TABLE.yaml]\n",
               why);
  std::exit(2);
}

struct Outcome {
  bool held = false, pinned = false;
};

// give_u != 0: the rod turns at that power from when the ball is within give_from_m of the rod
// (a cushion: the foot moves along with the ball), until the ball is pinned.
Outcome roll_at(const TableModel& model, int rod, double angle, double speed, double dy,
                double hold_s, double give_u = 0, double give_from_m = 0) {
  TableState s = initial_state(model);
  for (int r = 0; r < kRods; ++r)
    if (r != rod) place_rod(model, s, r, 0.0, M_PI / 2);  // out of the way
  place_rod(model, s, rod, 0.0, angle);
  const double rx = model.rods[rod].x_m, reach = model.reach_x_m + 0.01;
  const double y = figure_y(model, s, model.rods[rod].first_figure + 1) + dy;
  place_ball(s, rx - (give_u != 0 ? 0.35 : 0.15), y, speed, 0.0);  // the cushion's D up to 0.3 m
  const MotorCommands hold = hold_all();
  MotorCommands give = hold;
  give[rod].rotary = AxisCommand::power(give_u);
  Outcome o;
  double since = -1;
  const int steps = static_cast<int>(std::ceil((0.5 + hold_s) / model.config.physics.step_s));
  for (int i = 0; i < steps; ++i) {
    const bool giving = give_u != 0 && s.ball.pinned_by < 0 && s.ball.x_m > rx - give_from_m;
    step(model, s, giving ? give : hold);
    if (s.ball.pinned_by >= 0) o.pinned = true;
    const bool at = s.ball.in_play && std::abs(s.ball.x_m - rx) <= reach;
    if (at && since < 0) since = s.time_s;
    if (!at && since >= 0) break;
    if (at && s.time_s - since >= hold_s - 1e-9) {
      o.held = true;
      break;
    }
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  double hold_s = 2.0, give_u = 0;
  std::string config;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--hold" && i + 1 < argc) {
      hold_s = std::atof(argv[++i]);
      if (!(hold_s > 0)) usage("--hold must be > 0");
    } else if (a == "--give" && i + 1 < argc) {
      give_u = std::atof(argv[++i]);
      if (!(std::abs(give_u) <= 1) || give_u == 0) usage("--give must be in [-1, 1], not 0");
    } else if (a == "--config" && i + 1 < argc) {
      config = argv[++i];
    } else {
      usage(("unknown argument " + a).c_str());
    }
  }
  TableModel model;
  try {
    model = build_model(config.empty() ? TableConfig::defaults() : load_table_config(config));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "catch_map: %s\n", e.what());
    return 2;
  }
  const int rod = rod_of(0, Role::Attack);
  const std::vector<double> speeds = {0.3, 0.6, 0.9, 1.2, 1.6, 2.0, 3.0, 4.0};
  const double offsets[] = {-0.008, -0.004, 0.0, 0.004, 0.008};
  const std::vector<double> starts = {-1.0, -0.8, -0.6, -0.4, -0.2, 0.0, 0.2, 0.4};
  if (give_u != 0) {
    // The cushion, as a policy deciding every decision_s can time it: the turn starts at the
    // first decision after the ball is within D of the rod, so D falls anywhere in a window of
    // the ball's travel in one decision (v * decision_s). Per start angle and ball speed: the
    // fraction of the 5 offsets x trigger distances (every 2 mm) in the best such window that
    // is caught, and the window's nearest D.
    const double decision_s = 0.02;
    const std::vector<double> cushion_speeds = {1.2, 2.0, 2.4, 3.0, 3.4, 4.0, 4.7};
    std::printf("caught of 5 balls held %.2f s by a figure turning at power %.2f from the first "
                "%.0f ms decision after the ball is D m from its rod, over the best window of D "
                "(one decision's travel); rows: start angle (rad), columns: ball speed (m/s)\n",
                hold_s, give_u, decision_s * 1e3);
    std::printf("%7s", "angle");
    for (double v : cushion_speeds) std::printf(" %13.1f", v);
    std::printf("\n");
    const double dd = 0.002;
    const int nd = 150;  // D up to 0.3 m
    for (double angle : starts) {
      std::printf("%7.2f", angle);
      for (double v : cushion_speeds) {
        std::vector<int> held(nd, 0);
        for (int k = 0; k < nd; ++k)
          for (double dy : offsets)
            held[k] += roll_at(model, rod, angle, v, dy, hold_s, give_u, dd * (k + 1)).held;
        const int w = std::max(1, static_cast<int>(std::lround(v * decision_s / dd)));
        int best = -1, at = 0;
        for (int k = 0; k + w <= nd; ++k) {
          int sum = 0;
          for (int j = k; j < k + w; ++j) sum += held[j];
          if (sum > best) best = sum, at = k;
        }
        std::printf("   %4.2f D %.3f", best / (5.0 * w), dd * (at + 1));
      }
      std::printf("\n");
    }
    return 0;
  }
  std::printf("caught (pinned) of 5 balls held %.2f s; capture speed %.2f m/s; rows: rod angle "
              "(rad, + = toe toward the opponent's goal), columns: ball speed (m/s)\n",
              hold_s, model.config.pin.capture_speed_mps);
  std::printf("%7s", "angle");
  for (double v : speeds) std::printf(" %7.1f", v);
  std::printf("\n");
  for (int a = -5; a <= 5; ++a) {
    const double angle = 0.2 * a;
    std::printf("%7.2f", angle);
    for (double v : speeds) {
      int held = 0, pinned = 0;
      for (double dy : offsets) {
        const Outcome o = roll_at(model, rod, angle, v, dy, hold_s);
        held += o.held;
        pinned += o.held && o.pinned;
      }
      std::printf("   %d (%d)", held, pinned);
    }
    std::printf("\n");
  }
  return 0;
}

// Physics steps per second of sim2d, printed as a table: one full table on one core (a busy
// game, and the worst case where Box2D runs every step), a batch of 64 tables on every core,
// the bytes a table takes, and a bare Box2D world with one ball as the baseline.
// usage: bench_sim2d [seconds per case (default 2)]
#include <box2d/box2d.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "foos/sim2d/batch.h"
#include "foos/sim2d/step.h"

using namespace foos::sim2d;
using Clock = std::chrono::steady_clock;

namespace {

struct Policy {  // seeded random powers, a decision every 20 ms, as an agent would
  uint64_t rng;
  double next() {
    rng = rng * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(rng >> 11) * 0x1.0p-52 - 1.0;
  }
  void decide(const TableState& s, MotorCommands& c) {
    if (s.step_count % 20 != 0) return;
    for (auto& r : c) r = {AxisCommand::power(next()), AxisCommand::power(next())};
  }
  void reserve(TableState& s) {
    if (!s.ball.in_play) place_ball(s, 0.0, 0.1 * next(), 3.0 * next(), 2.0 * next());
  }
};

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Row {
  std::string name;
  double steps_per_s;
  std::string note;
};

Row busy_game(double seconds) {
  const TableModel m = build_model(TableConfig::defaults());
  TableState s = initial_state(m);
  place_ball(s, 0.0, 0.05, 2.5, 1.3);
  MotorCommands c = hold_all();
  Policy p{42};
  uint64_t steps = 0;
  const auto t0 = Clock::now();
  while (seconds_since(t0) < seconds) {
    for (int i = 0; i < 1000; ++i) {
      p.decide(s, c);
      step(m, s, c);
      p.reserve(s);
    }
    steps += 1000;
  }
  const double rate = steps / seconds_since(t0);
  char note[96];
  std::snprintf(note, sizeof note, "%.0f%% of steps in Box2D, %d goals",
                100.0 * s.contact_steps / steps, s.score[0] + s.score[1]);
  return {"full table, busy game, 1 core", rate, note};
}

Row box2d_every_step(double seconds) {
  const TableModel m = build_model(TableConfig::defaults());
  TableState s = initial_state(m);
  // At rest against the side wall: within reach of a wall on every step.
  place_ball(s, 0.0, m.half_width_m - m.ball_radius_m);
  const MotorCommands c = hold_all();
  uint64_t steps = 0;
  const auto t0 = Clock::now();
  while (seconds_since(t0) < seconds) {
    for (int i = 0; i < 1000; ++i) step(m, s, c);
    steps += 1000;
  }
  char note[64];
  std::snprintf(note, sizeof note, "%.0f%% of steps in Box2D", 100.0 * s.contact_steps / steps);
  return {"full table, Box2D every step, 1 core", steps / seconds_since(t0), note};
}

Row batch64(double seconds, size_t* bytes) {
  TableBatch batch(TableConfig::defaults(), 64, 1);
  std::vector<Policy> policies;
  for (int i = 0; i < batch.size(); ++i) {
    policies.push_back({static_cast<uint64_t>(i + 1)});
    place_ball(batch.state(i), 0.0, 0.0, 2.0, 1.0);
  }
  uint64_t steps = 0;
  const auto t0 = Clock::now();
  while (seconds_since(t0) < seconds) {
    // 20 physics steps per decision, as training does.
    batch.for_each([&](int i) {
      policies[i].reserve(batch.state(i));
      policies[i].decide(batch.state(i), batch.commands(i));
    });
    batch.step(20);
    steps += 20 * batch.size();
  }
  *bytes = batch.bytes_per_table();
  char note[64];
  std::snprintf(note, sizeof note, "%d threads", batch.threads());
  return {"batch of 64 tables, all cores", steps / seconds_since(t0), note};
}

Row bare_box2d(double seconds) {
  b2World world(b2Vec2(0, 0));
  b2BodyDef bd;
  bd.type = b2_dynamicBody;
  bd.bullet = true;
  b2Body* ball = world.CreateBody(&bd);
  b2CircleShape circle;
  circle.m_radius = 1.75f;
  ball->CreateFixture(&circle, 1.0f);
  ball->SetLinearVelocity(b2Vec2(100, 50));
  uint64_t steps = 0;
  const auto t0 = Clock::now();
  while (seconds_since(t0) < seconds) {
    for (int i = 0; i < 1000; ++i) world.Step(0.001f, 8, 3);
    steps += 1000;
  }
  return {"baseline: bare Box2D world, one ball", steps / seconds_since(t0), ""};
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 2.0;
  if (!(seconds > 0)) {
    std::fprintf(stderr, "usage: bench_sim2d [seconds per case > 0]\n");
    return 2;
  }
  size_t bytes = 0;
  const Row baseline = bare_box2d(seconds);
  const Row rows[] = {busy_game(seconds), box2d_every_step(seconds), batch64(seconds, &bytes)};
  std::printf("%-40s %14s %12s  %s\n", "case", "steps/s", "x baseline", "");
  std::printf("%-40s %14.0f %12s  %s\n", baseline.name.c_str(), baseline.steps_per_s, "1.00", "");
  for (const Row& r : rows)
    std::printf("%-40s %14.0f %12.2f  %s\n", r.name.c_str(), r.steps_per_s,
                r.steps_per_s / baseline.steps_per_s, r.note.c_str());
  std::printf("%-40s %14zu\n", "bytes per table (model + state + io)", bytes);
  std::printf("%-40s %14zu\n", "sizeof(TableState)", sizeof(TableState));
  std::printf("cores: %u\n", std::thread::hardware_concurrency());
  return 0;
}

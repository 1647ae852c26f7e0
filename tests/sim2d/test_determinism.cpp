// The same config, seed and commands give the same states bit for bit: across runs, across a
// copy of a state, across tables sharing one thread's Box2D scratch world, and in a batch.
#include <gtest/gtest.h>

#include <array>
#include <cstring>

#include "foos/sim2d/batch.h"
#include "foos/sim2d/step.h"

namespace foos::sim2d {
namespace {

uint64_t fnv(uint64_t h, const void* data, size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

// Hash of everything physical in a state (fields, not padding).
uint64_t state_hash(const TableState& s) {
  uint64_t h = 14695981039346656037ull;
  const BallState& b = s.ball;
  for (double v : {s.time_s, b.x_m, b.y_m, b.vx_mps, b.vy_mps, b.pin_dy_m})
    h = fnv(h, &v, sizeof v);
  h = fnv(h, &b.pinned_by, sizeof b.pinned_by);
  for (const RodState& r : s.rods)
    for (const AxisState* a : {&r.lateral, &r.rotary})
      for (double v : {a->position, a->velocity, a->drive}) h = fnv(h, &v, sizeof v);
  h = fnv(h, s.score.data(), sizeof s.score);
  h = fnv(h, &s.touching_mask, sizeof s.touching_mask);
  return h;
}

// A busy, reproducible game: every rod driven by a seeded pseudo-random policy, the ball
// re-served after goals, figures with random mechanical errors.
struct Game {
  TableModel model;
  TableState state;
  uint64_t rng;
  explicit Game(uint64_t seed)
      : model(build_model(config(), seed)),
        state(initial_state(model)),
        rng(seed * 2654435761u + 1) {
    place_ball(state, 0.0, 0.05, 2.5, 1.3);
  }
  static TableConfig config() {
    TableConfig c = TableConfig::defaults();
    c.random_errors = {0.05, 0.002, 0.002};
    return c;
  }
  double next() {  // uniform in [-1, 1]
    rng = rng * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(rng >> 11) * 0x1.0p-52 - 1.0;
  }
  MotorCommands commands;
  std::vector<Event> events;
  std::array<int, 6> event_counts{};
  void play(int steps) {
    for (int i = 0; i < steps; ++i) {
      if (state.step_count % 20 == 0)  // a decision every 20 ms
        for (auto& c : commands) c = {AxisCommand::power(next()), AxisCommand::power(next())};
      events.clear();
      step(model, state, commands, &events);
      for (const Event& e : events) ++event_counts[static_cast<int>(e.type)];
      if (!state.ball.in_play) place_ball(state, 0.0, 0.1 * next(), 3.0 * next(), 2.0 * next());
    }
  }
};

TEST(Determinism, GoldenHashOfABusyGame) {
  Game g(7);
  g.play(20000);
  // The game exercises contacts, pins and goals, so the hash covers them.
  EXPECT_GT(g.event_counts[static_cast<int>(EventType::Touch)], 20);
  EXPECT_GT(g.event_counts[static_cast<int>(EventType::Goal)], 0);
  EXPECT_GT(g.event_counts[static_cast<int>(EventType::Bumper)], 10);
  // If you change the physics on purpose, update this hash and say why in the commit.
  EXPECT_EQ(state_hash(g.state), 0xe6e0ae52ca2ebf97ull) << std::hex << state_hash(g.state);
}

TEST(Determinism, TwoRunsGiveTheSameBits) {
  Game a(3), b(3);
  a.play(5000);
  b.play(5000);
  EXPECT_EQ(state_hash(a.state), state_hash(b.state));
}

TEST(Determinism, ACopiedStateContinuesExactlyAsTheOriginal) {
  Game a(11);
  a.play(3000);
  Game b = a;  // model, state and policy generator
  a.play(4000);
  b.play(4000);
  EXPECT_EQ(state_hash(a.state), state_hash(b.state));
}

// A simulator's state file: the text of a state reads back to the same bits, and the table
// stepped on from it goes on exactly as the original (pins, contacts, latency queue and all).
TEST(Determinism, AStateReadBackFromItsTextContinuesExactlyAsTheOriginal) {
  Game a(13);
  a.play(3000);
  const std::string text = encode(a.state);
  Game b = a;
  b.state = decode_table_state(text);
  EXPECT_EQ(encode(b.state), text);
  EXPECT_EQ(std::memcmp(&b.state.pending, &a.state.pending, sizeof a.state.pending), 0);
  a.play(4000);
  b.play(4000);
  EXPECT_EQ(state_hash(a.state), state_hash(b.state));
  EXPECT_EQ(encode(a.state), encode(b.state));
  EXPECT_GT(a.event_counts[static_cast<int>(EventType::Goal)], 0);
}

// A state file that is cut, padded, damaged or foreign is refused naming the field.
TEST(Determinism, AStateTextThatIsNotWholeIsRefusedNamingTheField) {
  Game a(2);
  a.play(500);
  const std::string text = encode(a.state);
  auto refusal = [](const std::string& t) -> std::string {
    try {
      decode_table_state(t);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(refusal(text.substr(0, text.find('\n', text.size() / 2) + 1)).find("missing"),
            std::string::npos);
  EXPECT_NE(refusal(text.substr(0, text.size() / 2)), "");  // cut inside a line
  EXPECT_NE(refusal(text + "spin 3\n").find("spin: unknown key"), std::string::npos);
  EXPECT_NE(refusal(text + "score0 1\n").find("score0: given twice"), std::string::npos);
  std::string bad = text;
  bad.replace(bad.find("ball.x_m ") + 9, 1, "x");
  EXPECT_NE(refusal(bad).find("ball.x_m: cannot read"), std::string::npos);
  std::string cut_queue = text;
  const size_t q = cut_queue.find("pending3 ");
  cut_queue.erase(cut_queue.find(',', q), 2);  // one latency slot fewer
  EXPECT_NE(refusal(cut_queue).find("pending3: cannot read"), std::string::npos);
  EXPECT_EQ(refusal(text), "");
}

TEST(Determinism, TablesSharingAThreadDoNotLeakIntoEachOther) {
  Game alone(5);
  alone.play(6000);
  Game x(5), y(6);
  for (int i = 0; i < 60; ++i) {  // interleave two tables on this thread's Box2D world
    x.play(100);
    y.play(100);
  }
  EXPECT_EQ(state_hash(alone.state), state_hash(x.state));
}

TEST(Determinism, BatchEqualsTablesSteppedOneByOne) {
  TableBatch batch(Game::config(), 6, 100, 2);
  std::vector<TableState> solo;
  for (int i = 0; i < batch.size(); ++i) {
    place_ball(batch.state(i), 0.0, 0.0, 1.0 + i, 0.5);
    for (auto& c : batch.commands(i))
      c = {AxisCommand::power(0.3 - 0.1 * i), AxisCommand::power(0.5)};
    solo.push_back(batch.state(i));
  }
  batch.step(2000);
  for (int i = 0; i < batch.size(); ++i) {
    TableModel m = build_model(Game::config(), 100 + i);  // seed + table index
    for (int k = 0; k < 2000; ++k) step(m, solo[i], batch.commands(i));
    EXPECT_EQ(state_hash(solo[i]), state_hash(batch.state(i))) << "table " << i;
  }
  EXPECT_GT(batch.bytes_per_table(), sizeof(TableState));
}

TEST(Determinism, SeedsDrawDifferentMechanicalErrors) {
  TableModel a = build_model(Game::config(), 1), b = build_model(Game::config(), 2);
  EXPECT_NE(a.figures[0].angle_offset_rad, b.figures[0].angle_offset_rad);
  for (const FigureModel& f : a.figures) EXPECT_LE(std::abs(f.angle_offset_rad), 0.05);
  EXPECT_EQ(build_model(Game::config(), 1).figures[3].x_offset_m, a.figures[3].x_offset_m);
}

}  // namespace
}  // namespace foos::sim2d

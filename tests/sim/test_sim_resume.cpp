// A simulator that survives its own restart: its state file (sim/state_file.h) round-trips and
// refuses damage, a table resumed from it goes on bit for bit as the one that saved it under the
// next epoch, answers of another epoch are stale (not obeyed), a tick ahead of the table is
// refused, and saves fall due after every goal and every so much table time.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "foos/sim/sim_loop.h"
#include "foos/sim/state_file.h"

namespace foos::sim {
namespace {

using lockstep::Action;
using lockstep::Kind;
using lockstep::Role;

sim2d::TableModel model_of(uint64_t seed) {
  sim2d::TableConfig c = sim2d::TableConfig::defaults();
  c.random_errors = {0.05, 0.002, 0.002};
  return sim2d::build_model(c, seed);
}

// Both sides driven with the same pseudo-random powers each tick, the ball re-served.
void play(SimTable& t, int ticks, uint64_t& rng) {
  for (int k = 0; k < ticks; ++k) {
    t.begin_tick();
    for (int side = 0; side < 2; ++side) {
      control::SideMotors m;
      for (auto& r : m) {
        rng = rng * 6364136223846793005ull + 1442695040888963407ull;
        const float u = static_cast<float>(static_cast<double>(rng >> 11) * 0x1.0p-52 - 1.0);
        r = {sim2d::AxisCommand::power(u), sim2d::AxisCommand::power(-u)};
      }
      t.on_motor(side, m, t.tick(), t.epoch());
    }
    t.end_tick();
    if (!t.state().ball.in_play) {
      ControlMessage serve;
      serve.agent_id = "ref";
      serve.kind = static_cast<uint8_t>(Kind::Ack);
      serve.role = static_cast<uint8_t>(Role::Referee);
      serve.tick = t.tick();
      serve.epoch = t.epoch();
      serve.action = static_cast<uint8_t>(Action::PlaceBall);
      serve.x_m = 0.0, serve.y_m = 0.05, serve.vx_mps = (k % 2 ? 2.0 : -2.0), serve.vy_mps = 1.0;
      t.on_control(serve);
    }
  }
}

std::string temp_path(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "foos-resume-" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

TEST(SimResume, AResumedTableGoesOnBitForBitUnderTheNextEpoch) {
  const sim2d::TableModel model = model_of(5);
  SimTable a(model, {}), b(model, {});
  uint64_t rng_a = 1;
  play(a, 3000, rng_a);  // 30 s of table time, with goals
  ASSERT_GT(a.state().score[0] + a.state().score[1], 0);
  const std::string path = temp_path("sim.state");
  save_state_file(path, a.saved());
  const std::optional<SimTable::Saved> saved = load_state_file(path);
  ASSERT_TRUE(saved);
  b.resume(*saved);
  EXPECT_EQ(b.epoch(), a.epoch() + 1);
  EXPECT_EQ(b.tick(), a.tick());
  EXPECT_EQ(sim2d::encode(b.state()), sim2d::encode(a.state()));
  // Both driven alike from here (b's answers carry its epoch): the same table, bit for bit.
  uint64_t rng_b = rng_a;
  play(a, 2000, rng_a);
  play(b, 2000, rng_b);
  EXPECT_EQ(sim2d::encode(b.state()), sim2d::encode(a.state()));
  EXPECT_FALSE(load_state_file(temp_path("none.state")));
}

TEST(SimResume, AStateFileThatIsDamagedCutOrForeignIsRefusedNamingIt) {
  const sim2d::TableModel model = model_of(5);
  SimTable a(model, {});
  uint64_t rng = 3;
  play(a, 200, rng);
  const std::string text = encode(a.saved());
  auto refusal = [](const std::string& t) -> std::string {
    try {
      decode_saved(t, "sim.state");
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(refusal(text), "");
  EXPECT_NE(refusal(text.substr(0, text.size() - 30)).find("sim.state: no check sum"),
            std::string::npos);
  std::string flipped = text;
  flipped[flipped.find("ball.x_m ") + 10] ^= 1;
  EXPECT_NE(refusal(flipped).find("check sum mismatch"), std::string::npos);
  // Another seed's table (other mechanical errors) does not take it.
  SimTable other(model_of(6), {});
  EXPECT_THROW(other.resume(a.saved()), std::invalid_argument);
}

TEST(SimResume, AnswersOfAnotherEpochAreStaleAndATickAheadIsRefused) {
  const sim2d::TableModel model = model_of(0);
  SimTable t(model, {});
  std::vector<std::string> drops;
  t.on_drop = [&](const char* kind, const std::string&) { drops.emplace_back(kind); };
  uint64_t rng = 1;
  play(t, 10, rng);
  SimTable r(model, {});
  r.on_drop = t.on_drop;
  r.resume(t.saved());  // epoch 1 at tick 10
  ControlMessage ref;
  ref.agent_id = "ref";
  ref.role = static_cast<uint8_t>(Role::Referee);
  r.on_control(ref);  // registered
  r.begin_tick();
  EXPECT_FALSE(r.answered());
  ControlMessage old_ack = ref;
  old_ack.kind = static_cast<uint8_t>(Kind::Ack);
  old_ack.tick = 10;
  old_ack.epoch = 0;  // the killed simulator's run
  old_ack.action = static_cast<uint8_t>(Action::RemoveBall);
  r.on_control(old_ack);
  EXPECT_FALSE(r.answered());  // not counted...
  ASSERT_EQ(drops.size(), 1u);
  EXPECT_EQ(drops[0], "stale");
  control::SideMotors spin;
  spin.fill({sim2d::AxisCommand::power(1), sim2d::AxisCommand::power(1)});
  r.on_motor(0, spin, 10, 0);  // ...nor are the old run's motor commands obeyed
  r.on_motor(0, spin, 11, 1);  // nor a tick the table has not reached
  EXPECT_EQ(drops.size(), 3u);
  EXPECT_EQ(drops[2], "ahead of the table");
  EXPECT_TRUE(r.motors().commands()[0].lateral.hold);
  old_ack.epoch = 1;
  r.on_control(old_ack);
  EXPECT_TRUE(r.answered());
}

TEST(SimResume, ASaveFallsDueAfterAGoalAndEverySoMuchTableTime) {
  const sim2d::TableModel model = model_of(0);
  SimTable t(model, {});
  SimLoopConfig c;
  c.save_every_s = 0.5;
  SimLoop loop(t, c, nullptr, nullptr);
  std::vector<SimTable::Saved> saves;
  loop.on_save = [&](const SimTable::Saved& s) { saves.push_back(s); };
  loop.start();
  loop.advance(1000);            // no agents: 1,000 ticks of 10 ms
  ASSERT_EQ(saves.size(), 20u);  // every 0.5 s of the 10 s, the first at 0.5 s
  EXPECT_NEAR(saves[0].state.time_s, 0.5, 1e-9);
  EXPECT_EQ(saves[0].tick, 50u);
  // A ball shot into the away goal: the save follows the tick of the goal at once.
  ControlMessage shot;
  shot.agent_id = "ref";
  shot.kind = static_cast<uint8_t>(Kind::Ack);
  shot.role = static_cast<uint8_t>(Role::Referee);
  shot.tick = t.tick();
  shot.action = static_cast<uint8_t>(Action::PlaceBall);
  shot.x_m = model.half_length_m - 0.05, shot.y_m = 0.0, shot.vx_mps = 2.0;
  t.on_control(shot);
  ControlMessage bye = shot;  // the referee leaves: the table runs free again
  bye.kind = static_cast<uint8_t>(Kind::Unregister);
  t.on_control(bye);
  const size_t before = saves.size();
  loop.advance(10);
  ASSERT_EQ(t.state().score[0], 1);
  ASSERT_EQ(saves.size(), before + 1);
  EXPECT_EQ(saves.back().state.score[0], 1);
  EXPECT_LT(saves.back().state.time_s - saves[before - 1].state.time_s, 0.5);
}

}  // namespace
}  // namespace foos::sim

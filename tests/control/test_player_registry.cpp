// Players by name: every built-in is made from its spec, parameters take effect (measured on
// the table for the tracker's speed limit), a bad spec is refused naming what is wrong, the
// registry's paper opponents play as make_paper_opponent's, and a new player is one add().
#include <gtest/gtest.h>

#include <cmath>

#include "foos/control/player_registry.h"
#include "foos/control/players_classic.h"
#include "foos/control/players_match.h"
#include "foos/control/policy_paper.h"

namespace foos::control {
namespace {

const sim2d::TableModel& model() {
  static const sim2d::TableModel m = sim2d::build_model(sim2d::TableConfig::defaults());
  return m;
}

std::string refusal(const std::string& spec) {
  try {
    PlayerRegistry::instance().make(spec, {&model(), 1, Role::Midfield});
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

PlayerView view_at(double t, double ball_y) {
  PlayerView v;
  v.time_s = t;
  v.ball = {true, 0.2, ball_y, -1.0, 0.5};
  return v;
}

TEST(PlayerRegistry, EveryBuiltInIsMadeFromItsName) {
  for (const std::string& name : PlayerRegistry::instance().names()) {
    if (name == "policy") continue;  // needs a file: the learning tests make one
    const auto p = PlayerRegistry::instance().make(name, {&model(), 0, Role::Midfield});
    ASSERT_TRUE(p) << name;
    p->reset(3);
    p->decide(view_at(0, 0.1));
  }
  EXPECT_NE(PlayerRegistry::instance().help().find("tracking: paper 001"), std::string::npos);
}

TEST(PlayerRegistry, ABadSpecIsRefusedNamingWhatIsWrong) {
  EXPECT_NE(refusal("nosuch").find("unknown player 'nosuch' in 'nosuch' (known: "),
            std::string::npos);
  EXPECT_EQ(refusal("tracking:speed=2"),
            "tracking: unknown parameter 'speed' (known: rod, max_speed_mps, angle_rad)");
  EXPECT_EQ(refusal("tracking:max_speed_mps=fast"),
            "tracking: max_speed_mps must be a finite number, got 'fast'");
  EXPECT_EQ(refusal("tracking:max_speed_mps=nan"),
            "tracking: max_speed_mps must be a finite number, got 'nan'");
  EXPECT_EQ(refusal("tracking:max_speed_mps"),
            "player 'tracking:max_speed_mps': parameter 'max_speed_mps' is not key=value");
  EXPECT_EQ(refusal("tracking:max_speed_mps=1,max_speed_mps=2"),
            "player 'tracking:max_speed_mps=1,max_speed_mps=2': parameter 'max_speed_mps' given "
            "twice");
  EXPECT_EQ(refusal("oscillating:min_frequency_radps=9"),
            "oscillating: need 0 < min_frequency_radps <= max_frequency_radps");
  EXPECT_EQ(refusal("classic:skill=superb"), "unknown classic skill 'superb' (strong, weak)");
  EXPECT_EQ(refusal("hold:x=1"), "hold: unknown parameter 'x' (it takes none)");
  EXPECT_EQ(refusal("tracking:rod=keeper"),
            "rod 'keeper' is not goalie, defense, midfield or attack");
  EXPECT_EQ(refusal("tracking: max_speed_mps = 1.5 , angle_rad=0.1"), "");  // spaces are fine
}

TEST(PlayerRegistry, ClassicTakesItsPresetAndFields) {
  auto p = PlayerRegistry::instance().make("classic:skill=weak,kick_power=0.8,aims_at_gaps=true",
                                           {&model(), 0, Role::Midfield});
  auto* classic = dynamic_cast<ClassicPlayer*>(p.get());
  ASSERT_TRUE(classic);
  EXPECT_EQ(classic->name(), "classic_weak");
  EXPECT_EQ(classic->skill().kick_power, 0.8);
  EXPECT_TRUE(classic->skill().aims_at_gaps);
  EXPECT_EQ(classic->skill().reaction_delay_s, classic_weak().reaction_delay_s);
}

TEST(PlayerRegistry, PaperOpponentsPlayAsMakePaperOpponentsDo) {
  for (PaperPolicy policy : {PaperPolicy::Oscillating, PaperPolicy::Tracking,
                             PaperPolicy::BiasedRandom, PaperPolicy::Deceptive}) {
    auto a = PlayerRegistry::instance().make(to_string(policy), {&model(), 1, Role::Midfield});
    auto b = make_paper_opponent(policy, player_geometry(model(), 1), Role::Midfield);
    EXPECT_EQ(a->name(), b->name());
    a->reset(42), b->reset(42);
    for (int k = 0; k < 200; ++k) {
      const PlayerView v = view_at(k * 0.02, 0.2 * std::sin(k * 0.1));
      const auto ca = a->decide(v), cb = b->decide(v);
      for (int r = 0; r < kRodsPerSide; ++r) {
        ASSERT_EQ(ca[r].mode, cb[r].mode) << to_string(policy) << " " << k;
        ASSERT_EQ(ca[r].lateral, cb[r].lateral) << to_string(policy) << " " << k;
        ASSERT_EQ(ca[r].rotary, cb[r].rotary) << to_string(policy) << " " << k;
      }
    }
  }
}

// The tracker's speed limit is a physical one: on the table its rod never moves faster.
TEST(PlayerRegistry, TheTrackersMaxSpeedHoldsOnTheTable) {
  for (const double limit : {0.3, 1.5}) {
    MatchSetup setup;
    setup.rules.reset();
    auto away = PlayerRegistry::instance().make("tracking:max_speed_mps=" + std::to_string(limit),
                                                {&model(), 1, Role::Midfield});
    PlayerTable table(setup, nullptr, away.get());
    // A ball rolling across the table in front of away.midfield (x 0.075, side frame -0.075).
    sim2d::place_ball(table.state(), -0.05, -0.25, 0.0, 0.6);
    const int rod = sim2d::rod_of(1, Role::Midfield);
    // After 0.3 s: the rod has reached the tracker's drawn start position (that first move is
    // the PID's, at full speed) and tracks from there.
    double top = 0;
    table.on_step = [&](const PlayerTable& t) {
      if (t.state().time_s > 0.3)
        top = std::max(top, std::abs(t.state().rods[rod].lateral.velocity));
    };
    table.run(0.8);
    // The target moves at most `limit`; the PID tracking it overshoots by at most 15 %.
    EXPECT_LT(top, 1.15 * limit) << limit;
    EXPECT_GT(top, 0.5 * limit) << limit;  // it did follow the ball
  }
}

TEST(PlayerRegistry, AFullPlayerServesAsAOneRodPolicy) {
  auto rod = PlayerRegistry::instance().make_rod_policy("classic", {&model(), 1, Role::Defense});
  ClassicPlayer whole(player_geometry(model(), 1), classic_strong());
  rod->reset(7), whole.reset(7);
  for (int k = 0; k < 50; ++k) {
    const PlayerView v = view_at(k * 0.02, 0.1);
    EXPECT_EQ(rod->decide(v).lateral, whole.decide(v)[1].lateral) << k;
  }
}

TEST(PlayerRegistry, ANewPlayerIsOneRegistration) {
  PlayerRegistry r;
  r.add("mirror", "a test player", [](const PlayerContext&, PlayerParams& p) {
    const double power = p.number("power", 0.5);
    struct Mirror : Player {
      double power;
      explicit Mirror(double u) : power(u) {}
      void reset(uint64_t) override {}
      std::array<RodCommand, kRodsPerSide> decide(const PlayerView&) override {
        std::array<RodCommand, kRodsPerSide> out;
        out[0].mode = Mode::Power;
        out[0].lateral = power;
        return out;
      }
      std::string name() const override { return "mirror"; }
    };
    return std::unique_ptr<Player>(std::make_unique<Mirror>(power));
  });
  auto p = r.make("mirror:power=0.25", {&model(), 0, Role::Midfield});
  EXPECT_EQ(p->decide({})[0].lateral, 0.25);
  EXPECT_THROW(r.add("mirror", "again", nullptr), std::invalid_argument);
  EXPECT_THROW(r.add("bad:name", "", nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace foos::control

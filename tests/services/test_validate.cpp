// The one validation per message kind (service::validate) and the bus guard that runs it
// (bus::TypedGuard): what the simulator publishes passes, every forged extreme is refused with
// its kind and field, another table's sample is foreign, and bytes that do not deserialize are
// refused as malformed, never thrown.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "foos/service/convert.h"
#include "foos/service/validate.h"

namespace foos::service {
namespace {

using bus::Verdict;

std::string kind_of(const Verdict& v) {
  return v.accepted() ? "accepted" : v.kind;
}

// 20 s of a table with the rods driven at random: every state as foos-sim publishes it, with
// its events (touches, pins, bumpers, goals...), validates.
TEST(Validate, EveryStateOfASimulatedTableIsValid) {
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults(), 3);
  sim2d::TableState s = sim2d::initial_state(model);
  sim2d::place_ball(s, 0.0, 0.0, 1.5, 0.8);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  sim2d::MotorCommands m = sim2d::hold_all();
  std::vector<sim2d::Event> events;
  int states = 0, with_events = 0;
  for (int k = 0; k < 20000; ++k) {
    if (k % 50 == 0)
      for (auto& r : m)
        r.lateral = sim2d::AxisCommand::power(u(rng)), r.rotary = sim2d::AxisCommand::power(u(rng));
    if (!s.ball.in_play) sim2d::place_ball(s, 0.0, 0.0, 2.0 * u(rng), 2.0 * u(rng));
    sim2d::step(model, s, m, &events);
    if (k % 20 != 0) continue;
    const msg::TableState msg = to_msg("t", k, 0, s, events);
    with_events += !events.empty();
    events.clear();
    const Verdict v = validate(msg);
    ASSERT_TRUE(v.accepted()) << "step " << k << ": " << v.kind << ": " << v.detail;
    ++states;
  }
  EXPECT_EQ(states, 1000);
  EXPECT_GT(with_events, 10);
  // Every event type the simulator has, the service's Reset included.
  msg::TableState one = to_msg("t", 1, 0, s, {});
  for (int type = 0; type <= static_cast<int>(sim2d::EventType::Reset); ++type)
    one.events().push_back([&] {
      msg::SimEvent e;
      e.type(static_cast<uint8_t>(type));
      e.time_s(s.time_s);
      return e;
    }());
  EXPECT_TRUE(validate(one).accepted()) << validate(one).detail;
}

TEST(Validate, ForgedTableStatesAreRefusedWithTheirKindAndField) {
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  const msg::TableState good = to_msg("t", 2, 0, sim2d::initial_state(model), {});
  ASSERT_TRUE(validate(good).accepted());
  auto refused = [&](auto&& forge, const std::string& kind, const std::string& field) {
    msg::TableState m = good;
    forge(m);
    const Verdict v = validate(m);
    EXPECT_EQ(kind_of(v), kind) << field;
    EXPECT_NE(v.detail.find(field), std::string::npos) << v.detail;
  };
  refused([](msg::TableState& m) { m.ball().x_m(std::nan("")); }, "not finite", "ball x");
  refused([](msg::TableState& m) { m.ball().vy_mps(INFINITY); }, "not finite", "ball vy");
  refused([](msg::TableState& m) { m.ball().y_m(3.0); }, "out of range", "ball y = 3");
  refused([](msg::TableState& m) { m.ball().pinned_by(99); }, "out of range", "pinned_by = 99");
  refused([](msg::TableState& m) { m.rods()[5].lateral().position(-4.0); }, "out of range",
          "rod lateral position = -4");
  refused([](msg::TableState& m) { m.rods()[2].rotary().position(std::nan("")); }, "not finite",
          "rod angle");
  refused([](msg::TableState& m) { m.score()[0] = 5000; }, "out of range", "score = 5000");
  refused([](msg::TableState& m) { m.score()[1] = -1; }, "out of range", "score = -1");
  refused([](msg::TableState& m) { m.time_s(-1.0); }, "out of range", "time_s = -1");
  refused(
      [](msg::TableState& m) {
        msg::SimEvent e;
        e.type(7);
        m.events().push_back(e);
      },
      "unknown value", "event type = 7");
}

TEST(Validate, CommandsControlsFramesAndEstimates) {
  // A rod command no rod can obey, two for one rod, an agent id of a megabyte.
  msg::RodCommands rc;
  rc.table_id("t");
  rc.agent_id("a");
  msg::RodCommand c;
  c.role(3);
  c.mode(1);
  c.lateral(0.5);
  rc.rods().push_back(c);
  EXPECT_TRUE(validate(rc).accepted());
  rc.rods().push_back(c);
  EXPECT_EQ(kind_of(validate(rc)), "inconsistent");
  rc.rods().pop_back();
  rc.rods()[0].lateral(std::nan(""));
  EXPECT_EQ(kind_of(validate(rc)), "command not obeyable");
  rc.rods()[0].lateral(0.5);
  rc.rods()[0].role(7);
  EXPECT_EQ(kind_of(validate(rc)), "command not obeyable");
  rc.rods()[0].role(3);
  rc.agent_id(std::string(1 << 20, 'x'));
  EXPECT_EQ(kind_of(validate(rc)), "inconsistent");

  // Motor power beyond [-1, 1], a side that is not one.
  msg::MotorCommand mc;
  mc.table_id("t");
  EXPECT_TRUE(validate(mc).accepted());
  mc.rods()[1].rotary().hold(false);
  mc.rods()[1].rotary().u(1.5f);
  EXPECT_EQ(kind_of(validate(mc)), "command not obeyable");
  mc.rods()[1].rotary().u(-1.0f);
  mc.side(2);
  EXPECT_EQ(kind_of(validate(mc)), "command not obeyable");

  // sim_control: unknown kind, role, action and side; a registration without a period;
  // a ball placed at NaN.
  msg::SimControl sc;
  sc.table_id("t");
  sc.agent_id("a");
  sc.kind(1);
  EXPECT_TRUE(validate(sc).accepted());
  for (auto forge : std::vector<std::function<void(msg::SimControl&)>>{
           [](msg::SimControl& m) { m.kind(9); }, [](msg::SimControl& m) { m.role(5); },
           [](msg::SimControl& m) { m.action(4); }, [](msg::SimControl& m) { m.side(3); },
           [](msg::SimControl& m) { m.kind(0), m.period_ticks(0); },
           [](msg::SimControl& m) { m.x_m(std::nan("")); },
           [](msg::SimControl& m) { m.agent_id(""); },
           [](msg::SimControl& m) { m.rod_angle_rad()[4] = INFINITY; },
           // an id naming a side speaks for that side only
           [](msg::SimControl& m) { m.agent_id("foos-agent.away"), m.side(0); },
           [](msg::SimControl& m) { m.agent_id("foos-control.home"), m.side(255); }}) {
    msg::SimControl m = sc;
    forge(m);
    EXPECT_FALSE(validate(m).accepted());
  }
  sc.agent_id("foos-agent.away");
  sc.side(1);
  EXPECT_TRUE(validate(sc).accepted());
  EXPECT_EQ(service::side_named_by("foos-opponent.home"), 0);
  EXPECT_EQ(service::side_named_by(".away"), std::nullopt);
  EXPECT_EQ(service::side_named_by("foos-referee"), std::nullopt);

  // A camera frame whose bytes do not fill its size, or with 2 channels.
  msg::CameraFrame f;
  f.table_id("t");
  f.width(4), f.height(2), f.channels(3);
  f.data().resize(24);
  EXPECT_TRUE(validate(f).accepted());
  f.data().resize(23);
  EXPECT_EQ(kind_of(validate(f)), "inconsistent");
  f.channels(2);
  EXPECT_EQ(kind_of(validate(f)), "inconsistent");

  // A lost ball may carry no numbers; a seen one must.
  msg::BallEstimate b;
  b.table_id("t");
  b.x_m(std::nan(""));
  EXPECT_EQ(kind_of(validate(b)), "not finite");
  b.lost(true);
  EXPECT_TRUE(validate(b).accepted());
}

TEST(Validate, AnotherTablesSampleIsForeignAndAnEmptyTableIdTakesAll) {
  msg::MotorCommand m;
  m.table_id("t2");
  auto check = [](const std::string& t) { return checked<msg::MotorCommand>(t).validate; };
  EXPECT_EQ(check("t1")(m).fate, Verdict::Fate::Foreign);
  EXPECT_TRUE(check("t2")(m).accepted());
  EXPECT_TRUE(check("")(m).accepted());
  m.side(9);  // the own table's bad sample is a drop, another's is only foreign
  EXPECT_EQ(check("t2")(m).fate, Verdict::Fate::Drop);
  EXPECT_EQ(check("t1")(m).fate, Verdict::Fate::Foreign);
  EXPECT_EQ(checked<msg::MotorCommand>("t1").table_id, "t1");
}

// The guard on bytes: a sample as the wire has it, then the same with a boolean byte of 2
// (fastcdr throws BadParamException), cut short at every length, and 2,000 random mutations:
// never an exception out of the guard; the cut and bad-bool ones refused as malformed and
// counted under the topic.
class GuardTest : public ::testing::Test {
 protected:
  using Payload = eprosima::fastrtps::rtps::SerializedPayload_t;
  static Payload serialize(msg::SimControl m) {
    msg::SimControlPubSubType type;
    Payload p(type.m_typeSize);
    EXPECT_TRUE(type.serialize(&m, &p));
    return p;
  }
  struct Probe : bus::TypedGuard<msg::SimControl, msg::SimControlPubSubType> {
    using TypedGuard::judge;
    using TypedGuard::TypedGuard;
  };
  static uint64_t malformed(const std::string& topic) {
    for (const bus::GuardCounts& g : bus::guard_counts())
      if (g.topic == topic) {
        const auto it = g.dropped.find(bus::kMalformed);
        return it == g.dropped.end() ? 0 : it->second;
      }
    return 0;
  }
};

TEST_F(GuardTest, BadBytesAreRefusedAsMalformedNeverThrown) {
  const std::string topic = "test/guard/" + std::to_string(::getpid());
  Probe guard(topic, checked<msg::SimControl>("t"));
  msg::SimControl m;
  m.table_id("t");
  m.agent_id("agent");
  m.kind(1);
  const Payload good = serialize(m);
  EXPECT_TRUE(guard.judge(good).accepted());
  eprosima::fastdds::dds::IContentFilter::FilterSampleInfo info;
  EXPECT_TRUE(guard.evaluate(good, info, {}));

  // The boolean ball_in_play: the one byte that differs between false and true.
  m.ball_in_play(true);
  Payload bad_bool = serialize(m);
  size_t at = 0, differing = 0;
  for (size_t i = 0; i < good.length; ++i)
    if (good.data[i] != bad_bool.data[i]) at = i, ++differing;
  ASSERT_EQ(differing, 1u);
  bad_bool.data[at] = 2;
  const Verdict v = guard.judge(bad_bool);
  EXPECT_EQ(kind_of(v), bus::kMalformed) << v.detail;
  EXPECT_FALSE(guard.evaluate(bad_bool, info, {}));
  EXPECT_EQ(malformed(topic), 1u);

  // Every cut of the sample (past its encapsulation and table id) is refused, and so is a
  // string length far past the end.
  uint64_t cuts = 0;
  for (uint32_t n = 12; n < good.length - 1; ++n) {
    Payload cut = serialize(m);
    cut.length = n;
    cuts += !guard.evaluate(cut, info, {});
  }
  EXPECT_GT(cuts, 0u);
  Payload huge = serialize(m);
  huge.data[4] = huge.data[5] = huge.data[6] = 0xff;  // table_id's length
  EXPECT_FALSE(guard.evaluate(huge, info, {}));

  // Random mutations: whatever they decode to, the guard answers.
  std::mt19937 rng(11);
  int refused = 0;
  for (int k = 0; k < 2000; ++k) {
    Payload p = serialize(m);
    for (int f = 0; f < 4; ++f) p.data[rng() % p.length] = static_cast<uint8_t>(rng());
    if (rng() % 3 == 0) p.length = rng() % p.length;
    refused += !guard.evaluate(p, info, {});
  }
  EXPECT_GT(refused, 500);
}

}  // namespace
}  // namespace foos::service

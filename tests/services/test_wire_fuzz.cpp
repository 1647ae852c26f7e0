// Bytes no sample of ours would carry, written onto the topics of running services by a
// participant of the test's own that writes raw payloads under our type names (as an attacker
// built against the IDL would): boolean bytes of 2, samples cut short, string lengths past the
// end, random bytes. No service dies; each counts every malformed sample it was sent in its
// guard for that topic (foos/diagnostics); and a malformed sample kept by a transient-local
// writer on foos/sim_control does not crash a service that starts after it (the crash loop).
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "child_process.h"
#include "foos/bus/bus.h"
#include "foos/service/convert.h"

namespace foos {
namespace {

namespace dds = eprosima::fastdds::dds;
using namespace std::chrono_literals;
using Payload = eprosima::fastrtps::rtps::SerializedPayload_t;
using testing::bin;
using testing::ChildProcess;
using testing::eventually;

// A sample's bytes as they go on the wire (encapsulation, then CDR).
struct Raw {
  std::vector<uint8_t> bytes;
  uint32_t instance = 0;  // a key hash of its own, so keep-last writers keep every one
};

// Writes Raw samples under another type's name: the readers of our topics match it.
class RawType : public dds::TopicDataType {
 public:
  explicit RawType(const std::string& name) {
    setName(name.c_str());
    m_typeSize = 4u << 20;
    m_isGetKeyDefined = true;
  }
  bool serialize(void* data, Payload* payload) override {
    const Raw& r = *static_cast<Raw*>(data);
    if (r.bytes.size() > payload->max_size) return false;
    std::memcpy(payload->data, r.bytes.data(), r.bytes.size());
    payload->length = static_cast<uint32_t>(r.bytes.size());
    payload->encapsulation = r.bytes.size() > 1 && r.bytes[1] == 0 ? CDR_BE : CDR_LE;
    return true;
  }
  bool deserialize(Payload*, void*) override { return false; }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    const uint32_t n = static_cast<uint32_t>(static_cast<Raw*>(data)->bytes.size());
    return [n] { return n; };
  }
  void* createData() override { return new Raw; }
  void deleteData(void* data) override { delete static_cast<Raw*>(data); }
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool) override {
    const uint32_t k = static_cast<Raw*>(data)->instance;
    for (int i = 0; i < 16; ++i) handle->value[i] = static_cast<uint8_t>(i < 4 ? k >> (8 * i) : 0);
    return true;
  }
};

class RawWriter {
 public:
  RawWriter(bus::Participant& p, const std::string& topic, const std::string& type_name) {
    if (!p.get()->find_type(type_name))
      dds::TypeSupport(new RawType(type_name)).register_type(p.get());
    topic_ = p.get()->find_topic(topic, {0, 0});
    if (!topic_) topic_ = p.get()->create_topic(topic, type_name, dds::TOPIC_QOS_DEFAULT);
    dds::DataWriterQos q = bus::writer_qos(topic);
    q.resource_limits().max_instances = 1000;  // every sample an instance of its own
    q.resource_limits().max_samples =
        1000 * std::max(1, q.resource_limits().max_samples_per_instance);
    if (!topic_) throw std::runtime_error("cannot create topic " + topic);
    writer_ = p.publisher()->create_datawriter(topic_, q);
    if (!writer_) throw std::runtime_error("cannot create a raw writer on " + topic);
  }
  bool wait_for_readers(size_t n) {
    return eventually([&] {
      dds::PublicationMatchedStatus s;
      writer_->get_publication_matched_status(s);
      return s.current_count >= static_cast<int32_t>(n);
    });
  }
  void write(const std::vector<uint8_t>& bytes) {
    Raw r{bytes, ++instances_};
    ASSERT_TRUE(writer_->write(&r));
  }
  dds::DataWriter* get() { return writer_; }

 private:
  dds::Topic* topic_ = nullptr;
  dds::DataWriter* writer_ = nullptr;
  uint32_t instances_ = 0;
};

template <class T, class P>
std::vector<uint8_t> wire(T m) {
  P type;
  Payload p(type.m_typeSize);
  type.serialize(&m, &p);
  return {p.data, p.data + p.length};
}

// Definitely malformed versions of a good sample: cut at six lengths, a string length past
// the end (the table id's, the first field), and with its first boolean byte set to 2 (found
// as the byte that differs from the sample with that boolean flipped).
std::vector<std::vector<uint8_t>> malformed(const std::vector<uint8_t>& good,
                                            const std::vector<uint8_t>& bool_flipped) {
  std::vector<std::vector<uint8_t>> out;
  for (size_t cut :
       {size_t{2}, size_t{6}, good.size() / 4, good.size() / 2, good.size() - 8, good.size() - 1})
    out.emplace_back(good.begin(), good.begin() + cut);
  std::vector<uint8_t> huge = good;
  huge[4] = huge[5] = huge[6] = 0xff;
  out.push_back(huge);
  if (!bool_flipped.empty()) {
    for (size_t i = 0; i < good.size(); ++i)
      if (good[i] != bool_flipped[i]) {
        std::vector<uint8_t> b = good;
        b[i] = 2;
        out.push_back(b);
        break;
      }
  }
  return out;
}

class WireFuzz : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::fresh_test_folder("wire-fuzz"); }
  std::string log(const std::string& name) { return dir_ + "/" + name + ".log"; }
  std::string dir_;
};

struct Diagnosed {
  std::mutex mutex;
  std::map<std::string, msg::Diagnostics> by_process;
  // Malformed samples the process's guard of `topic` refused.
  uint64_t malformed(const std::string& process, const std::string& topic) {
    std::lock_guard l(mutex);
    const auto it = by_process.find(process);
    if (it == by_process.end()) return 0;
    for (const msg::TopicGuard& g : it->second.guards())
      if (g.topic() == topic)
        for (const msg::DropKind& k : g.dropped())
          if (k.kind() == bus::kMalformed) return k.count();
    return 0;
  }
};

TEST_F(WireFuzz, MalformedSamplesOnEveryTopicAreCountedAndNoServiceDies) {
  const std::string t = "t1";
  ChildProcess sim({bin("foos-sim"), "--table-id", t, "--clock", "realtime"}, log("sim"));
  ChildProcess control({bin("foos-control"), "--table-id", t, "--side", "home"}, log("control"));
  ChildProcess referee({bin("foos-referee"), "--table-id", t, "--state-file", dir_ + "/referee.pb"},
                       log("referee"));
  ChildProcess opponent({bin("foos-opponent"), "--table-id", t, "--side", "away"}, log("opponent"));
  ChildProcess recorder({bin("foos-recorder"), "--table-id", t, "--out", dir_ + "/rec.foosrec"},
                        log("recorder"));
  bus::Participant p("attacker");
  Diagnosed diag;
  bus::Reader<msg::Diagnostics, msg::DiagnosticsPubSubType> diag_reader(
      p, bus::kDiagnosticsTopic, [&](msg::Diagnostics&& d) {
        std::lock_guard l(diag.mutex);
        diag.by_process[d.process()] = std::move(d);
      });

  // Good samples of each type and the same with a boolean flipped (none in three types).
  msg::TableState ts = service::to_msg(
      t, 2, 0, sim2d::initial_state(sim2d::build_model(sim2d::TableConfig::defaults())), {});
  msg::TableState ts_b = ts;
  ts_b.rods()[0].lateral().holding(!ts.rods()[0].lateral().holding());
  msg::MotorCommand mc;
  mc.table_id(t);
  msg::MotorCommand mc_b = mc;
  mc_b.rods()[0].lateral().hold(!mc.rods()[0].lateral().hold());
  msg::SimControl sc;
  sc.table_id(t);
  sc.agent_id("intruder");
  sc.kind(1);
  msg::SimControl sc_b = sc;
  sc_b.ball_in_play(true);
  msg::RodCommands rc;
  rc.table_id(t);
  rc.agent_id("intruder");
  rc.rods().resize(1);
  msg::RodFeedback fb;
  fb.table_id(t);
  msg::BallEstimate be;
  be.table_id(t);
  msg::BallEstimate be_b = be;
  be_b.detected(true);
  msg::MatchState ms;
  ms.table_id(t);
  ms.last_event("kickoff");

  struct Target {
    std::string topic, type;
    std::vector<std::vector<uint8_t>> samples;
    std::vector<std::string> readers;  // the processes that read the topic
  };
  using namespace msg;
  const std::vector<Target> targets = {
      {bus::kTableStateTopic,
       "foos::msg::TableState",
       malformed(wire<TableState, TableStatePubSubType>(ts),
                 wire<TableState, TableStatePubSubType>(ts_b)),
       {"foos-referee", "foos-opponent.away", "foos-recorder"}},
      {bus::motor_command_topic(0),
       "foos::msg::MotorCommand",
       malformed(wire<MotorCommand, MotorCommandPubSubType>(mc),
                 wire<MotorCommand, MotorCommandPubSubType>(mc_b)),
       {"foos-sim", "foos-recorder"}},
      {bus::kSimControlTopic,
       "foos::msg::SimControl",
       malformed(wire<SimControl, SimControlPubSubType>(sc),
                 wire<SimControl, SimControlPubSubType>(sc_b)),
       {"foos-sim", "foos-control.home", "foos-recorder"}},
      {bus::kRefereeAckTopic,
       "foos::msg::SimControl",
       malformed(wire<SimControl, SimControlPubSubType>(sc),
                 wire<SimControl, SimControlPubSubType>(sc_b)),
       {"foos-sim", "foos-recorder"}},
      {bus::rod_command_topic(0),
       "foos::msg::RodCommands",
       malformed(wire<RodCommands, RodCommandsPubSubType>(rc), {}),
       {"foos-control.home", "foos-recorder"}},
      {bus::kRodFeedbackTopic,
       "foos::msg::RodFeedback",
       malformed(wire<RodFeedback, RodFeedbackPubSubType>(fb), {}),
       {"foos-control.home", "foos-recorder"}},
      {bus::kBallTopic,
       "foos::msg::BallEstimate",
       malformed(wire<BallEstimate, BallEstimatePubSubType>(be),
                 wire<BallEstimate, BallEstimatePubSubType>(be_b)),
       {"foos-recorder"}},
      {bus::kMatchTopic,
       "foos::msg::MatchState",
       malformed(wire<MatchState, MatchStatePubSubType>(ms), {}),
       {"foos-recorder"}},
  };
  std::vector<std::unique_ptr<RawWriter>> writers;
  for (const Target& target : targets) {
    writers.push_back(std::make_unique<RawWriter>(p, target.topic, target.type));
    ASSERT_TRUE(writers.back()->wait_for_readers(target.readers.size()))
        << target.topic << "\n"
        << sim.output() << control.output() << referee.output() << recorder.output();
  }
  // Random bytes (which may decode to anything: only survival is asserted of them), then the
  // malformed samples.
  std::mt19937 rng(17);
  for (size_t i = 0; i < targets.size(); ++i)
    for (int k = 0; k < 50; ++k) {
      std::vector<uint8_t> s = targets[i].samples[3];  // half a good sample
      s.resize(8 + rng() % 400);
      for (auto& b : s) b = static_cast<uint8_t>(rng());
      s[0] = 0, s[1] = 1;  // little-endian CDR
      writers[i]->write(s);
    }
  for (size_t i = 0; i < targets.size(); ++i)
    for (const auto& s : targets[i].samples) writers[i]->write(s);
  // Each reader counted each malformed sample it was sent (diagnostics once a second).
  for (size_t i = 0; i < targets.size(); ++i)
    for (const std::string& process : targets[i].readers)
      EXPECT_TRUE(eventually(
          [&] { return diag.malformed(process, targets[i].topic) >= targets[i].samples.size(); },
          10s))
          << process << " on " << targets[i].topic << ": "
          << diag.malformed(process, targets[i].topic) << " of " << targets[i].samples.size();
  for (ChildProcess* c : {&sim, &control, &referee, &opponent, &recorder})
    EXPECT_TRUE(c->running()) << c->output();

  // The crash loop: sim_control is transient-local, so the writer above keeps its malformed
  // samples for readers that come later. An away control started now gets them, counts them
  // and runs on.
  ChildProcess late({bin("foos-control"), "--table-id", t, "--side", "away"}, log("late"));
  EXPECT_TRUE(eventually(
      [&] {
        return diag.malformed("foos-control.away", bus::kSimControlTopic) >=
               targets[2].samples.size();
      },
      10s))
      << late.output();
  EXPECT_TRUE(late.running()) << late.output();
  for (ChildProcess* c : {&sim, &control, &referee, &opponent, &recorder, &late}) {
    c->kill(SIGTERM);
    EXPECT_EQ(c->wait(), 0) << c->output();
  }
}

}  // namespace
}  // namespace foos

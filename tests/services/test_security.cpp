// DDS Security (deploy/security/make-certs.sh, FOOS_SECURITY_DIR): authenticated services
// match and talk; a participant without a certificate is never matched by them and reads
// nothing; a service's certificate does not let it write what its permissions do not grant
// (the away control's identity cannot write home's rod commands).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "child_process.h"
#include "foos/bus/bus.h"
#include "foos/service/convert.h"
#include "foos/service/validate.h"

namespace foos {
namespace {

using namespace std::chrono_literals;

class Security : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = ::testing::TempDir() + "foos-security-" + std::to_string(::getpid());
    const std::string cmd = std::string(FOOS_SOURCE_DIR) + "/deploy/security/make-certs.sh " +
                            dir_ + " > /dev/null 2>&1";
    ok_ = std::system(cmd.c_str()) == 0;
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }
  void SetUp() override {
    ASSERT_TRUE(ok_) << "make-certs.sh failed";
    testing::use_private_domain();
  }
  // A participant with the identity `name`, or without any (unsecured) when name is "".
  static std::unique_ptr<bus::Participant> participant(const std::string& name,
                                                       const std::string& unsecured_name = "") {
    if (name.empty()) {
      ::unsetenv("FOOS_SECURITY_DIR");
      return std::make_unique<bus::Participant>(unsecured_name);
    }
    ::setenv("FOOS_SECURITY_DIR", dir_.c_str(), 1);
    auto p = std::make_unique<bus::Participant>(name);
    ::unsetenv("FOOS_SECURITY_DIR");
    return p;
  }
  static inline std::string dir_;
  static inline bool ok_ = false;
};

TEST_F(Security, AuthenticatedServicesTalkAndAParticipantWithoutACertificateHearsNothing) {
  auto sim = participant("foos-sim");
  auto referee = participant("foos-referee");
  auto outsider = participant("", "outsider");
  bus::Writer<msg::TableState, msg::TableStatePubSubType> states(*sim, bus::kTableStateTopic);
  std::atomic<int> refereed{0}, overheard{0};
  bus::Reader<msg::TableState, msg::TableStatePubSubType> ref_reader(
      *referee, bus::kTableStateTopic, [&](msg::TableState&&) { ++refereed; });
  bus::Reader<msg::TableState, msg::TableStatePubSubType> spy(
      *outsider, bus::kTableStateTopic, [&](msg::TableState&&) { ++overheard; });
  ASSERT_TRUE(states.wait_for_readers(1, 20000ms));
  msg::TableState m;
  m.table_id("t");
  // Until the referee has 50 states: by then the outsider would have had them too.
  for (uint64_t tick = 0; refereed < 50 && tick < 100000; tick += 2) {
    m.tick(tick);
    states.write(m);
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_GE(refereed.load(), 50);
  EXPECT_EQ(overheard.load(), 0);
  EXPECT_EQ(states.matched(), 1);  // the referee only
  EXPECT_EQ(spy.matched(), 0);
}

TEST_F(Security, AnIdentityWritesOnlyWhatItsPermissionsGrant) {
  auto away = participant("foos-control.away");
  // Its registrations and its own side's motor commands: granted.
  EXPECT_NO_THROW(
      (bus::Writer<msg::SimControl, msg::SimControlPubSubType>(*away, bus::kSimControlTopic)));
  EXPECT_NO_THROW((bus::Writer<msg::MotorCommand, msg::MotorCommandPubSubType>(
      *away, bus::motor_command_topic(1))));
  // The home side's motor and rod commands, the table state: refused when the writer is
  // created.
  EXPECT_THROW((bus::Writer<msg::MotorCommand, msg::MotorCommandPubSubType>(
                   *away, bus::motor_command_topic(0))),
               std::runtime_error);
  EXPECT_THROW(
      (bus::Writer<msg::RodCommands, msg::RodCommandsPubSubType>(*away, bus::rod_command_topic(0))),
      std::runtime_error);
  EXPECT_THROW(
      (bus::Writer<msg::TableState, msg::TableStatePubSubType>(*away, bus::kTableStateTopic)),
      std::runtime_error);
  // A player's identity acks on the players' topic (its resets) but cannot write the referee's
  // acks (serves, removing the ball) or a sensor's.
  auto agent = participant("foos-agent.home");
  EXPECT_NO_THROW(
      (bus::Writer<msg::SimControl, msg::SimControlPubSubType>(*agent, bus::kPlayerAckTopic)));
  EXPECT_THROW(
      (bus::Writer<msg::SimControl, msg::SimControlPubSubType>(*agent, bus::kRefereeAckTopic)),
      std::runtime_error);
  EXPECT_THROW(
      (bus::Writer<msg::SimControl, msg::SimControlPubSubType>(*agent, bus::kSensorAckTopic)),
      std::runtime_error);
  EXPECT_THROW(
      (bus::Writer<msg::SimControl, msg::SimControlPubSubType>(*away, bus::kPlayerAckTopic)),
      std::runtime_error);
  // An identity with no files is refused at start, naming what is missing.
  ::setenv("FOOS_SECURITY_DIR", dir_.c_str(), 1);
  try {
    bus::Participant nobody("foos-nobody");
    ADD_FAILURE() << "a participant without an identity was created";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("foos-nobody/cert.pem"), std::string::npos) << e.what();
  }
  ::unsetenv("FOOS_SECURITY_DIR");
}

// An agent id and its role are bound to the certificate of its writer: the away opponent's
// identity may register itself on foos/sim_control (its permissions grant the topic) as a
// player, but not as the home agent or the referee, nor in a role its certificate does not
// name.
TEST_F(Security, AnAgentIdIsTakenOnlyFromTheIdentityOfThatName) {
  auto sim = participant("foos-sim");
  auto away = participant("foos-opponent.away");
  auto home = participant("foos-opponent.home");
  EXPECT_TRUE(sim->secured());
  EXPECT_EQ(sim->identity_of(sim->get()->guid()).name, "foos-sim");
  EXPECT_EQ(sim->identity_of(sim->get()->guid()).role, "table");
  std::mutex mutex;
  std::vector<std::string> registered;
  bus::Reader<msg::SimControl, msg::SimControlPubSubType> reader(
      *sim, bus::kSimControlTopic,
      [&](msg::SimControl&& m) {
        std::lock_guard lock(mutex);
        registered.push_back(m.agent_id());
      },
      true, service::checked<msg::SimControl>("t"));
  bus::Writer<msg::SimControl, msg::SimControlPubSubType> forger(*away, bus::kSimControlTopic);
  bus::Writer<msg::SimControl, msg::SimControlPubSubType> honest(*home, bus::kSimControlTopic);
  ASSERT_TRUE(forger.wait_for_readers(1, 20000ms));
  ASSERT_TRUE(honest.wait_for_readers(1, 20000ms));
  EXPECT_EQ(sim->identity_of(away->get()->guid()).name, "foos-opponent.away");
  EXPECT_EQ(sim->identity_of(away->get()->guid()).role, "player");
  EXPECT_EQ(sim->identity_of(home->get()->guid()).name, "foos-opponent.home");
  const uint64_t impostors_before = [] {
    for (const bus::GuardCounts& c : bus::guard_counts())
      if (c.topic == bus::kSimControlTopic && c.dropped.count(bus::kImpostor))
        return c.dropped.at(bus::kImpostor);
    return uint64_t{0};
  }();
  // As another agent; as the referee; as itself but in the referee's role (who may pause the
  // table) or a control's (whom the simulator waits for); then as what it is.
  forger.write(service::registration("t", "foos-opponent.home", lockstep::Role::Player, 0, 1));
  forger.write(service::registration("t", "foos-referee", lockstep::Role::Referee, 255, 1));
  msg::SimControl pause =
      service::registration("t", "foos-opponent.away", lockstep::Role::Referee, 1, 1);
  pause.kind(static_cast<uint8_t>(lockstep::Kind::Pause));
  forger.write(pause);
  forger.write(service::registration("t", "foos-opponent.away", lockstep::Role::Control, 1, 1));
  forger.write(service::registration("t", "foos-opponent.away", lockstep::Role::Player, 1, 1));
  honest.write(service::registration("t", "foos-opponent.home", lockstep::Role::Player, 0, 1));
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < deadline) {
    {
      std::lock_guard lock(mutex);
      if (registered.size() >= 2) break;
    }
    std::this_thread::sleep_for(5ms);
  }
  std::this_thread::sleep_for(100ms);  // time for anything more to arrive (none should)
  std::lock_guard lock(mutex);
  std::sort(registered.begin(), registered.end());
  EXPECT_EQ(registered, (std::vector<std::string>{"foos-opponent.away", "foos-opponent.home"}));
  uint64_t impostors = 0;
  for (const bus::GuardCounts& c : bus::guard_counts())
    if (c.topic == bus::kSimControlTopic && c.dropped.count(bus::kImpostor))
      impostors = c.dropped.at(bus::kImpostor);
  EXPECT_EQ(impostors - impostors_before, 4u);
}

// The subject hash PKI-DH puts in a secured participant's GUID: ours agrees with Fast DDS's for
// every identity make-certs.sh makes, and a subject of another name or form does not match.
TEST_F(Security, ASubjectMatchesOnlyTheGuidMadeFromIt) {
  for (const auto& [name, role] : std::vector<std::pair<std::string, std::string>>{
           {"foos-sim", "table"}, {"foos-control.home", "control"}, {"foos-referee", "referee"}}) {
    auto p = participant(name);
    bus::GuidPrefix prefix;
    const auto& g = p->get()->guid().guidPrefix.value;
    std::copy(std::begin(g), std::end(g), prefix.begin());
    const std::string subject = "/C=XX/O=Foos/OU=" + role + "/CN=" + name;
    EXPECT_EQ(bus::certificate_subject(dir_ + "/" + name + "/cert.pem"), subject);
    EXPECT_TRUE(bus::subject_matches_guid(subject, prefix)) << name;
    EXPECT_FALSE(bus::subject_matches_guid(subject + "x", prefix)) << name;
    EXPECT_FALSE(bus::subject_matches_guid("/C=XX/O=Foos/OU=player/CN=" + name, prefix)) << name;
    EXPECT_FALSE(bus::subject_matches_guid("/C=XX/O=Foos/CN=" + name, prefix)) << name;
    EXPECT_FALSE(bus::subject_matches_guid("C=XX/O=Foos/OU=" + role + "/CN=" + name, prefix));
    EXPECT_FALSE(bus::subject_matches_guid("", prefix)) << name;
    EXPECT_EQ(bus::identity_of_subject(subject).name, name);
    EXPECT_EQ(bus::identity_of_subject(subject).role, role);
  }
  EXPECT_FALSE(bus::identity_of_subject("/C=XX/O=Foos").known());
  // A certificate of another name is refused at start, naming both.
  const std::string copy = dir_ + "/foos-sim-copy";
  std::filesystem::remove_all(copy);
  std::filesystem::copy(dir_ + "/foos-sim", copy);
  try {
    participant("foos-sim-copy");
    ADD_FAILURE() << "a participant started with another's certificate";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("the certificate of 'foos-sim', not of 'foos-sim-copy'"),
              std::string::npos)
        << e.what();
  }
  // An unsecured participant's GUID carries no subject.
  auto open = participant("", "open");
  bus::GuidPrefix prefix;
  const auto& g = open->get()->guid().guidPrefix.value;
  std::copy(std::begin(g), std::end(g), prefix.begin());
  EXPECT_FALSE(bus::subject_matches_guid("/C=XX/O=Foos/CN=open", prefix));
  EXPECT_FALSE(open->identity_of(open->get()->guid()).known());
}

}  // namespace
}  // namespace foos

// Every DDS profile shipped in deploy/dds/ is valid Fast DDS XML, and a participant takes its
// settings from the profile file it is given.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <filesystem>

#include "dds_domain.h"
#include "foos/bus/bus.h"
#include "temp_file.h"

namespace {

TEST(DdsProfiles, EveryShippedProfileLoads) {
  const std::filesystem::path dir = std::filesystem::path(FOOS_DDS_PROFILE).parent_path();
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".xml") continue;
    ++files;
    EXPECT_EQ(
        eprosima::fastdds::dds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(
            entry.path().string()),
        ReturnCode_t::RETCODE_OK)
        << entry.path();
  }
  EXPECT_GE(files, 3);
}

std::string write_profile(const std::string& name, const std::string& participant_xml) {
  return foos::testing::write_temp_file(
      name + ".xml",
      "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
      "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\"><profiles>"
      "<participant profile_name=\"" +
          name + "\" is_default_profile=\"true\"><rtps>" + participant_xml +
          "</rtps></participant></profiles></dds>\n");
}

// Participants of these tests on a domain of their own, away from any cluster on this host.
struct PrivateDomain {
  PrivateDomain() { foos::testing::use_claimed_domain(); }
} private_domain;

const eprosima::fastrtps::rtps::DiscoverySettings& discovery(foos::bus::Participant& p) {
  return p.get()->get_qos().wire_protocol().builtin.discovery_config;
}

// The file named by FASTDDS_DEFAULT_PROFILES_FILE is the participant's: Fast DDS 2.9 reads only
// FASTRTPS_DEFAULT_PROFILES_FILE, and the shipped profiles were once silently ignored.
TEST(DdsProfiles, ParticipantTakesTheDefaultProfileOfTheFileTheEnvironmentNames) {
  const std::string path = write_profile(
      "lease_7",
      "<builtin><discovery_config><leaseDuration><sec>7</sec></leaseDuration>"
      "<leaseAnnouncement><sec>2</sec></leaseAnnouncement></discovery_config></builtin>");
  ::setenv("FASTDDS_DEFAULT_PROFILES_FILE", path.c_str(), 1);
  foos::bus::Participant p("profile-test");
  ::unsetenv("FASTDDS_DEFAULT_PROFILES_FILE");
  EXPECT_EQ(discovery(p).leaseDuration.seconds, 7);
  EXPECT_EQ(discovery(p).leaseDuration_announcementperiod.seconds, 2);
  EXPECT_EQ(p.get()->get_qos().name().to_string(), "profile-test");
}

// A profile that leaves the lease alone gets ours (kLeaseS, announced every second), not Fast
// DDS's 20 s: a killed reader must not hold a keep-all writer for long.
TEST(DdsProfiles, ParticipantLeaseIsOursUnlessTheProfileSetsOne) {
  const std::string path = write_profile("no_lease", "<name>unused</name>");
  foos::bus::Participant p("lease-test", path);
  EXPECT_EQ(discovery(p).leaseDuration.seconds, foos::bus::kLeaseS);
  EXPECT_EQ(discovery(p).leaseDuration_announcementperiod.seconds, 1);
}

// Without any profile file a participant uses localhost.xml's transport, UDP only (no shared
// memory: see Match.KilledRefereeIsRestartedAndTheScoreIsKept).
TEST(DdsProfiles, WithoutAProfileFileTheTransportIsUdpOnly) {
  ::unsetenv("FASTDDS_DEFAULT_PROFILES_FILE");
  ::unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  foos::bus::Participant p("udp-test");
  const auto& transport = p.get()->get_qos().transport();
  EXPECT_FALSE(transport.use_builtin_transports);
  ASSERT_EQ(transport.user_transports.size(), 1u);
  EXPECT_NE(dynamic_cast<const eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(
                transport.user_transports[0].get()),
            nullptr);
}

TEST(DdsProfiles, MissingOrMalformedProfileFileIsRefusedWithItsPath) {
  const std::string missing = ::testing::TempDir() + "no-such-profile.xml";
  try {
    foos::bus::Participant p("x", missing);
    FAIL() << "a missing profile file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string bad = foos::testing::write_temp_file("bad.xml", "<dds><profiles><participant");
  try {
    foos::bus::Participant p("x", bad);
    FAIL() << "a malformed profile file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
}

}  // namespace

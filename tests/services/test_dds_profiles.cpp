// Every DDS profile shipped in deploy/dds/ is valid Fast DDS XML.
#include <gtest/gtest.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <filesystem>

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

}  // namespace

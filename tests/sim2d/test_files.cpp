// Atomic file writes (config::write_file_atomically): the new content replaces the old at once,
// a failed write leaves the old file and no temporary behind, and the error names the path.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "foos/config/files.h"

namespace foos::config {
namespace {

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string fresh_dir(const std::string& name) {
  const std::string dir =
      ::testing::TempDir() + "foos-files-" + std::to_string(::getpid()) + "/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

size_t entries(const std::string& dir) {
  return static_cast<size_t>(std::distance(std::filesystem::directory_iterator(dir), {}));
}

TEST(AtomicFile, ReplacesTheOldContentWholeInBothModes) {
  const std::string dir = fresh_dir("replace");
  const std::string path = dir + "/state";
  write_file_atomically(path, "first");
  EXPECT_EQ(read(path), "first");
  write_file_atomically(path, std::string(100000, 'x'), Sync::ProcessKillOnly);
  EXPECT_EQ(read(path), std::string(100000, 'x'));
  EXPECT_EQ(entries(dir), 1u);  // no temporary left
  EXPECT_EQ(std::filesystem::status(path).permissions() & std::filesystem::perms::others_read,
            std::filesystem::perms::others_read);
}

TEST(AtomicFile, AFailedWriteLeavesTheOldFileAndNamesThePath) {
  const std::string dir = fresh_dir("fail");
  const std::string path = dir + "/state";
  write_file_atomically(path, "kept");
  // The target is now a folder: rename over it fails after the temporary was written.
  const std::string folder = dir + "/a-folder";
  std::filesystem::create_directories(folder + "/inside");
  try {
    write_file_atomically(folder, "new");
    FAIL() << "wrote over a folder";
  } catch (const FileWriteError& e) {
    EXPECT_NE(std::string(e.what()).find(folder), std::string::npos) << e.what();
  }
  EXPECT_THROW(write_file_atomically(dir + "/missing-folder/state", "x"), FileWriteError);
  EXPECT_EQ(read(path), "kept");
  EXPECT_EQ(entries(dir), 2u);  // the state and the folder: no temporary left
}

}  // namespace
}  // namespace foos::config

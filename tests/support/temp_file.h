// Test files in a folder of the test process's own: ctest runs each test as a process, two at a
// time, and two tests writing the same /tmp/table.yaml read each other's text (seen in a CI run).
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace foos::testing {

// Writes `text` to `name` in this process's folder under the test temp dir; returns the path.
inline std::string write_temp_file(const std::string& name, const std::string& text) {
  const std::string dir = ::testing::TempDir() + "foos-" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace foos::testing

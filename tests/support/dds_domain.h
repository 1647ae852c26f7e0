// A DDS domain of the test's own: tests that start processes on DDS run in parallel (ctest -j,
// and a second checkout's CI on the same host), and two on one domain read each other's samples.
// A domain was once picked from the pid, modulo 200: two running tests met about once in 200
// pairs, and a full suite failed on it (an agent test read a match's opponent's rod commands).
//
// Here a domain is claimed with an exclusive flock on a file per domain under the system's
// temporary folder. The lock belongs to the open file, which this process and the processes it
// starts (they inherit the descriptor) hold until the last of them ends, however it ends: a
// crashed test frees its domain, and one whose children outlive it keeps it until they end too.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace foos::testing {

// Domains 10..229: 0 is a user's cluster's default, and Fast DDS's default port mapping
// (7400 + 250 * domain + offsets) leaves the 16-bit port range above domain 232.
inline constexpr int kFirstTestDomain = 10;
inline constexpr int kTestDomains = 220;

// Claims a domain no other running process holds, starting the search at one picked from the
// pid (so parallel claims rarely try the same files), and returns it. Each call claims another
// one, so that tests run one after the other in one process do not meet their predecessors'
// lingering participants either. Throws when every domain is taken. `dir` holds the lock files
// (another folder only for the tests of this function, which claim many at once).
inline std::filesystem::path test_domain_folder() {
  return std::filesystem::temp_directory_path() / "foos-test-domains";
}
inline int claim_test_domain(const std::filesystem::path& dir = test_domain_folder()) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  std::filesystem::permissions(dir, std::filesystem::perms::all, ec);  // shared by every user
  static int next = static_cast<int>(::getpid());
  for (int i = 0; i < kTestDomains; ++i) {
    const int domain = kFirstTestDomain + (next++ % kTestDomains);
    const std::string path = (dir / std::to_string(domain)).string();
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return domain;  // the descriptor stays open
    ::close(fd);
  }
  throw std::runtime_error("no free DDS test domain in " + dir.string() + " (all " +
                           std::to_string(kTestDomains) + " are held by running processes)");
}

// Claims a domain and names it in FOOS_DOMAIN, which the bus and every process started after
// read.
inline int use_claimed_domain() {
  const int domain = claim_test_domain();
  ::setenv("FOOS_DOMAIN", std::to_string(domain).c_str(), 1);
  return domain;
}

}  // namespace foos::testing

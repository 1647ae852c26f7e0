// The test domains: claimed, so that two running tests never share one.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <set>

#include "dds_domain.h"

namespace foos::testing {
namespace {

// On a folder of their own: these tests claim every domain, which would starve the process
// tests running beside them.
class TestDomain : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "foos-test-domains-" + std::to_string(::getpid());
    std::filesystem::remove_all(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(TestDomain, EachClaimIsAnotherDomainInTheRange) {
  std::set<int> claimed;
  for (int i = 0; i < 5; ++i) {
    const int d = claim_test_domain(dir_);
    EXPECT_GE(d, kFirstTestDomain);
    EXPECT_LT(d, kFirstTestDomain + kTestDomains);
    EXPECT_TRUE(claimed.insert(d).second) << d << " claimed twice";
  }
}

// Another process cannot claim what this one holds.
TEST_F(TestDomain, AHeldDomainIsNotClaimedByAnotherProcess) {
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const int mine = claim_test_domain(dir_);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // A child inherits the descriptors, and with them the lock: it must close them to be a
    // stranger. Claiming every domain but one from a stranger finds all but the parent's.
    for (int fd = 3; fd < 1024; ++fd)
      if (fd != pipe_fds[1]) ::close(fd);
    int got_mine = 0, held = 0;
    for (int i = 0; i < kTestDomains; ++i) {
      try {
        got_mine += claim_test_domain(dir_) == mine;
      } catch (const std::exception&) {
        ++held;
      }
    }
    const char report[2] = {static_cast<char>(got_mine), static_cast<char>(held)};
    (void)!::write(pipe_fds[1], report, 2);
    ::_exit(0);
  }
  ::close(pipe_fds[1]);
  char report[2] = {9, 9};
  ASSERT_EQ(::read(pipe_fds[0], report, 2), 2);
  ::close(pipe_fds[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_EQ(report[0], 0) << "a stranger claimed this process's domain " << mine;
  EXPECT_GE(report[1], 1) << "a stranger claimed every domain, the held one too";
}

// The domain of a process that ended (here by _exit, as a crash would) is free again.
TEST_F(TestDomain, ADomainIsFreeAgainWhenItsProcessEnds) {
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const int d = claim_test_domain(dir_);
    (void)!::write(pipe_fds[1], &d, sizeof d);
    ::_exit(0);
  }
  ::close(pipe_fds[1]);
  int theirs = -1;
  ASSERT_EQ(::read(pipe_fds[0], &theirs, sizeof theirs), static_cast<ssize_t>(sizeof theirs));
  ::close(pipe_fds[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  // Claim until theirs comes round (each claim walks on from the last).
  bool got = false;
  for (int i = 0; i < kTestDomains && !got; ++i) got = claim_test_domain(dir_) == theirs;
  EXPECT_TRUE(got) << "domain " << theirs << " stayed held after its process ended";
}

}  // namespace
}  // namespace foos::testing

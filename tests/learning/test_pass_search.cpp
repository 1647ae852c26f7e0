// pass_search, the forward pass's open-loop pass finder: one decision against the settled
// tracker (the diagonal kick gets past it at 0.65 rotary power, nothing at 0.5), and its
// refusals of bad arguments, each named.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <string>

namespace {

int run(const std::string& args, std::string* output) {
  FILE* p = popen((std::string(FOOS_BIN_DIR) + "/pass_search " + args + " 2>&1").c_str(), "r");
  char buf[512];
  while (p && fgets(buf, sizeof buf, p)) *output += buf;
  const int status = p ? pclose(p) : -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(PassSearch, FindsTheDiagonalKickPastTheTrackerOnlyWhenFastEnough) {
  std::string fast, half;
  ASSERT_EQ(run("--length 1 --starts 2 --power 0.65", &fast), 0) << fast;
  EXPECT_NE(fast.find("9 sequences of 1 decisions"), std::string::npos) << fast;
  EXPECT_NE(fast.find("past the opponent in 2 of 2 starts: 1 sequences"), std::string::npos)
      << fast;
  EXPECT_NE(fast.find("  ++   passed 2, blocked 0"), std::string::npos) << fast;
  ASSERT_EQ(run("--length 1 --starts 2 --power 0.5", &half), 0) << half;
  EXPECT_NE(half.find("past the opponent in 0 of 2 starts: 9 sequences"), std::string::npos)
      << half;
}

TEST(PassSearch, RefusesBadArgumentsByName) {
  for (const auto& [args, says] : {std::pair<std::string, std::string>{"--power 1.5", "1.5"},
                                   {"--power x", "--power: not a number"},
                                   {"--length 9", "--length must be"},
                                   {"--opponent nobody", "nobody"},
                                   {"--starts", "missing value after --starts"},
                                   {"--bogus 1", "unknown argument --bogus"}}) {
    std::string out;
    EXPECT_EQ(run(args, &out), 2) << args << ": " << out;
    EXPECT_NE(out.find(says), std::string::npos) << args << ": " << out;
  }
}

}  // namespace

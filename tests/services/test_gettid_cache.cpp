// The gettid cache (foos/bus/gettid_cache.h): syscall(SYS_gettid) gives each thread its own id,
// the same as the kernel's, in threads and in a forked child; other system calls pass through
// with their result and errno; and Fast DDS's own calls reach it (a sample through a reliable
// reader makes it answer).
#include <gtest/gtest.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <thread>

#include "child_process.h"
#include "foos/bus/bus.h"
#include "foos/bus/gettid_cache.h"
#include "foosPubSubTypes.h"

namespace foos::bus {
namespace {

long kernel_tid() {
  return gettid();
}  // glibc's own wrapper, not syscall()

TEST(GettidCache, EachThreadGetsItsOwnIdAsTheKernelGivesIt) {
  EXPECT_EQ(syscall(SYS_gettid), kernel_tid());
  EXPECT_EQ(syscall(SYS_gettid), kernel_tid());  // the second from the cache
  long in_thread = 0, kernel_in_thread = 0;
  std::thread t([&] {
    in_thread = syscall(SYS_gettid);
    kernel_in_thread = kernel_tid();
  });
  t.join();
  EXPECT_EQ(in_thread, kernel_in_thread);
  EXPECT_NE(in_thread, kernel_tid());
}

TEST(GettidCache, AForkedChildGetsItsOwnId) {
  const long parent = syscall(SYS_gettid);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(syscall(SYS_gettid) == gettid() && gettid() != parent ? 0 : 1);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(GettidCache, OtherCallsPassThroughWithTheirResultAndErrno) {
  EXPECT_EQ(syscall(SYS_getpid), getpid());
  errno = 0;
  EXPECT_EQ(syscall(SYS_close, -1), -1);
  EXPECT_EQ(errno, EBADF);
  char buf[1];
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  EXPECT_EQ(syscall(SYS_write, fds[1], "x", 1), 1);
  EXPECT_EQ(syscall(SYS_read, fds[0], buf, 1), 1);
  EXPECT_EQ(buf[0], 'x');
  close(fds[0]);
  close(fds[1]);
}

// Fast DDS's reliable reader asks for the thread id as it takes a sample (Debian's build
// checks its locks): the cache must be the one answering, or the interposition failed.
TEST(GettidCache, FastDdsCallsReachIt) {
  testing::use_private_domain();
  Participant p("gettid-cache-test");
  Writer<msg::SimControl, msg::SimControlPubSubType> out(p, "foos/bench/ping");
  std::atomic<int> got{0};
  Participant q("gettid-cache-test-2");
  Reader<msg::SimControl, msg::SimControlPubSubType> in(q, "foos/bench/ping",
                                                        [&](msg::SimControl&&) { ++got; });
  ASSERT_TRUE(out.wait_for_readers(1, std::chrono::seconds(10)));
  const uint64_t before = gettid_cache_hits();
  msg::SimControl m;
  // One at a time (the topic keeps the last 16): each taken before the next is written.
  for (int i = 0; i < 20; ++i) {
    out.write(m);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (got.load() < i + 1 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(got.load(), 20);
  EXPECT_GT(gettid_cache_hits(), before);
}

}  // namespace
}  // namespace foos::bus

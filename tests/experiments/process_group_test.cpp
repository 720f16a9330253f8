// The process group of `asymtre team run` (experiments/process_group.hpp): a wait that times out
// kills and reaps the whole group, so does its destructor, and exit statuses are kept.
#include "asymtre/experiments/process_group.hpp"

#include <unistd.h>

#include <chrono>
#include <vector>

#include <gtest/gtest.h>

#include "tests/experiments/process_probe.hpp"

namespace {

using asymtre::experiments::ProcessGroup;
using asymtre::test::process_exists;

// The fixture's guarantee itself: a group killed at the end of a test leaves nothing behind,
// and a wait that times out kills the group.
TEST(ProcessGroupTest, TimeoutKillsAndReapsTheGroup) {
  ProcessGroup g;
  for (int k = 0; k < 3; ++k) g.spawn({"/bin/sleep", "30"});
  const pid_t first = g.pid(0);
  EXPECT_EQ(g.pgid(), first);
  EXPECT_EQ(::getpgid(g.pid(2)), first);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(g.wait_all(0.2));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  EXPECT_EQ(g.running(), 0u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(ProcessGroup::describe(*g.status(k)), "signal 9");
    EXPECT_FALSE(process_exists(g.pid(k)));
  }
}

TEST(ProcessGroupTest, DestructorKillsWhatStillRuns) {
  std::vector<pid_t> pids;
  {
    ProcessGroup g;
    for (int k = 0; k < 2; ++k) pids.push_back(g.pid(g.spawn({"/bin/sleep", "30"})));
  }
  for (pid_t p : pids) EXPECT_FALSE(process_exists(p));
}

TEST(ProcessGroupTest, ExitStatusesAreKept) {
  ProcessGroup g;
  g.spawn({"/bin/sh", "-c", "exit 3"});
  g.spawn({"/bin/true"});
  ASSERT_TRUE(g.wait_all(10));
  EXPECT_EQ(ProcessGroup::describe(*g.status(0)), "exit 3");
  EXPECT_EQ(ProcessGroup::describe(*g.status(1)), "exit 0");
}

}  // namespace

#include "asymtre/distributed/moment_triggers.hpp"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace asymtre::distributed {
namespace {

TEST(MomentTriggers, TheFirstMarkStrikesImmediateOnesNowAndTheRestLater) {
  MomentTriggers t;
  t.resize(2);
  std::vector<std::string> fired;
  t.add(
      1, Moment::kConfirmed, 0.0, [&] { fired.push_back("death"); }, true);
  t.add(
      1, Moment::kConfirmed, 0.0, [&] { fired.push_back("sensor"); }, false);
  t.add(
      1, Moment::kConfirmed, 0.5, [&] { fired.push_back("late death"); }, true);
  t.add(
      1, Moment::kExecuting, 0.0, [&] { fired.push_back("never"); }, true);
  std::vector<std::pair<Time, std::function<void()>>> later;
  const MomentTriggers::Later defer = [&](Time delay, std::function<void()> fn) { later.emplace_back(delay, std::move(fn)); };
  t.mark(1, Moment::kConfirmed, seconds(2.0), defer);
  EXPECT_EQ(fired, std::vector<std::string>{"death"});
  ASSERT_EQ(later.size(), 2u);
  EXPECT_EQ(later[0].first, 0);
  EXPECT_EQ(later[1].first, seconds(0.5));
  t.mark(1, Moment::kConfirmed, seconds(3.0), defer);  // marked again: nothing more, first time kept
  EXPECT_EQ(later.size(), 2u);
  EXPECT_EQ(t.marked_at(1, Moment::kConfirmed), seconds(2.0));
  EXPECT_EQ(t.marked_at(0, Moment::kConfirmed), kForever);
  EXPECT_EQ(t.marked_at(7, Moment::kConfirmed), kForever);  // not a robot of the table
  EXPECT_EQ(t.not_applied(),
            std::vector<std::string>{"robot 1: fault at during_execution not applied: the robot never reached that moment"});
}

}  // namespace
}  // namespace asymtre::distributed

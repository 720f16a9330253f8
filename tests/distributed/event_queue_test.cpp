#include "asymtre/distributed/event_queue.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "asymtre/core/random.hpp"

namespace asymtre::distributed {
namespace {

TEST(EventQueue, SameTimeEventsRunFirstInFirstOut) {
  EventQueue q;
  std::string order;
  q.schedule_at(5, [&] { order += 'a'; });
  q.schedule_at(3, [&] { order += 'b'; });
  q.schedule_at(5, [&] { order += 'c'; });
  q.schedule_at(5, [&] { order += 'd'; });
  q.schedule_at(3, [&] { order += 'e'; });
  EXPECT_EQ(q.run().reason, StopReason::kQuiet);
  EXPECT_EQ(order, "beacd");
  EXPECT_EQ(q.now(), 5);
  EXPECT_EQ(q.executed(), 5u);
}

TEST(EventQueue, EventsScheduledDuringAnEventAtTheSameTimeRunAfterEarlierOnes) {
  EventQueue q;
  std::string order;
  q.schedule_at(1, [&] {
    order += 'a';
    q.schedule_in(0, [&] { order += 'x'; });
  });
  q.schedule_at(1, [&] { order += 'b'; });
  q.run();
  EXPECT_EQ(order, "abx");
}

TEST(EventQueue, CancelSemantics) {
  EventQueue q;
  int ran = 0;
  const EventId a = q.schedule_at(10, [&] { ++ran; });
  const EventId b = q.schedule_at(20, [&] { ++ran; });
  EXPECT_TRUE(q.is_pending(a));
  EXPECT_EQ(q.pending(), 2u);
  EXPECT_TRUE(q.cancel(a));
  EXPECT_FALSE(q.is_pending(a));
  EXPECT_FALSE(q.cancel(a)) << "cancelling twice is a no-op";
  EXPECT_EQ(q.pending(), 1u);
  q.run();
  EXPECT_EQ(ran, 1);
  EXPECT_FALSE(q.is_pending(b));
  EXPECT_FALSE(q.cancel(b)) << "cancelling an executed event is a no-op";
  EXPECT_FALSE(q.cancel(EventId{})) << "default id refers to nothing";
  EXPECT_FALSE(q.cancel(EventId::from_raw(0xdead'beef'0000'0007ULL))) << "forged id is safe";
  EXPECT_EQ(q.executed(), 1u);
}

TEST(EventQueue, StaleIdDoesNotCancelTheEventReusingItsSlot) {
  EventQueue q;
  int ran = 0;
  const EventId old_id = q.schedule_at(1, [] {});
  ASSERT_TRUE(q.cancel(old_id));
  const EventId fresh = q.schedule_at(2, [&] { ++ran; });  // reuses the freed slot
  EXPECT_NE(old_id, fresh);
  EXPECT_FALSE(q.cancel(old_id));
  q.run();
  EXPECT_EQ(ran, 1);
}

TEST(EventQueue, RunningEventCannotCancelItselfButCanCancelOthers) {
  EventQueue q;
  EventId self_id, other;
  bool self_cancel = true, other_ran = false;
  self_id = q.schedule_at(1, [&] {
    self_cancel = q.cancel(self_id);
    EXPECT_TRUE(q.cancel(other));
  });
  other = q.schedule_at(2, [&] { other_ran = true; });
  q.run();
  EXPECT_FALSE(self_cancel);
  EXPECT_FALSE(other_ran);
}

TEST(EventQueue, RunUntilTimeLimitRunsEventsAtTheLimitAndAdvancesTheClock) {
  EventQueue q;
  std::vector<Time> ran;
  for (Time t : {1, 5, 10, 11, 30}) q.schedule_at(t, [&ran, &q] { ran.push_back(q.now()); });
  RunSummary s = q.run({.until = 10});
  EXPECT_EQ(s.reason, StopReason::kTimeLimit);
  EXPECT_EQ(s.events_executed, 3u);
  EXPECT_EQ(s.end_time, 10);
  EXPECT_EQ(ran, (std::vector<Time>{1, 5, 10}));
  s = q.run({.until = 20});
  EXPECT_EQ(s.reason, StopReason::kTimeLimit);
  EXPECT_EQ(q.now(), 20);
  EXPECT_EQ(*q.next_time(), 30);
  s = q.run();
  EXPECT_EQ(s.reason, StopReason::kQuiet);
  EXPECT_EQ(s.end_time, 30);
  EXPECT_EQ(q.executed(), 5u);
}

TEST(EventQueue, RunUntilEventLimitPredicateAndStopRequest) {
  EventQueue q;
  int count = 0;
  for (int i = 0; i < 10; ++i) q.schedule_at(i, [&] { ++count; });
  EXPECT_EQ(q.run({.max_events = 3}).reason, StopReason::kEventLimit);
  EXPECT_EQ(count, 3);
  RunSummary s = q.run({.stop_when = [&] { return count == 6; }});
  EXPECT_EQ(s.reason, StopReason::kPredicate);
  EXPECT_EQ(s.events_executed, 3u);
  q.schedule_at(7, [&] { q.request_stop(); });  // after the time-7 event already queued
  s = q.run();
  EXPECT_EQ(s.reason, StopReason::kRequested);
  EXPECT_EQ(count, 8);
  EXPECT_EQ(q.run().reason, StopReason::kQuiet);
  EXPECT_EQ(count, 10);
}

TEST(EventQueue, ManyCancellationsKeepOrderAfterCompaction) {
  EventQueue q;
  std::vector<int> ran;
  std::vector<EventId> ids;
  for (int i = 0; i < 5000; ++i) ids.push_back(q.schedule_at(i % 50, [&ran, i] { ran.push_back(i); }));
  for (int i = 0; i < 5000; ++i)
    if (i % 3 != 0) {
      EXPECT_TRUE(q.cancel(ids[static_cast<std::size_t>(i)]));
    }
  EXPECT_EQ(q.pending(), 1667u);
  q.run();
  ASSERT_EQ(ran.size(), 1667u);
  for (std::size_t k = 1; k < ran.size(); ++k) {
    const int a = ran[k - 1], b = ran[k];
    EXPECT_TRUE(a % 50 < b % 50 || (a % 50 == b % 50 && a < b)) << a << " before " << b;
  }
}

// A group runs exactly as the same schedule_at calls would, interleaved with other events.
TEST(EventQueue, GroupMatchesIndividualSchedulesInOrder) {
  std::vector<std::string> logs;
  for (int grouped = 0; grouped < 2; ++grouped) {
    EventQueue q;
    std::string log;
    core::Rng draw(9);
    // Each event logs itself and, now and then, schedules a fan-out and a plain event.
    std::function<void(int)> fanout = [&](int depth) {
      const Time base = q.now();
      std::vector<Time> times;
      for (int i = 0; i < 7; ++i) times.push_back(base + static_cast<Time>(draw.below(4)));
      const std::string tag(1, static_cast<char>('a' + depth));
      auto member = [&q, &log, &fanout, &draw, tag, depth](std::uint32_t i) {
        log += tag + std::to_string(i) + "@" + std::to_string(q.now()) + " ";
        if (depth < 3 && draw.below(3) == 0) fanout(depth + 1);
        if (draw.below(4) == 0) q.schedule_in(static_cast<Time>(draw.below(3)), [&log] { log += "p "; });
      };
      if (grouped) {
        q.schedule_group(times, member);
      } else {
        for (std::uint32_t i = 0; i < times.size(); ++i) q.schedule_at(times[i], [member, i] { member(i); });
      }
    };
    q.schedule_at(0, [&] { fanout(0); });
    q.schedule_at(2, [&] { fanout(0); });
    q.run();
    logs.push_back(log);
  }
  EXPECT_FALSE(logs[0].empty());
  EXPECT_EQ(logs[0], logs[1]);
}

TEST(EventQueue, GroupTiesRunByIndexAndMembersCountAsEvents) {
  EventQueue q;
  std::string order;
  q.schedule_at(5, [&] { order += 'x'; });
  const std::vector<Time> times{5, 3, 5, 3};
  q.schedule_group(times, [&](std::uint32_t i) { order += static_cast<char>('0' + i); });
  q.schedule_at(3, [&] { order += 'y'; });
  q.schedule_group({}, [&](std::uint32_t) { order += '!'; });  // empty group: nothing
  EXPECT_EQ(q.pending(), 6u);
  EXPECT_EQ(*q.next_time(), 3);
  EXPECT_EQ(q.run({.max_events = 2}).reason, StopReason::kEventLimit);
  EXPECT_EQ(order, "13");
  EXPECT_EQ(q.pending(), 4u);
  EXPECT_EQ(q.run().events_executed, 4u);
  EXPECT_EQ(order, "13yx02");
  EXPECT_EQ(q.executed(), 6u);
  EXPECT_TRUE(q.empty());
}

TEST(EventQueue, GroupSurvivesCompactionAndReuse) {
  EventQueue q;
  std::vector<EventId> timeouts;
  int members = 0;
  for (int i = 0; i < 3000; ++i) timeouts.push_back(q.schedule_at(100 + i, [] {}));
  const std::vector<Time> times(50, 10);
  q.schedule_group(times, [&](std::uint32_t) { ++members; });
  for (EventId id : timeouts) q.cancel(id);  // triggers compaction
  q.run({.until = 50});
  EXPECT_EQ(members, 50);
  q.schedule_group(std::vector<Time>(3, 60), [&](std::uint32_t) { ++members; });  // reuses the group
  q.run();
  EXPECT_EQ(members, 53);
}

TEST(EventQueue, StepAndNextTime) {
  EventQueue q;
  EXPECT_FALSE(q.next_time());
  EXPECT_FALSE(q.step());
  const EventId a = q.schedule_at(4, [] {});
  q.schedule_at(9, [] {});
  q.cancel(a);
  EXPECT_EQ(*q.next_time(), 9);
  EXPECT_TRUE(q.step());
  EXPECT_EQ(q.now(), 9);
  EXPECT_TRUE(q.empty());
}

}  // namespace
}  // namespace asymtre::distributed

#include "distributed/event_queue.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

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
  EXPECT_EQ(q.run().reason, StopReason::Quiet);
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
  EXPECT_EQ(s.reason, StopReason::TimeLimit);
  EXPECT_EQ(s.events_executed, 3u);
  EXPECT_EQ(s.end_time, 10);
  EXPECT_EQ(ran, (std::vector<Time>{1, 5, 10}));
  s = q.run({.until = 20});
  EXPECT_EQ(s.reason, StopReason::TimeLimit);
  EXPECT_EQ(q.now(), 20);
  EXPECT_EQ(*q.next_time(), 30);
  s = q.run();
  EXPECT_EQ(s.reason, StopReason::Quiet);
  EXPECT_EQ(s.end_time, 30);
  EXPECT_EQ(q.executed(), 5u);
}

TEST(EventQueue, RunUntilEventLimitPredicateAndStopRequest) {
  EventQueue q;
  int count = 0;
  for (int i = 0; i < 10; ++i) q.schedule_at(i, [&] { ++count; });
  EXPECT_EQ(q.run({.max_events = 3}).reason, StopReason::EventLimit);
  EXPECT_EQ(count, 3);
  RunSummary s = q.run({.stop_when = [&] { return count == 6; }});
  EXPECT_EQ(s.reason, StopReason::Predicate);
  EXPECT_EQ(s.events_executed, 3u);
  q.schedule_at(7, [&] { q.request_stop(); });  // after the time-7 event already queued
  s = q.run();
  EXPECT_EQ(s.reason, StopReason::Requested);
  EXPECT_EQ(count, 8);
  EXPECT_EQ(q.run().reason, StopReason::Quiet);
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

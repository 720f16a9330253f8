// Deterministic discrete-event scheduler (in the spirit of ns-3's Simulator/Scheduler).
// Events are ordered by (time, sequence number): events due at the same tick run first-in
// first-out, so a run is a pure function of what was scheduled. Handles stay safe forever:
// querying or cancelling an event that already ran or was cancelled is a no-op.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "asymtre/distributed/runtime.hpp"

namespace asymtre::distributed {

// Handle of a scheduled event: (slot, generation) into the queue's slab. A default-constructed
// id refers to no event. Generations start at 1 and skip 0 on wrap-around, so an id can only be
// confused with a newer event after 2^32 reuses of the same slot.
class EventId {
 public:
  constexpr EventId() = default;
  constexpr bool valid() const { return generation_ != 0; }
  // Lossless 64-bit form, e.g. to hand out as a TimerId (never 0 for a valid id).
  constexpr std::uint64_t raw() const { return (std::uint64_t{slot_} << 32) | generation_; }
  static constexpr EventId from_raw(std::uint64_t raw) {
    return EventId(static_cast<std::uint32_t>(raw >> 32), static_cast<std::uint32_t>(raw));
  }
  friend constexpr bool operator==(EventId, EventId) = default;

 private:
  friend class EventQueue;
  constexpr EventId(std::uint32_t slot, std::uint32_t generation) : slot_(slot), generation_(generation) {}
  std::uint32_t slot_ = 0;
  std::uint32_t generation_ = 0;
};

// When run() must return. Every limit is optional; by default it runs until no event is left.
struct RunLimits {
  // Events due at or before `until` run; then the clock is advanced to `until` (as ns-3's
  // Stop(t)), so a later run() continues from there.
  Time until = kForever;
  // At most this many events in this call.
  std::uint64_t max_events = UINT64_MAX;
  // Checked after every event; run() returns as soon as it yields true.
  std::function<bool()> stop_when = nullptr;
};

// MemoryLimit, WallLimit: set by the simulator (not the queue) when its messages in flight or its
// real running time exceed their budgets.
enum class StopReason { kQuiet, kTimeLimit, kEventLimit, kPredicate, kRequested, kMemoryLimit, kWallLimit };
std::string_view to_string(StopReason reason);

struct RunSummary {
  StopReason reason = StopReason::kQuiet;
  std::uint64_t events_executed = 0;  // in this run() call
  Time end_time = 0;                  // clock when run() returned
};

class EventQueue {
 public:
  EventQueue() = default;
  EventQueue(const EventQueue&) = delete;
  EventQueue& operator=(const EventQueue&) = delete;

  Time now() const { return now_; }

  // Schedules `fn` at absolute time `at` (>= now(); earlier times are a caller bug: asserted in
  // debug builds, clamped to now() otherwise).
  EventId schedule_at(Time at, std::function<void()> fn);
  EventId schedule_in(Time delay, std::function<void()> fn) {
    return schedule_at(delay > kForever - now_ ? kForever : now_ + delay, std::move(fn));
  }

  // Schedules times.size() events sharing one callable: event i runs fn(i) at times[i]. Same
  // order as that many schedule_at calls in index order (the group takes consecutive sequence
  // numbers, so ties run by index), but the whole group holds a single heap entry: a broadcast's
  // fan-out to every receiver keeps the heap small. Members have no handles and cannot be
  // cancelled; each counts as one event in pending(), executed() and RunLimits::max_events.
  void schedule_group(std::span<const Time> times, std::function<void(std::uint32_t)> fn);

  // True when the event is scheduled and has neither run nor been cancelled.
  bool is_pending(EventId id) const;
  // Cancels a pending event; false (no-op) for anything else, including the running event.
  bool cancel(EventId id);

  // Runs the next event, if any. Returns false when the queue is empty.
  bool step();
  RunSummary run(const RunLimits& limits = {});
  // Makes the current run() return after the event that calls it.
  void request_stop() { stop_requested_ = true; }

  // Due time of the next pending event.
  std::optional<Time> next_time();
  std::size_t pending() const { return pending_; }
  bool empty() const { return pending_ == 0; }
  std::uint64_t executed() const { return executed_; }  // over the queue's lifetime

 private:
  struct Entry {
    Time time;
    std::uint64_t seq;
    std::uint32_t slot;
    std::uint32_t generation;
  };
  struct Slot {
    std::function<void()> fn;
    std::uint32_t generation = 1;
    bool pending = false;
  };
  // Entries with generation kGroup index groups_ instead of slots_ (slot generations skip 0).
  static constexpr std::uint32_t kGroup = 0;
  struct Group {
    std::vector<Time> times;           // in run order; capacity kept across reuses
    std::vector<std::uint32_t> order;  // member index of each position; empty = identity
    std::uint32_t next = 0;            // first position not yet run
    std::uint64_t base_seq = 0;        // member i has sequence number base_seq + i
    std::function<void(std::uint32_t)> fn;
    std::uint32_t index(std::uint32_t pos) const { return order.empty() ? pos : order[pos]; }
  };

  void release(std::uint32_t slot);
  void skip_stale();
  void compact();
  void execute_top();
  void execute_group_member(const Entry& e);

  std::vector<Entry> heap_;  // binary min-heap on (time, seq); may hold stale (cancelled) entries
  std::vector<Slot> slots_;
  std::vector<std::uint32_t> free_;
  std::deque<Group> groups_;  // deque: a running group's fn stays put when groups are added
  std::vector<std::uint32_t> free_groups_;
  std::vector<Time> scratch_times_;  // for schedule_group()
  Time now_ = 0;
  std::uint64_t next_seq_ = 0;
  std::uint64_t executed_ = 0;
  std::size_t pending_ = 0;
  std::size_t stale_ = 0;  // cancelled entries still in heap_
  bool stop_requested_ = false;
};

}  // namespace asymtre::distributed

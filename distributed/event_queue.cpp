#include "distributed/event_queue.hpp"

#include <algorithm>
#include <cassert>

namespace asymtre::distributed {

namespace {
// Min-heap order for std::*_heap, which builds max-heaps: "a after b".
struct Later {
  template <class E>
  bool operator()(const E& a, const E& b) const {
    return a.time != b.time ? a.time > b.time : a.seq > b.seq;
  }
};
}  // namespace

std::string_view to_string(StopReason reason) {
  switch (reason) {
    case StopReason::Quiet: return "quiet";
    case StopReason::TimeLimit: return "time_limit";
    case StopReason::EventLimit: return "event_limit";
    case StopReason::Predicate: return "predicate";
    case StopReason::Requested: return "requested";
  }
  return "unknown";
}

EventId EventQueue::schedule_at(Time at, std::function<void()> fn) {
  assert(at >= now_ && "scheduling in the past");
  if (at < now_) at = now_;
  std::uint32_t slot;
  if (!free_.empty()) {
    slot = free_.back();
    free_.pop_back();
  } else {
    slot = static_cast<std::uint32_t>(slots_.size());
    slots_.emplace_back();
  }
  Slot& s = slots_[slot];
  s.fn = std::move(fn);
  s.pending = true;
  heap_.push_back(Entry{at, next_seq_++, slot, s.generation});
  std::push_heap(heap_.begin(), heap_.end(), Later{});
  ++pending_;
  return EventId(slot, s.generation);
}

bool EventQueue::is_pending(EventId id) const {
  return id.valid() && id.slot_ < slots_.size() && slots_[id.slot_].pending &&
         slots_[id.slot_].generation == id.generation_;
}

void EventQueue::release(std::uint32_t slot) {
  Slot& s = slots_[slot];
  s.fn = nullptr;
  s.pending = false;
  if (++s.generation == 0) s.generation = 1;
  free_.push_back(slot);
  --pending_;
}

bool EventQueue::cancel(EventId id) {
  if (!is_pending(id)) return false;
  release(id.slot_);
  ++stale_;
  // Keep cancelled entries from dominating the heap (timeouts are mostly cancelled).
  if (stale_ > 1024 && stale_ > heap_.size() / 2) compact();
  return true;
}

void EventQueue::compact() {
  std::erase_if(heap_, [this](const Entry& e) { return slots_[e.slot].generation != e.generation; });
  std::make_heap(heap_.begin(), heap_.end(), Later{});
  stale_ = 0;
}

void EventQueue::skip_stale() {
  while (!heap_.empty() && slots_[heap_.front().slot].generation != heap_.front().generation) {
    std::pop_heap(heap_.begin(), heap_.end(), Later{});
    heap_.pop_back();
    --stale_;
  }
}

std::optional<Time> EventQueue::next_time() {
  skip_stale();
  if (heap_.empty()) return std::nullopt;
  return heap_.front().time;
}

void EventQueue::execute_top() {
  const Entry e = heap_.front();
  std::pop_heap(heap_.begin(), heap_.end(), Later{});
  heap_.pop_back();
  // Free the slot before running: the callback may schedule (reusing it) or cancel itself
  // (a no-op, since it is no longer pending).
  std::function<void()> fn = std::move(slots_[e.slot].fn);
  release(e.slot);
  now_ = e.time;
  ++executed_;
  fn();
}

bool EventQueue::step() {
  skip_stale();
  if (heap_.empty()) return false;
  execute_top();
  return true;
}

RunSummary EventQueue::run(const RunLimits& limits) {
  RunSummary summary;
  stop_requested_ = false;
  while (true) {
    skip_stale();
    if (heap_.empty()) {
      summary.reason = StopReason::Quiet;
      break;
    }
    if (heap_.front().time > limits.until) {
      if (limits.until > now_) now_ = limits.until;
      summary.reason = StopReason::TimeLimit;
      break;
    }
    if (summary.events_executed >= limits.max_events) {
      summary.reason = StopReason::EventLimit;
      break;
    }
    execute_top();
    ++summary.events_executed;
    if (stop_requested_) {
      summary.reason = StopReason::Requested;
      break;
    }
    if (limits.stop_when && limits.stop_when()) {
      summary.reason = StopReason::Predicate;
      break;
    }
  }
  stop_requested_ = false;
  summary.end_time = now_;
  return summary;
}

}  // namespace asymtre::distributed

#include "asymtre/distributed/event_queue.hpp"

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

// Restores the heap after the front entry was replaced by a later one: one sift-down instead
// of a pop and a push. Sequence numbers are unique, so there are no ties.
template <class E>
void sift_down_front(std::vector<E>& heap) {
  const std::size_t n = heap.size();
  const E x = heap[0];
  std::size_t i = 0;
  while (true) {
    std::size_t c = 2 * i + 1;
    if (c >= n) break;
    if (c + 1 < n && Later{}(heap[c], heap[c + 1])) ++c;
    if (!Later{}(x, heap[c])) break;
    heap[i] = heap[c];
    i = c;
  }
  heap[i] = x;
}
}  // namespace

std::string_view to_string(StopReason reason) {
  switch (reason) {
    case StopReason::kQuiet:
      return "quiet";
    case StopReason::kTimeLimit:
      return "time_limit";
    case StopReason::kEventLimit:
      return "event_limit";
    case StopReason::kPredicate:
      return "predicate";
    case StopReason::kRequested:
      return "requested";
    case StopReason::kMemoryLimit:
      return "memory_limit";
    case StopReason::kWallLimit:
      return "wall_limit";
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

void EventQueue::schedule_group(std::span<const Time> times, std::function<void(std::uint32_t)> fn) {
  if (times.empty()) return;
  assert(times.size() <= UINT32_MAX && "group too large");
  std::uint32_t id;
  if (!free_groups_.empty()) {
    id = free_groups_.back();
    free_groups_.pop_back();
  } else {
    id = static_cast<std::uint32_t>(groups_.size());
    groups_.emplace_back();
  }
  Group& g = groups_[id];
  g.times.clear();
  g.order.clear();
  // Callers that pass times in order (the simulator does) need no permutation.
  bool sorted = true;
  for (std::size_t i = 0; i < times.size(); ++i) {
    Time at = times[i];
    assert(at >= now_ && "scheduling in the past");
    if (at < now_) at = now_;
    if (!g.times.empty() && at < g.times.back()) sorted = false;
    g.times.push_back(at);
  }
  if (!sorted) {
    for (std::uint32_t i = 0; i < g.times.size(); ++i) g.order.push_back(i);
    std::sort(g.order.begin(), g.order.end(),
              [&g](std::uint32_t a, std::uint32_t b) { return g.times[a] != g.times[b] ? g.times[a] < g.times[b] : a < b; });
    scratch_times_.clear();
    for (std::uint32_t i : g.order) scratch_times_.push_back(g.times[i]);
    g.times.swap(scratch_times_);
  }
  g.next = 0;
  g.base_seq = next_seq_;
  next_seq_ += times.size();
  g.fn = std::move(fn);
  heap_.push_back(Entry{g.times.front(), g.base_seq + g.index(0), id, kGroup});
  std::push_heap(heap_.begin(), heap_.end(), Later{});
  pending_ += times.size();
}

bool EventQueue::is_pending(EventId id) const {
  return id.valid() && id.slot_ < slots_.size() && slots_[id.slot_].pending && slots_[id.slot_].generation == id.generation_;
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
  std::erase_if(heap_, [this](const Entry& e) { return e.generation != kGroup && slots_[e.slot].generation != e.generation; });
  std::make_heap(heap_.begin(), heap_.end(), Later{});
  stale_ = 0;
}

void EventQueue::skip_stale() {
  // With no cancelled entry left in the heap the top is live: skip the look at its slot.
  while (stale_ != 0 && !heap_.empty() && heap_.front().generation != kGroup &&
         slots_[heap_.front().slot].generation != heap_.front().generation) {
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
  if (e.generation == kGroup) {
    execute_group_member(e);
    return;
  }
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

void EventQueue::execute_group_member(const Entry& e) {
  Group& g = groups_[e.slot];
  const auto index = static_cast<std::uint32_t>(e.seq - g.base_seq);
  ++g.next;
  now_ = e.time;
  ++executed_;
  --pending_;
  if (g.next < g.times.size()) {
    // The group's next member takes its heap entry; the group stays alive while fn runs.
    heap_.front() = Entry{g.times[g.next], g.base_seq + g.index(g.next), e.slot, kGroup};
    // A member due at the same tick stays on top (sequence numbers within a group are
    // consecutive, so nothing else sorts between): a broadcast's same-time fan-out needs no sift.
    if (g.times[g.next] != e.time || !g.order.empty()) sift_down_front(heap_);
    g.fn(index);
    return;
  }
  std::pop_heap(heap_.begin(), heap_.end(), Later{});
  heap_.pop_back();
  // Last member: free the group first (fn may schedule groups that reuse it).
  std::function<void(std::uint32_t)> fn = std::move(g.fn);
  g.fn = nullptr;
  free_groups_.push_back(e.slot);
  fn(index);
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
      summary.reason = StopReason::kQuiet;
      break;
    }
    if (heap_.front().time > limits.until) {
      if (limits.until > now_) now_ = limits.until;
      summary.reason = StopReason::kTimeLimit;
      break;
    }
    if (summary.events_executed >= limits.max_events) {
      summary.reason = StopReason::kEventLimit;
      break;
    }
    execute_top();
    ++summary.events_executed;
    if (stop_requested_) {
      summary.reason = StopReason::kRequested;
      break;
    }
    if (limits.stop_when && limits.stop_when()) {
      summary.reason = StopReason::kPredicate;
      break;
    }
  }
  stop_requested_ = false;
  summary.end_time = now_;
  return summary;
}

}  // namespace asymtre::distributed

#include "asymtre/distributed/execution.hpp"

#include <algorithm>
#include <cmath>

namespace asymtre::distributed {

std::string ExecutionOptions::validate() const {
  constexpr double kMax = 1e6;
  auto bad = [](double v, double lo) { return !std::isfinite(v) || v < lo || v > kMax; };
  if (bad(period, 1e-3)) return "execution.period: must be in [0.001, 1000000] seconds";
  if (bad(detection_timeout, 1e-3)) return "execution.detection_timeout: must be in [0.001, 1000000] seconds";
  if (detection_timeout <= period)
    return "execution.detection_timeout: must be longer than the period (every stream message would be late)";
  if (bad(duration, 0.0)) return "execution.duration: must be in [0, 1000000] seconds";
  return {};
}

StreamSender::StreamSender(const ExecutionOptions& options, Emit emit)
    : options_(options), period_(seconds(options.period)), emit_(std::move(emit)) {}

void StreamSender::attach(Runtime& rt) {
  rt_ = &rt;
  end_ = options_.end_on(rt);
  receivers_.clear();
  timer_ = kNoTimer;  // the runtime dropped it with the robot, or it never existed
}

void StreamSender::add(RobotId receiver) {
  if (!rt_ || rt_->now() >= end_) return;
  if (!receivers_.emplace(receiver, 0).second) return;
  ++sent_;
  emit_(receiver);
  arm();
}

void StreamSender::remove(RobotId receiver) {
  receivers_.erase(receiver);
  if (receivers_.empty() && timer_ != kNoTimer) {
    rt_->cancel(timer_);
    timer_ = kNoTimer;
  }
}

void StreamSender::ack(RobotId receiver) {
  if (!rt_ || !receivers_.count(receiver) || rt_->now() >= end_) return;
  ++sent_;
  emit_(receiver);
}

void StreamSender::clear() {
  receivers_.clear();
  if (rt_ && timer_ != kNoTimer) rt_->cancel(timer_);
  timer_ = kNoTimer;
}

void StreamSender::arm() {
  if (timer_ != kNoTimer || receivers_.empty()) return;
  if (rt_->now() + period_ >= end_) return;  // the mission is over before the next one
  timer_ = rt_->schedule(period_, [this] { tick(); });
}

void StreamSender::tick() {
  timer_ = kNoTimer;
  // emit_ may change the receivers (a protocol reacting to its own send): iterate over a copy.
  const auto now_serving = receivers_;
  for (const auto& [r, _] : now_serving) {
    if (!receivers_.count(r)) continue;
    ++sent_;
    emit_(r);
  }
  arm();
}

StreamMonitor::StreamMonitor(const ExecutionOptions& options, Silent on_silent)
    : options_(options), timeout_(seconds(options.detection_timeout)), on_silent_(std::move(on_silent)) {}

const StreamMonitor::Watch* StreamMonitor::watch(RobotId provider) const {
  if (provider < 0 || static_cast<std::size_t>(provider) >= watched_.size()) return nullptr;
  const Watch& w = watched_[static_cast<std::size_t>(provider)];
  return w.last >= 0 ? &w : nullptr;
}

void StreamMonitor::drop_all() {
  if (active_ != 0) std::fill(watched_.begin(), watched_.end(), Watch{});
  active_ = 0;
}

void StreamMonitor::attach(Runtime& rt) {
  // A timer of a previous life was dropped with the robot (cancelling it is a no-op then); one of
  // this life must not fire on the new watches' behalf.
  if (rt_ == &rt && timer_ != kNoTimer) rt_->cancel(timer_);
  rt_ = &rt;
  end_ = options_.end_on(rt);
  timer_ = kNoTimer;
  drop_all();
}

void StreamMonitor::expect(RobotId provider) { expect(provider, timeout_); }

void StreamMonitor::expect(RobotId provider, Time timeout) {
  if (!rt_ || provider < 0 || rt_->now() >= end_ || expecting(provider)) return;
  if (static_cast<std::size_t>(provider) >= watched_.size()) watched_.resize(static_cast<std::size_t>(provider) + 1);
  Watch& w = watched_[static_cast<std::size_t>(provider)];
  w.last = rt_->now();
  w.due = w.last + timeout;
  ++active_;
  arm(w.due);
}

bool StreamMonitor::heard(RobotId provider) {
  if (provider < 0 || static_cast<std::size_t>(provider) >= watched_.size()) return false;
  if (watched_[static_cast<std::size_t>(provider)].last < 0) return false;
  // A deadline falling on this very tick: the silence is reported first (a message arriving
  // exactly at last heard + timeout is late), whichever of the timer and this message the
  // queue holds first; a timer per watch, armed long before the message was sent, always ran
  // first.
  if (timer_ != kNoTimer && armed_at_ <= rt_->now()) {
    rt_->cancel(timer_);
    fire();
  }
  Watch& w = watched_[static_cast<std::size_t>(provider)];
  if (w.last < 0) return false;
  w.last = rt_->now();
  w.due = w.last + timeout_;  // later than before: the armed timer fires early and re-arms
  return true;
}

void StreamMonitor::forget(RobotId provider) {
  if (!expecting(provider)) return;
  watched_[static_cast<std::size_t>(provider)] = Watch{};
  if (--active_ == 0 && timer_ != kNoTimer) {
    rt_->cancel(timer_);
    timer_ = kNoTimer;
  }
}

void StreamMonitor::clear() {
  if (rt_ && timer_ != kNoTimer) rt_->cancel(timer_);
  timer_ = kNoTimer;
  drop_all();
}

std::optional<Time> StreamMonitor::last_heard(RobotId provider) const {
  const Watch* w = watch(provider);
  if (!w) return std::nullopt;
  return w->last;
}

void StreamMonitor::arm(Time due) {
  const Time now = rt_->now();
  if (due < now) due = now;
  if (timer_ != kNoTimer) {
    if (armed_at_ <= due) return;  // fires first and re-arms then
    rt_->cancel(timer_);
  }
  armed_at_ = due;
  timer_ = rt_->schedule(due - now, [this] { fire(); });
}

void StreamMonitor::fire() {
  timer_ = kNoTimer;
  const Time now = rt_->now();
  if (now >= end_) {  // the mission is over: silence is expected now
    drop_all();
    return;
  }
  // Due watches in deadline order (ties by id), each reported once.
  std::vector<std::pair<Time, RobotId>> due;
  for (std::size_t p = 0; p < watched_.size(); ++p) {
    const Watch& w = watched_[p];
    if (w.last >= 0 && w.due <= now) due.emplace_back(w.due, static_cast<RobotId>(p));
  }
  std::sort(due.begin(), due.end());
  for (const auto& [at, p] : due) {
    Watch& w = watched_[static_cast<std::size_t>(p)];
    if (w.last < 0 || w.due > now) continue;  // an earlier callback forgot or renewed it
    w = Watch{};
    --active_;
    ++detections_;
    on_silent_(p);  // may expect, hear or forget others (or p again)
  }
  if (active_ == 0) return;
  Time next = kForever;
  for (const Watch& w : watched_)
    if (w.last >= 0) next = std::min(next, w.due);
  arm(next);
}

}  // namespace asymtre::distributed

#include "asymtre/distributed/execution.hpp"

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
  receivers_.clear();
  timer_ = kNoTimer;  // the runtime dropped it with the robot, or it never existed
}

void StreamSender::add(RobotId receiver) {
  if (!rt_ || rt_->now() >= options_.end()) return;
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
  if (!rt_ || !receivers_.count(receiver) || rt_->now() >= options_.end()) return;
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
  if (rt_->now() + period_ >= options_.end()) return;  // the mission is over before the next one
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

void StreamMonitor::attach(Runtime& rt) {
  rt_ = &rt;
  watched_.clear();
}

void StreamMonitor::expect(RobotId provider) { expect(provider, timeout_); }

void StreamMonitor::expect(RobotId provider, Time timeout) {
  if (!rt_ || rt_->now() >= options_.end() || watched_.count(provider)) return;
  Watch& w = watched_[provider];
  w.last = rt_->now();
  w.timeout = timeout;
  w.timer = rt_->schedule(timeout, [this, provider] { check(provider); });
}

bool StreamMonitor::heard(RobotId provider) {
  const auto it = watched_.find(provider);
  if (it == watched_.end()) return false;
  it->second.last = rt_->now();
  it->second.timeout = timeout_;
  return true;
}

void StreamMonitor::forget(RobotId provider) {
  const auto it = watched_.find(provider);
  if (it == watched_.end()) return;
  rt_->cancel(it->second.timer);
  watched_.erase(it);
}

void StreamMonitor::clear() {
  if (rt_)
    for (const auto& [p, w] : watched_) rt_->cancel(w.timer);
  watched_.clear();
}

std::optional<Time> StreamMonitor::last_heard(RobotId provider) const {
  const auto it = watched_.find(provider);
  if (it == watched_.end()) return std::nullopt;
  return it->second.last;
}

void StreamMonitor::check(RobotId provider) {
  const auto it = watched_.find(provider);
  if (it == watched_.end()) return;
  it->second.timer = kNoTimer;
  const Time now = rt_->now();
  if (now >= options_.end()) {  // the mission is over: silence is expected now
    watched_.erase(it);
    return;
  }
  const Time due = it->second.last + it->second.timeout;
  if (due > now) {
    it->second.timer = rt_->schedule(due - now, [this, provider] { check(provider); });
    return;
  }
  watched_.erase(it);
  ++detections_;
  on_silent_(provider);
}

}  // namespace asymtre::distributed

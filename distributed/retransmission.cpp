#include "asymtre/distributed/retransmission.hpp"

#include <cmath>

#include "asymtre/core/scenario_io.hpp"

namespace asymtre::distributed {

namespace {
std::string number_text(double v) { return nlohmann::json(v).dump(); }  // shortest round trip, "null" for NaN
}  // namespace

std::string RetransmissionPolicy::validate(const std::string& path) const {
  if (count < 0 || count > kMaxCount)
    return path + ".count: must be in [0, " + std::to_string(kMaxCount) + "], got " + std::to_string(count);
  if (!std::isfinite(interval) || interval < kMinInterval || interval > kMaxInterval)
    return path + ".interval: must be in [0.001, 1e6] seconds, got " +
           (std::isfinite(interval) ? number_text(interval) : "a non-finite number");
  return "";
}

nlohmann::json RetransmissionPolicy::to_json() const { return {{"count", count}, {"interval", interval}, {"acknowledged", acknowledged}}; }

RetransmissionPolicy parse_retransmission(const nlohmann::json& j, const std::string& path, const RetransmissionPolicy& defaults) {
  if (!j.is_object()) throw core::InputError(path + ": must be an object {count, interval, acknowledged}");
  RetransmissionPolicy p = defaults;
  for (const auto& [key, value] : j.items()) {
    const std::string at = path + "." + key;
    if (key == "count") {
      if (!value.is_number_integer()) throw core::InputError(at + ": must be an integer");
      const auto c = value.get<std::int64_t>();
      if (c < 0 || c > RetransmissionPolicy::kMaxCount)
        throw core::InputError(at + ": must be in [0, " + std::to_string(RetransmissionPolicy::kMaxCount) + "], got " + value.dump());
      p.count = static_cast<int>(c);
    } else if (key == "interval") {
      if (!value.is_number()) throw core::InputError(at + ": must be a number of seconds");
      p.interval = value.get<double>();
    } else if (key == "acknowledged") {
      if (!value.is_boolean()) throw core::InputError(at + ": must be true or false");
      p.acknowledged = value.get<bool>();
    } else {
      throw core::InputError(path + ": unknown key \"" + key.substr(0, 60) + "\" (count, interval, acknowledged)");
    }
  }
  if (auto e = p.validate(path); !e.empty()) throw core::InputError(e);
  return p;
}

void Retransmitter::start(Runtime& rt, const RetransmissionPolicy& policy, Send send, Satisfied satisfied) {
  stop();
  rt_ = &rt;
  policy_ = policy;
  send_ = std::move(send);
  satisfied_ = std::move(satisfied);
  left_ = policy.count;
  attempt_ = 0;
  send_(0);
  arm();
}

void Retransmitter::stop() {
  if (rt_ && timer_ != kNoTimer) rt_->cancel(timer_);
  timer_ = kNoTimer;
  left_ = 0;
}

void Retransmitter::arm() {
  if (left_ <= 0) {
    timer_ = kNoTimer;
    return;
  }
  timer_ = rt_->schedule(seconds(policy_.interval), [this] {
    timer_ = kNoTimer;
    if (policy_.acknowledged && satisfied_ && satisfied_()) {
      left_ = 0;
      return;
    }
    --left_;
    ++retransmissions_;
    send_(++attempt_);
    arm();
  });
}

}  // namespace asymtre::distributed

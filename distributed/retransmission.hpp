// One retransmission policy for every protocol (DESIGN §4a: the same reliability
// budget for every method of a comparison). A message that matters (a capability, a plan, a
// request) is sent once and then resent up to `count` times, `interval` seconds apart:
//  - acknowledged: the receiver(s) acknowledge; resending stops as soon as the sender's
//    "satisfied" condition holds (every expected acknowledgement came in);
//  - not acknowledged: no acknowledgements are sent; the copies go out blindly (1 + count in
//    all), whatever happens to them.
// The policy is data (printed in every result as stats.retransmission); Retransmitter is the
// timer-driven sender that applies it on a Runtime, counting what it resent.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "asymtre/distributed/runtime.hpp"

namespace asymtre::distributed {

struct RetransmissionPolicy {
  int count = 20;            // resends after the first send, at most (0: send once)
  double interval = 0.05;    // seconds between two sends of the same message
  bool acknowledged = true;  // receivers acknowledge, and an acknowledged message is not resent

  static constexpr int kMaxCount = 1000;
  static constexpr double kMinInterval = 1e-3;  // below 1 ms a resend loop is an event storm
  static constexpr double kMaxInterval = 1e6;

  // The historical defaults: central (20 resends 50 ms apart, acknowledged) and replicated
  // (one unacknowledged broadcast).
  static RetransmissionPolicy central_default() { return {20, 0.05, true}; }
  static RetransmissionPolicy replicated_default() { return {0, 0.05, false}; }

  // Empty when valid, else "PATH.field: problem" (path e.g. "retransmission" or
  // "points[2].retransmission").
  std::string validate(const std::string& path = "retransmission") const;
  // Seconds from the first send to the last possible resend.
  double span() const { return count * interval; }
  nlohmann::json to_json() const;  // {"count", "interval", "acknowledged"}
  friend bool operator==(const RetransmissionPolicy&, const RetransmissionPolicy&) = default;
};

// Reads {"count", "interval", "acknowledged"} (each optional, defaults from `defaults`); throws
// core::InputError "PATH.key: problem" for unknown keys, wrong types and out-of-range values.
RetransmissionPolicy parse_retransmission(const nlohmann::json& j, const std::string& path, const RetransmissionPolicy& defaults = {});

// Sends a message under a policy: start() sends at once and schedules the resends; each resend
// first asks `satisfied` (acknowledged policies only: true stops the resending for good). Lives
// in an agent; its timer dies with the robot (Runtime semantics), so a dead robot resends
// nothing. Restarting (a newer message of the same stream) cancels the old resends.
class Retransmitter {
 public:
  using Send = std::function<void(int attempt)>;  // attempt 0 = the first send, then 1..count
  using Satisfied = std::function<bool()>;

  // Sends now (send(0)), then up to policy.count more times, policy.interval apart.
  void start(Runtime& rt, const RetransmissionPolicy& policy, Send send, Satisfied satisfied = nullptr);
  // Stops any pending resend (e.g. the acknowledgement came in, or the message is obsolete).
  void stop();
  bool active() const { return timer_ != kNoTimer; }
  // Resends made so far by this sender (over all its messages).
  std::uint64_t retransmissions() const { return retransmissions_; }

 private:
  void arm();

  Runtime* rt_ = nullptr;
  RetransmissionPolicy policy_;
  Send send_;
  Satisfied satisfied_;
  int left_ = 0, attempt_ = 0;
  TimerId timer_ = kNoTimer;
  std::uint64_t retransmissions_ = 0;
};

}  // namespace asymtre::distributed

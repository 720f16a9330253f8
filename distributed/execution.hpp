// The execution phase every protocol can share: after the negotiation, a helper
// streams the information it provides to each of its receivers every `period`; a receiver that
// hears nothing from a provider for `detection_timeout` gives it up (the protocol then
// re-negotiates: the paper's "activation of the negotiation process among a coalition or the
// whole team"). The mission ends `duration` after the robot's own mission start
// (Runtime::mission_start): streams and monitors stop there, so a run with the execution phase
// on stays bounded.
//
// The component knows nothing about message formats: StreamSender calls the protocol back to
// send one stream message to one receiver, and the protocol calls StreamMonitor::heard() when
// one arrives. Both run on the Runtime's timers only (no clock of their own), so they are as
// deterministic as the agent that owns them. Timers die with the robot: call attach() again from
// start()/on_revive() (it forgets everything).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "asymtre/distributed/runtime.hpp"

namespace asymtre::distributed {

struct ExecutionOptions {
  bool enabled = false;            // false: negotiation only (the paper's experiments)
  double period = 0.5;             // seconds between two stream messages to one receiver
  double detection_timeout = 1.5;  // seconds of silence before a receiver gives its provider up
  double duration = 20.0;          // seconds from the robot's mission start to the mission end

  std::string validate() const;                   // empty when valid, else "execution.field: problem"
  Time end() const { return seconds(duration); }  // after the mission start
  // The mission end on `rt`'s own clock.
  Time end_on(const Runtime& rt) const { return rt.mission_start() + end(); }
};

// Helper side: one timer for all receivers; a receiver added gets its first message at once
// (the stream is the acknowledgement of its confirmation), then one every period.
class StreamSender {
 public:
  using Emit = std::function<void(RobotId receiver)>;  // send one stream message to `receiver`
  StreamSender(const ExecutionOptions& options, Emit emit);

  void attach(Runtime& rt);    // forgets every receiver (after start or revival)
  void add(RobotId receiver);  // starts (or keeps) streaming to it; nothing after the mission end
  void remove(RobotId receiver);
  void clear();
  // One message to `receiver` now, out of period (it confirmed again: the answer is the stream).
  void ack(RobotId receiver);
  bool streams_to(RobotId receiver) const { return receivers_.count(receiver) != 0; }
  std::size_t size() const { return receivers_.size(); }
  std::uint64_t sent() const { return sent_; }  // stream messages emitted over its lifetime

 private:
  void tick();
  void arm();

  ExecutionOptions options_;
  Time period_ = 0;
  Time end_ = 0;  // the mission end on the robot's clock (set by attach)
  Emit emit_;
  Runtime* rt_ = nullptr;
  std::map<RobotId, char> receivers_;
  TimerId timer_ = kNoTimer;
  std::uint64_t sent_ = 0;
};

// Receiver side: per expected provider, the time it was last heard; silence for the detection
// timeout calls `on_silent(provider)` once (the provider is forgotten first, so the callback may
// expect it again), at exactly last heard + timeout. One timer for all providers, armed at the
// earliest deadline and re-armed when it fires early; heard() is one store into a table indexed
// by provider id (robot ids, >= 0). Each firing scans the table: O(n), about once per
// (timeout - period) per robot when everyone streams. (One timer per provider, re-armed every
// timeout, and a map lookup per message were n^2 timer events per timeout and most of the time
// of replicated at 1000 robots, where every robot watches every other.)
class StreamMonitor {
 public:
  using Silent = std::function<void(RobotId provider)>;
  StreamMonitor(const ExecutionOptions& options, Silent on_silent);

  void attach(Runtime& rt);       // forgets every provider
  void expect(RobotId provider);  // the clock starts now (kept if already expected)
  // The same with its own timeout for this watch (e.g. a shorter second chance after a probe);
  // the next heard() brings it back to the default timeout.
  void expect(RobotId provider, Time timeout);
  bool heard(RobotId provider);  // resets its clock; false when it is not expected
  void forget(RobotId provider);
  void clear();
  bool expecting(RobotId provider) const { return watch(provider) != nullptr; }
  std::optional<Time> last_heard(RobotId provider) const;
  std::uint64_t detections() const { return detections_; }  // silences reported over its lifetime

 private:
  struct Watch {
    Time last = -1;  // < 0: not expected
    Time due = 0;    // last + its timeout
  };
  const Watch* watch(RobotId provider) const;
  void drop_all();
  void arm(Time due);
  void fire();

  ExecutionOptions options_;
  Time timeout_ = 0;
  Time end_ = 0;  // the mission end on the robot's clock (set by attach)
  Silent on_silent_;
  Runtime* rt_ = nullptr;
  std::vector<Watch> watched_;  // by provider id
  std::size_t active_ = 0;      // watches in use
  TimerId timer_ = kNoTimer;
  Time armed_at_ = 0;
  std::uint64_t detections_ = 0;
};

}  // namespace asymtre::distributed

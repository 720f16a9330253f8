// The runtime interface protocol agents are written against. An agent is a state machine that
// only sees its own clock, its own id, a message pipe, timers and a way to charge computation;
// it never sees the transport. Runtimes implement it: the deterministic simulator
// (simulator.hpp), the in-process real-time runtime (realtime_runtime.hpp) and the DDS runtime
// (dds_runtime.hpp, one OS process per robot). The same agent code runs on all of them; nothing here is
// a hint for one runtime (paper/MODEL.md, "The runtime interface").
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <vector>

#include "asymtre/core/fault_schedule.hpp"
#include "asymtre/core/random.hpp"

namespace asymtre::distributed {

// Integer time ticks; 1 tick = 1 microsecond. Integers keep event ordering exact and traces
// byte-identical across platforms (no floating-point time comparisons).
using Time = std::int64_t;
inline constexpr Time kTicksPerSecond = 1'000'000;
inline constexpr Time kForever = std::numeric_limits<Time>::max();

// Seconds -> ticks, rounded to the nearest tick (paper timeouts such as 0.75 s are exact).
// Saturates: anything at or beyond ~292 000 years is kForever (never a wrapped negative delay),
// negative values and NaN are 0 (callers validate their inputs; this only keeps time sane).
inline Time seconds(double s) {
  const double ticks = s * static_cast<double>(kTicksPerSecond);
  if (!(ticks > 0.0)) return 0;
  if (ticks >= 9.2e18) return kForever;
  return static_cast<Time>(std::llround(ticks));
}
inline constexpr Time microseconds(std::int64_t us) { return us; }
inline constexpr Time milliseconds(std::int64_t ms) { return ms * 1000; }
inline constexpr double to_seconds(Time t) { return static_cast<double>(t) / static_cast<double>(kTicksPerSecond); }

// Robots are numbered 0..n-1 inside a runtime; kBroadcast stands for "everyone" in traces.
using RobotId = int;
inline constexpr RobotId kBroadcast = -1;

// Opaque timer handle of one runtime. The default value (kNoTimer) is never returned by
// schedule(), so it can mean "no timer".
class TimerId {
 public:
  constexpr TimerId() = default;
  constexpr explicit TimerId(std::uint64_t value) : value_(value) {}
  // The runtime's own number for it (only the runtime that issued it can read it).
  constexpr std::uint64_t value() const { return value_; }
  friend constexpr bool operator==(TimerId, TimerId) = default;

 private:
  std::uint64_t value_ = 0;
};
inline constexpr TimerId kNoTimer{};

using Bytes = std::vector<std::uint8_t>;

// Protocol moments an agent announces with Runtime::mark() (core/fault_schedule.hpp: a fault
// schedule names them).
using core::kMoments;
using core::Moment;

// Why a received message was rejected (hostile or inconsistent messages). A rejected
// message changes nothing the robot has committed to (holds, confirmations, plans, beliefs); the
// runtime counts it per reason (RobotStats::rejected). Every runtime screens the link level
// (the first three; screening.hpp); agents report the rest through Runtime::reject().
enum class Rejection : std::uint8_t {
  kUnknownSender,  // the link source, or a robot the message speaks for, is not a team node
  kSpoofedSender,  // the message names a sender other than the link it came over
  kMisaddressed,   // a unicast naming another addressee, or an addressee not in the team
  kMalformed,      // the payload does not decode
  kUnsolicited,    // an answer (reply, confirmation, ack, plan, forwarded capability) to
                   // nothing this robot asked for or has outstanding, or sent to the wrong role
  kDuplicate,      // a message the protocol sends once, or state already held, seen again
  kNotOurHelper,   // an execution stream from a robot that is not (or no longer) its provider
};
inline constexpr int kRejections = 7;
const char* to_string(Rejection reason);  // "unknown_sender", "spoofed_sender", ...

// What an agent may do. All calls are made from inside an agent callback (start, on_message,
// a timer, on_revive); the runtime is single-threaded from the agent's point of view, so agents
// need no locking.
class Runtime {
 public:
  virtual ~Runtime() = default;

  // This robot's clock in ticks (virtual time in the simulator, a monotonic clock on a robot).
  // Clocks of different robots share no epoch: compare only times read from this one.
  virtual Time now() const = 0;
  // When this robot received the mission start, on its own clock. Every instant of the mission
  // (ExecutionOptions::duration: the mission end) counts from here; Agent::start comes then or,
  // with a staggered start, later. Survives death and revival (the robot keeps its mission).
  virtual Time mission_start() const = 0;
  // This robot's id.
  virtual RobotId self() const = 0;

  // Sends to every other robot on the shared medium (the paper's protocol broadcasts).
  // Best effort: a message can be delayed, lost, or reach only some robots.
  virtual void broadcast(Bytes bytes) = 0;
  // Sends to one robot. Same medium and the same best-effort semantics as broadcast; sending to
  // yourself or to an id outside the team is an agent bug: the message is dropped (and traced).
  virtual void send(RobotId to, Bytes bytes) = 0;

  // Runs `fn` once after `delay` ticks (>= 0). Timers with the same due time fire in the order
  // they were scheduled. Timers die with the robot: a robot that dies never sees the timers it
  // scheduled before dying, even after revival.
  virtual TimerId schedule(Time delay, std::function<void()> fn) = 0;
  // Cancels a pending timer. Returns false (and does nothing) for a timer that already fired,
  // was already cancelled, or was never issued — handles are always safe to pass.
  virtual bool cancel(TimerId timer) = 0;

  // The agent has just done work whose modelled cost is `cost` ticks (e.g. a search's operations
  // times the seconds one takes on the robot's CPU); `then` continues once the runtime has
  // charged it, as SimGrid's execute(): the simulator lets `cost` of virtual time pass, a real
  // runtime charges what the work really took (it has elapsed already) and continues at once.
  // Like a timer, `then` dies with the robot. An agent never waits for its own work otherwise.
  virtual void compute(Time cost, std::function<void()> then) = 0;

  // This robot's own random stream, derived from the trial's master seed and the robot id, so
  // an agent's random choices (back-off, tie breaks) are reproducible and independent of others.
  virtual core::Rng& rng() = 0;

  // Announces a protocol moment (see Moment). Never changes what the agent may do; marking the
  // same moment again is harmless (faults strike at the first mark).
  virtual void mark(Moment /*moment*/) {}
  // Reports that the agent rejected the message it is handling (counted per reason; never
  // changes what the agent may do).
  virtual void reject(Rejection /*reason*/) {}
};

// A protocol participant. The runtime owns the event loop and calls these; an agent acts only
// through the Runtime it is given (keep the reference: it stays valid for the agent's lifetime
// in that runtime).
class Agent {
 public:
  virtual ~Agent() = default;

  // Called once when the robot starts: at its mission start (Runtime::mission_start()) or, when
  // the runtime staggers starts, later.
  virtual void start(Runtime& runtime) = 0;
  // A message from robot `from`. `bytes` is only valid during the call: copy what you keep.
  // Bytes come from the network: decode them defensively (wire.hpp never throws or crashes).
  virtual void on_message(RobotId from, std::span<const std::uint8_t> bytes) = 0;
  // Called when a dead robot comes back (simulated robot death/revival). The agent's object
  // survives death, but its pending timers were dropped and messages sent to it while it was
  // dead were lost. The default calls start() again (the agent should reset its negotiation
  // state there); override to model a robot that resumes with its memory.
  virtual void on_revive(Runtime& runtime) { start(runtime); }
  // The world takes sensor `sensor` (scenario sensor id) from this robot, which is alive: what it
  // can produce changes. The default ignores it (an agent that does not model its sensors);
  // protocol agents re-announce, withdraw help or re-negotiate.
  virtual void on_sensor_failure(int /*sensor*/) {}
  // Called once when the runtime shuts down (end of a simulation), for final bookkeeping.
  // Messages sent and timers scheduled from here are ignored.
  virtual void on_stop() {}
};

// Ticks since this robot's mission start (what mission durations are compared with).
inline Time mission_time(const Runtime& runtime) { return runtime.now() - runtime.mission_start(); }

}  // namespace asymtre::distributed

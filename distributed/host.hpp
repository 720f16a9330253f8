// What a protocol runner needs from the runtime that hosts a team: add the agents, run, look at
// who is alive, strike harness events (a team change, a belief sample) at times, and collect
// the network figures. Two hosts implement it with the same agents: the deterministic simulator
// (simulator.hpp) and the in-process real-time runtime (realtime_runtime.hpp). Agents never see
// a host; they see only their Runtime (runtime.hpp).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "asymtre/distributed/event_queue.hpp"
#include "asymtre/distributed/runtime.hpp"

namespace asymtre::distributed {

struct SimulationSummary;
struct SimulatorOptions;
struct TraceRecord;

// The in-process real-time runtime's own options (SimulatorOptions::realtime).
struct RealtimeOptions {
  // Agent seconds per real second. 1: real time. 20: every robot's clock runs twenty times as
  // fast as the wall clock (a 10 s request window takes 0.5 s), which keeps a test short; the
  // computation the runtime charges is the real elapsed time, so it weighs `clock_rate` times
  // more against the protocol's timeouts than at 1.
  double clock_rate = 1.0;
  // Each robot's clock starts at its own offset, up to this many seconds, drawn from the seed:
  // no two robots share an epoch, so an agent that compared its clock with another's would fail.
  double clock_offset_max = 1000.0;

  std::string validate() const;  // empty when valid
};

class Host {
 public:
  virtual ~Host() = default;

  // Adds robot number size(); only before the first run().
  virtual RobotId add_agent(std::unique_ptr<Agent> agent) = 0;
  template <class A, class... Args>
  A& emplace_agent(Args&&... args) {
    auto owned = std::make_unique<A>(std::forward<Args>(args)...);
    A& ref = *owned;
    add_agent(std::move(owned));
    return ref;
  }
  virtual int size() const = 0;
  virtual bool alive(RobotId id) const = 0;

  // The host's clock in ticks from the start of the run (virtual time on the simulator; the
  // scaled wall clock on a real runtime). Harness events and fault times are on this clock;
  // robots have clocks of their own.
  virtual Time now() const = 0;
  // Runs `fn` at host time `at` (>= now()), outside every agent callback.
  virtual void at(Time at, std::function<void()> fn) = 0;
  // When the next pending event is due (nullopt: nothing pending).
  virtual std::optional<Time> next_time() = 0;

  // Called for every network event (trace.hpp), in the order they happen.
  virtual void set_trace(std::function<void(const TraceRecord&)> hook) = 0;

  // Runs until nothing is pending or a limit is reached (RunLimits; `until` is host time).
  virtual SimulationSummary run(const RunLimits& limits = {}) = 0;
  // Calls Agent::on_stop on every robot once; afterwards sends and timers are ignored.
  virtual void stop() = 0;
  virtual SimulationSummary summary() const = 0;

  // Whether Runtime::compute charges the cost the agent states (a model: the simulator) rather
  // than the real elapsed time. Only where it does may robots share a memo of pure work (each is
  // still charged its cost); a real runtime gives every robot its own.
  virtual bool charges_modelled_cost() const = 0;
};

// The host `options` ask for: the simulator, or with options.realtime the real-time runtime.
// Throws std::invalid_argument for options the chosen host does not support.
std::unique_ptr<Host> make_host(const SimulatorOptions& options);

}  // namespace asymtre::distributed

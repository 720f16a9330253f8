// The in-process real-time runtime: the same agents as on the simulator, on a real clock.
// One event loop in one thread: robots' timers fire when the steady clock reaches them, a
// message is handed to its receivers through an in-memory queue as soon as its sender's
// callback returns, and Runtime::compute charges what the work really took (the loop was busy
// running it; the continuation follows at once). Every robot has a clock of its own (a random
// offset per robot), so nothing can lean on a shared epoch.
//
// One loop rather than a thread per robot: agents are single-threaded by contract, so a loop
// needs no locks and cannot deadlock, and on a loaded two-core machine it keeps a test's timing
// within the protocol's timeouts; what it exercises that the simulator does not is real time
// (timers racing real computation and real delivery order) and clocks with no common epoch.
// The robots share one CPU, as a team would share one radio channel.
//
// Of SimulatorOptions it honours: seed (per-robot random streams, per-link loss), start_times
// and start offsets, loss_probability, outages, the fault schedule's deaths, base death and
// sensor failures (at host times or protocol moments), injections, max_events and
// max_wall_seconds. The network timing model (bandwidth, medium, processing delay) is the
// simulator's: here the machine's own timing applies. Jitter, the 802.11b medium, the serial CPU
// model, partitions, latency spikes and burst loss are the simulator's alone and rejected.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <queue>
#include <vector>

#include "asymtre/distributed/host.hpp"
#include "asymtre/distributed/moment_triggers.hpp"
#include "asymtre/distributed/simulator.hpp"

namespace asymtre::distributed {

class RealtimeTeam final : public Host {
 public:
  // Throws std::invalid_argument for invalid options and for what this runtime does not do.
  explicit RealtimeTeam(SimulatorOptions options);
  ~RealtimeTeam() override;
  RealtimeTeam(const RealtimeTeam&) = delete;
  RealtimeTeam& operator=(const RealtimeTeam&) = delete;

  RobotId add_agent(std::unique_ptr<Agent> agent) override;
  int size() const override { return static_cast<int>(robots_.size()); }
  bool alive(RobotId id) const override;
  Time now() const override;
  void at(Time at, std::function<void()> fn) override;
  std::optional<Time> next_time() override;
  void set_trace(TraceHook hook) override { trace_ = std::move(hook); }
  SimulationSummary run(const RunLimits& limits = {}) override;
  void stop() override;
  SimulationSummary summary() const override;
  bool charges_modelled_cost() const override { return false; }

  Runtime& runtime(RobotId id);

 private:
  class RobotRuntime;
  friend class RobotRuntime;
  using Clock = std::chrono::steady_clock;
  struct Entry {
    Time due;
    std::uint64_t seq;  // also the event's id: ties run first-in first-out
    bool operator>(const Entry& o) const { return due != o.due ? due > o.due : seq > o.seq; }
  };

  std::uint64_t post(Time due, std::function<void()> fn);
  bool cancel(std::uint64_t id);
  bool skip_cancelled();
  void sleep_until(Time due) const;
  void begin();
  void transmit(RobotId from, RobotId to, Bytes bytes);
  void receive(RobotId source, RobotId to, std::uint32_t from_life, std::uint32_t to_life, bool unicast, const Bytes& payload,
               bool check_sender_life);
  void count_rejection(RobotRuntime& receiver, Rejection reason);
  void start_robot(RobotId id);
  void die(RobotId id);
  void revive(RobotId id);
  void schedule_faults();
  void at_when(RobotId robot, const When& when, std::function<void()> fire, bool immediate);
  void kill(RobotId robot, const When& when, std::optional<double> revive_after);
  void fail_sensor(RobotId robot, core::SensorId sensor, const When& when);
  void tell_lost_sensors(RobotId id);
  void on_mark(RobotId id, Moment moment);
  void record(AppliedFault::Kind kind, RobotId robot, core::SensorId sensor, const When* when);
  void emit(const TraceRecord& record) {
    if (trace_) trace_(record);
  }

  SimulatorOptions options_;
  double rate_;  // ticks per real microsecond
  std::vector<std::unique_ptr<RobotRuntime>> robots_;
  std::vector<core::Rng> links_;  // n*n, row = sender (loss draws)
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap_;
  std::map<std::uint64_t, std::function<void()>> pending_;  // by event id; absent: ran or cancelled
  std::uint64_t next_seq_ = 1;                              // 0 is kNoTimer
  MomentTriggers triggers_;
  std::vector<std::vector<core::SensorId>> lost_while_down_;
  TraceHook trace_;
  SimulationSummary totals_;
  std::uint64_t executed_ = 0;
  bool begun_ = false, stopped_ = false;
  Clock::time_point origin_{};
  std::optional<Time> stopped_at_;
};

}  // namespace asymtre::distributed

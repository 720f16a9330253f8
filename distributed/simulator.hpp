// Deterministic simulated runtime: hosts N agents, one simulated Runtime per robot, on the
// shared broadcast medium of network.hpp, in virtual time driven by an EventQueue.
//
// Determinism: every random draw comes from streams derived from SimulatorOptions::seed via
// core::derive_seed — one per robot (Runtime::rng(), path {kRobotStream, robot}) and one per
// directed link (loss and jitter, path {kLinkStream, from, to}). Same seed, options and agents
// give the same events in the same order, hence identical traces.
//
// Robot death (NetworkOptions::outages): a dead robot does not send (its calls are ignored),
// receive (messages in flight to it are dropped, even if it revives before they arrive), or
// fire timers (timers it scheduled before dying are dropped for good). Copies of a message it
// handed to the medium before dying that have not arrived yet are dropped too (SenderDead), so
// nothing from a dead robot is ever delivered after its death. On revival the agent gets
// Agent::on_revive (default: start() again); a robot dead at its start time is started when it
// first comes back.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "asymtre/distributed/event_queue.hpp"
#include "asymtre/distributed/faults.hpp"
#include "asymtre/distributed/host.hpp"
#include "asymtre/distributed/moment_triggers.hpp"
#include "asymtre/distributed/network.hpp"
#include "asymtre/distributed/runtime.hpp"
#include "asymtre/distributed/timeline.hpp"

namespace asymtre::distributed {

// Stream ids for core::derive_seed (first path element).
inline constexpr std::uint64_t kRobotStream = 1;
inline constexpr std::uint64_t kLinkStream = 2;
inline constexpr std::uint64_t kMediumStream = 3;  // 802.11b back-off draws
inline constexpr std::uint64_t kStartStream = 4;   // per-robot start offsets
inline constexpr std::uint64_t kClockStream = 5;   // per-robot clock offsets (real-time runtime)

// A hostile or forged message delivered during a run (Simulator::inject; tests, experiments).
struct Injection {
  Time at = 0;
  RobotId source = 0;  // the true link source: any id, a team node or not
  RobotId to = 0;      // the receiver
  Bytes bytes;
  bool unicast = false;  // addressed to `to` alone, else a broadcast copy
};

struct SimulatorOptions {
  std::uint64_t seed = 0;  // the trial's master seed
  NetworkOptions network;
  // Start time of each robot (the protocol's robot ordering can be staggered here); empty =
  // every robot starts at 0. Robots starting at the same time start in id order.
  std::vector<Time> start_times;
  // Events over the simulator's lifetime at most: a run stops there with StopReason::kEventLimit
  // (an event storm from hostile timeouts cannot exhaust the machine).
  std::uint64_t max_events = kDefaultMaxEvents;
  static constexpr std::uint64_t kDefaultMaxEvents = 100'000'000;
  // Receiver copies of messages in flight (scheduled, not yet delivered) at most, ~16 bytes
  // each: beyond, the run stops with StopReason::kMemoryLimit instead of exhausting memory.
  std::uint64_t max_in_flight = kDefaultMaxInFlight;
  static constexpr std::uint64_t kDefaultMaxInFlight = 30'000'000;
  // Real seconds the run may take (measured from the first run() call), 0 = unbounded. The only
  // limit that depends on the machine: a run it stops says so (StopReason::kWallLimit).
  double max_wall_seconds = 0.0;
  // Faults beyond NetworkOptions' uniform loss and outages (faults.hpp). `base` names the node
  // a base_death strikes (kBroadcast: the method has no base station; recorded as such).
  FaultSchedule faults;
  RobotId base = kBroadcast;
  // Delivered at their times through Simulator::inject (receivers checked against the team).
  std::vector<Injection> injections;
  // Seconds between two samples of the robots' beliefs (timeline.hpp), taken by the protocol
  // runners (run_asymtre_d, run_central, run_replicated) and handed to `on_beliefs`; 0 or no
  // observer: none. The simulator ignores both.
  double timeline_period = 0.0;
  BeliefObserver on_beliefs;
  // Set: the team runs on the in-process real-time runtime (realtime_runtime.hpp) with these
  // options instead of on the simulator (make_host, host.hpp); the agents are the same.
  std::optional<RealtimeOptions> realtime;

  std::string validate() const;               // field-independent checks
  std::string validate(int team_size) const;  // plus ids and sizes against the team
};

enum class TraceKind { kSend, kDeliver, kDrop, kDie, kRevive };
enum class DropReason { kNone, kLoss, kReceiverDead, kBadDestination, kPartition, kSenderDead, kCollision, kRejected };
std::string_view to_string(TraceKind kind);
std::string_view to_string(DropReason reason);

// One observable network event, for JSONL traces and golden-trace tests.
//  Send:    `from` handed `size` bytes to the medium at `time`; `to` = destination or kBroadcast.
//  Deliver: `to` received it from `from` (Agent::on_message runs right after the hook).
//  Drop:    the copy for `to` was lost (reason Loss, recorded at send time), `to` was dead
//           (ReceiverDead, at send or arrival time), `to` was not a valid destination, a
//           partition separated the two (Partition, at send time) or the sender died before the
//           copy arrived (SenderDead, at arrival time: nothing from a dead robot is delivered),
//           or the receiver's runtime rejected it at the link level (Rejected, at arrival time:
//           an unknown link source, a spoofed sender or a wrong addressee; see Rejection).
//  Die / Revive: robot `from` died / came back (to = kBroadcast, no bytes).
struct TraceRecord {
  Time time = 0;
  TraceKind kind = TraceKind::kSend;
  RobotId from = kBroadcast;
  RobotId to = kBroadcast;
  std::size_t size = 0;
  std::span<const std::uint8_t> bytes;  // valid only during the hook call
  DropReason reason = DropReason::kNone;
};
using TraceHook = std::function<void(const TraceRecord&)>;

struct RobotStats {
  std::uint64_t messages_sent = 0;  // broadcasts and unicasts handed to the medium
  std::uint64_t bytes_sent = 0;     // payload bytes of those
  std::uint64_t messages_received = 0;
  std::uint64_t bytes_received = 0;
  std::uint64_t messages_lost = 0;  // copies addressed to this robot that were lost
  std::uint64_t timers_fired = 0;
  std::uint64_t deaths = 0;
  // Messages rejected at this robot, by Rejection: by its runtime at the link level, or by
  // its agent (Runtime::reject). Rejected messages change none of its commitments.
  std::array<std::uint64_t, kRejections> rejected{};
  bool alive = true;  // at the time of the summary
};

struct SimulationSummary {
  StopReason reason = StopReason::kQuiet;  // of the last run() call
  Time final_time = 0;
  std::uint64_t events_executed = 0;  // over the simulator's lifetime
  std::uint64_t messages_sent = 0;
  std::uint64_t bytes_sent = 0;
  std::uint64_t deliveries = 0;
  std::uint64_t losses = 0;                           // dropped by loss_probability
  std::uint64_t dead_drops = 0;                       // dropped because the receiver was dead
  Time medium_busy = 0;                               // total airtime
  std::uint64_t partition_drops = 0;                  // copies a partition stopped
  std::uint64_t sender_dead_drops = 0;                // copies whose sender died before they arrived
  std::uint64_t collision_drops = 0;                  // copies of broadcasts lost in an 802.11b collision
  std::vector<AppliedFault> faults;                   // what the fault schedule did, in time order
  std::vector<std::string> faults_not_applied;        // e.g. "kill r5@after_confirm: moment never came"
  std::array<std::uint64_t, kRejections> rejected{};  // summed over the robots, by Rejection
  std::vector<RobotStats> robots;
};

class Simulator final : public Host {
 public:
  // Throws std::invalid_argument with the validate() message for invalid options (bad
  // configuration is a user error; call options.validate() first for a non-throwing check).
  explicit Simulator(SimulatorOptions options);
  ~Simulator() override;
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  // Adds robot number size(); only before the first run().
  RobotId add_agent(std::unique_ptr<Agent> agent) override;
  int size() const override { return static_cast<int>(robots_.size()); }
  Agent& agent(RobotId id);
  // The moments robot `id` marked, with the virtual time of the first mark (kForever: never).
  Time marked_at(RobotId id, Moment moment) const;
  Runtime& runtime(RobotId id);
  bool alive(RobotId id) const override;

  // Called for every TraceRecord, in time order. The hook observes; it must not schedule events.
  void set_trace(TraceHook hook) override { trace_ = std::move(hook); }

  // The first call checks the team-dependent options (throws std::invalid_argument), schedules
  // the outages and starts the agents. Can be called again to continue (e.g. in time slices).
  SimulationSummary run(const RunLimits& limits = {}) override;
  // Calls Agent::on_stop on every robot once; afterwards sends and timers are ignored.
  void stop() override;

  SimulationSummary summary() const override;
  Time now() const override { return queue_.now(); }
  void at(Time at, std::function<void()> fn) override { queue_.schedule_at(at, std::move(fn)); }
  std::optional<Time> next_time() override { return queue_.next_time(); }
  // Every compute() charges its stated cost in virtual time.
  bool charges_modelled_cost() const override { return true; }
  // For harness-level events (e.g. injecting a sensor failure at a given time).
  EventQueue& events() { return queue_; }

  // Hostile-message injection (tests, experiments): at virtual time `at` (>= now), robot `to`
  // receives `bytes` over a link whose true source is `source`, any id, a team node or not (a
  // forger's radio); `unicast`: the frame was addressed to `to` alone, else a broadcast copy.
  // It takes the receive path of a real delivery, CPU model aside: dropped when `to` is dead or
  // not started or `source` is a dead node, screened at the link level (an unknown source, a
  // sender field other than `source`, a wrong addressee: Rejected), then handed to the agent.
  // Throws std::invalid_argument for a receiver outside the team or a time in the past.
  void inject(Time at, RobotId source, RobotId to, Bytes bytes, bool unicast = false);

 private:
  class RobotRuntime;
  friend class RobotRuntime;

  // One transmission's payload and the receivers it is scheduled for (shared by its deliveries).
  struct Fanout {
    struct Receiver {
      RobotId id;
      std::uint32_t life;  // receiver's incarnation at send time
    };
    RobotId from = kBroadcast;
    std::uint32_t from_life = 0;  // sender's incarnation at send time
    Bytes payload;
    std::vector<Receiver> receivers;  // in delivery order; index = member of the event group
    bool collided = false;            // destroyed by a later frame's collision (802.11b)
    bool unicast = false;             // addressed to one robot (send), not broadcast
  };
  struct PendingDelivery {
    Time at;
    RobotId to;
    std::uint32_t life;
  };

  void begin();
  void transmit(RobotId from, RobotId to, Bytes bytes);
  void deliver(const std::shared_ptr<Fanout>& fanout, std::uint32_t i);  // arrival (queues under CpuModel::serial)
  void prefetch_ahead(const Fanout& fanout, std::uint32_t i) const;      // cache hints only (no agent code)
  void handle(const Fanout& fanout, std::uint32_t i);                    // the agent takes it in
  void receive(RobotRuntime& receiver, RobotId source, bool unicast, std::span<const std::uint8_t> payload);
  void count_rejection(RobotRuntime& receiver, Rejection reason);
  Time cpu_cost(const Fanout& fanout) const;
  std::weak_ptr<Fanout> last_fanout_;  // the previous frame, for 802.11b collisions
  std::vector<Time> cpu_free_;         // per robot: when its receive processing is idle
  void die(RobotId id);
  void revive(RobotId id);
  // Fault schedule (faults.hpp): events at times, triggers at moments.
  void schedule_faults();
  void at_when(RobotId robot, const When& when, std::function<void()> fire, bool immediate);
  void kill(RobotId robot, const When& when, std::optional<double> revive_after);
  void on_mark(RobotId id, Moment moment);
  void record(AppliedFault::Kind kind, RobotId robot, core::SensorId sensor, const When* when);
  bool partitioned(RobotId a, RobotId b) const;
  MomentTriggers triggers_;
  // Per robot: sensors that failed while it was dead or not started; its agent learns of them
  // when it (re)starts (the hardware stayed broken while it was down).
  std::vector<std::vector<core::SensorId>> lost_while_down_;
  void tell_lost_sensors(RobotId robot);
  std::vector<std::vector<char>> partition_sides_;  // per partition: robot -> on the listed side
  std::vector<char> partition_active_;
  std::vector<char> burst_bad_;  // per directed link: Gilbert–Elliott state
  Time spike_extra_ = 0;         // active spikes, summed
  void emit(const TraceRecord& record) {
    if (trace_) trace_(record);
  }
  core::Rng& link_rng(RobotId from, RobotId to);

  SimulatorOptions options_;
  EventQueue queue_;
  Medium medium_;
  std::vector<std::unique_ptr<RobotRuntime>> robots_;
  std::vector<core::Rng> links_;          // n*n, row = sender; created in begin()
  std::vector<PendingDelivery> pending_;  // scratch for transmit()
  std::vector<Time> group_times_;         // scratch for transmit()
  TraceHook trace_;
  SimulationSummary totals_;
  bool begun_ = false;
  bool stopped_ = false;
  std::uint64_t in_flight_ = 0;  // receiver copies scheduled and not yet delivered
  bool over_memory_ = false;
  bool over_time_ = false;
  std::chrono::steady_clock::time_point deadline_{};
};

}  // namespace asymtre::distributed

#include "asymtre/distributed/simulator.hpp"

#include "asymtre/distributed/hosting.hpp"
#include "asymtre/distributed/screening.hpp"
#include "asymtre/distributed/wire.hpp"

#include <algorithm>
#include <cassert>
#include <limits>
#include <stdexcept>

namespace asymtre::distributed {

std::string_view to_string(TraceKind kind) {
  switch (kind) {
    case TraceKind::kSend:
      return "send";
    case TraceKind::kDeliver:
      return "deliver";
    case TraceKind::kDrop:
      return "drop";
    case TraceKind::kDie:
      return "die";
    case TraceKind::kRevive:
      return "revive";
  }
  return "unknown";
}

std::string_view to_string(DropReason reason) {
  switch (reason) {
    case DropReason::kNone:
      return "none";
    case DropReason::kLoss:
      return "loss";
    case DropReason::kReceiverDead:
      return "receiver_dead";
    case DropReason::kBadDestination:
      return "bad_destination";
    case DropReason::kPartition:
      return "partition";
    case DropReason::kSenderDead:
      return "sender_dead";
    case DropReason::kCollision:
      return "collision";
    case DropReason::kRejected:
      return "rejected";
  }
  return "unknown";
}

const char* to_string(Rejection reason) {
  switch (reason) {
    case Rejection::kUnknownSender:
      return "unknown_sender";
    case Rejection::kSpoofedSender:
      return "spoofed_sender";
    case Rejection::kMisaddressed:
      return "misaddressed";
    case Rejection::kMalformed:
      return "malformed";
    case Rejection::kUnsolicited:
      return "unsolicited";
    case Rejection::kDuplicate:
      return "duplicate";
    case Rejection::kNotOurHelper:
      return "not_our_helper";
  }
  return "unknown";
}

std::string SimulatorOptions::validate() const {
  if (std::string e = network.validate(); !e.empty()) return e;
  if (realtime)
    if (std::string e = realtime->validate(); !e.empty()) return e;
  if (std::string e = faults.validate(std::numeric_limits<int>::max()); !e.empty()) return e;
  for (std::size_t i = 0; i < start_times.size(); ++i) {
    if (start_times[i] < 0) return "start_times[" + std::to_string(i) + "]: " + std::to_string(start_times[i]) + " must be >= 0";
  }
  return {};
}

std::string SimulatorOptions::validate(int team_size) const {
  if (std::string e = validate(); !e.empty()) return e;
  if (std::string e = network.validate(team_size); !e.empty()) return e;
  if (std::string e = faults.validate(team_size); !e.empty()) return e;
  for (std::size_t i = 0; i < injections.size(); ++i) {
    const Injection& in = injections[i];
    if (in.to < 0 || in.to >= team_size)
      return "injections[" + std::to_string(i) + "].to: node " + std::to_string(in.to) + " is not in the team of " +
             std::to_string(team_size);
    if (in.at < 0) return "injections[" + std::to_string(i) + "].at: " + std::to_string(in.at) + " must be >= 0";
  }
  if (base != kBroadcast && (base < 0 || base >= team_size))
    return "base: node " + std::to_string(base) + " is not in the team of " + std::to_string(team_size);
  if (!start_times.empty() && start_times.size() != static_cast<std::size_t>(team_size))
    return "start_times: " + std::to_string(start_times.size()) + " entries for a team of " + std::to_string(team_size);
  return {};
}

// The per-robot Runtime: a view of the simulator tagged with the robot's id and liveness.
class Simulator::RobotRuntime final : public Runtime {
 public:
  RobotRuntime(Simulator& sim, RobotId id, std::unique_ptr<Agent> agent)
      : sim_(sim),
        id_(id),
        agent_(std::move(agent)),
        rng_(core::derive_seed(sim.options_.seed, {kRobotStream, static_cast<std::uint64_t>(id)})) {}

  Time now() const override { return sim_.queue_.now(); }
  // The mission start reaches every robot at virtual time 0 (the team's deployment), whenever
  // its protocol starts; one virtual clock serves them all, so their times agree.
  Time mission_start() const override { return 0; }
  RobotId self() const override { return id_; }
  void broadcast(Bytes bytes) override {
    if (active()) sim_.transmit(id_, kBroadcast, std::move(bytes));
  }
  void send(RobotId to, Bytes bytes) override {
    if (active()) sim_.transmit(id_, to, std::move(bytes));
  }
  TimerId schedule(Time delay, std::function<void()> fn) override {
    assert(delay >= 0 && "negative timer delay");
    if (!active()) return kNoTimer;
    const std::uint32_t life = incarnation_;
    // The incarnation check drops timers from before a death without tracking them.
    const EventId id = sim_.queue_.schedule_in(delay < 0 ? 0 : delay, [this, life, fn = std::move(fn)] {
      if (!alive_ || incarnation_ != life || sim_.stopped_) return;
      ++stats_.timers_fired;
      fn();
    });
    return TimerId(id.raw());
  }
  bool cancel(TimerId timer) override { return timer != kNoTimer && sim_.queue_.cancel(EventId::from_raw(timer.value())); }
  // The work costs `cost` of virtual time: the continuation is a timer that long.
  void compute(Time cost, std::function<void()> then) override { schedule(cost, std::move(then)); }
  core::Rng& rng() override { return rng_; }
  void mark(Moment moment) override {
    if (active()) sim_.on_mark(id_, moment);
  }
  void reject(Rejection reason) override {
    if (active()) sim_.count_rejection(*this, reason);
  }

  bool active() const { return alive_ && !sim_.stopped_; }

  Simulator& sim_;
  RobotId id_;
  std::unique_ptr<Agent> agent_;
  core::Rng rng_;
  bool alive_ = true;
  bool started_ = false;
  std::uint32_t incarnation_ = 0;  // bumped on death and revival
  RobotStats stats_;
};

Simulator::Simulator(SimulatorOptions options)
    : options_(std::move(options)), medium_(options_.network, core::derive_seed(options_.seed, {kMediumStream})) {
  if (std::string e = options_.validate(); !e.empty()) throw std::invalid_argument(e);
}

Simulator::~Simulator() = default;

RobotId Simulator::add_agent(std::unique_ptr<Agent> agent) {
  if (begun_) throw std::logic_error("Simulator::add_agent after run()");
  if (!agent) throw std::invalid_argument("Simulator::add_agent: null agent");
  const auto id = static_cast<RobotId>(robots_.size());
  robots_.push_back(std::make_unique<RobotRuntime>(*this, id, std::move(agent)));
  return id;
}

Agent& Simulator::agent(RobotId id) { return *robots_.at(static_cast<std::size_t>(id))->agent_; }
Runtime& Simulator::runtime(RobotId id) { return *robots_.at(static_cast<std::size_t>(id)); }
bool Simulator::alive(RobotId id) const { return robots_.at(static_cast<std::size_t>(id))->alive_; }

core::Rng& Simulator::link_rng(RobotId from, RobotId to) {
  return links_[static_cast<std::size_t>(from) * robots_.size() + static_cast<std::size_t>(to)];
}

void Simulator::begin() {
  if (std::string e = options_.validate(size()); !e.empty()) throw std::invalid_argument(e);
  begun_ = true;
  const std::size_t n = robots_.size();
  links_.reserve(n * n);
  cpu_free_.assign(n, 0);
  for (std::size_t from = 0; from < n; ++from)
    for (std::size_t to = 0; to < n; ++to) links_.emplace_back(core::derive_seed(options_.seed, {kLinkStream, from, to}));
  // Outages first, so a robot dying at its start time is dead before it would start.
  for (const Outage& o : options_.network.outages) {
    const RobotId r = o.robot;
    queue_.schedule_at(o.die_at, [this, r] { die(r); });
    if (o.revive_at) queue_.schedule_at(*o.revive_at, [this, r] { revive(r); });
  }
  schedule_faults();
  for (const Injection& in : options_.injections) inject(in.at, in.source, in.to, in.bytes, in.unicast);
  for (std::size_t i = 0; i < n; ++i) {
    RobotRuntime* rt = robots_[i].get();
    queue_.schedule_at(start_time(options_, i), [this, rt] {
      if (!rt->alive_ || rt->started_ || stopped_) return;  // a dead robot starts on revival
      rt->started_ = true;
      on_mark(rt->id_, Moment::kStart);
      if (!rt->alive_) return;  // killed before its negotiation
      rt->agent_->start(*rt);
      tell_lost_sensors(rt->id_);
    });
  }
}

void Simulator::record(AppliedFault::Kind kind, RobotId robot, core::SensorId sensor, const When* when) {
  totals_.faults.push_back({kind, to_seconds(queue_.now()), robot, sensor, when ? when->to_string() : std::string()});
}

void Simulator::at_when(RobotId robot, const When& when, std::function<void()> fire, bool immediate) {
  if (when.moment) {
    triggers_.add(robot, *when.moment, when.seconds, std::move(fire), immediate);
  } else {
    queue_.schedule_at(seconds(when.seconds), std::move(fire));
  }
}

void Simulator::kill(RobotId robot, const When& when, std::optional<double> revive_after) {
  at_when(
      robot, when,
      [this, robot, when, revive_after] {
        if (!robots_[static_cast<std::size_t>(robot)]->alive_) return;
        die(robot);
        record(AppliedFault::Kind::kDeath, robot, -1, &when);
        if (revive_after)
          queue_.schedule_in(seconds(*revive_after), [this, robot] {
            if (robots_[static_cast<std::size_t>(robot)]->alive_ || stopped_) return;
            revive(robot);
            record(AppliedFault::Kind::kRevival, robot, -1, nullptr);
          });
      },
      true);
}

void Simulator::schedule_faults() {
  const FaultSchedule& f = options_.faults;
  const std::size_t n = robots_.size();
  triggers_.resize(n);
  lost_while_down_.assign(n, {});
  if (f.burst) burst_bad_.assign(n * n, 0);
  for (const RobotDeath& d : f.deaths) kill(d.robot, d.when, d.revive_after);
  if (f.base_death) {
    if (options_.base == kBroadcast) totals_.faults_not_applied.push_back("base_death: the method has no base station");
    else kill(options_.base, *f.base_death, std::nullopt);
  }
  for (const SensorFailure& sf : f.sensor_failures) {
    const RobotId r = sf.robot;
    const core::SensorId sensor = sf.sensor;
    const When when = sf.when;
    at_when(
        r, when,
        [this, r, sensor, when] {
          RobotRuntime& rt = *robots_[static_cast<std::size_t>(r)];
          record(AppliedFault::Kind::kSensorFailure, r, sensor, &when);
          if (rt.alive_ && rt.started_ && !stopped_) rt.agent_->on_sensor_failure(sensor);
          else lost_while_down_[static_cast<std::size_t>(r)].push_back(sensor);
        },
        false);
  }
  partition_sides_.assign(f.partitions.size(), std::vector<char>(n, 0));
  partition_active_.assign(f.partitions.size(), 0);
  for (std::size_t i = 0; i < f.partitions.size(); ++i) {
    const Partition& p = f.partitions[i];
    for (RobotId r : p.robots) partition_sides_[i][static_cast<std::size_t>(r)] = 1;
    queue_.schedule_at(seconds(p.at), [this, i] {
      partition_active_[i] = 1;
      record(AppliedFault::Kind::kPartitionStart, kBroadcast, -1, nullptr);
    });
    if (p.heal_at)
      queue_.schedule_at(seconds(*p.heal_at), [this, i] {
        partition_active_[i] = 0;
        record(AppliedFault::Kind::kPartitionHeal, kBroadcast, -1, nullptr);
      });
  }
  for (const LatencySpike& sp : f.spikes) {
    const Time extra = seconds(sp.extra);
    queue_.schedule_at(seconds(sp.at), [this, extra] {
      spike_extra_ += extra;
      record(AppliedFault::Kind::kSpikeStart, kBroadcast, -1, nullptr);
    });
    queue_.schedule_at(seconds(sp.at) + seconds(sp.duration), [this, extra] {
      spike_extra_ -= extra;
      record(AppliedFault::Kind::kSpikeEnd, kBroadcast, -1, nullptr);
    });
  }
}

void Simulator::on_mark(RobotId id, Moment moment) {
  triggers_.mark(id, moment, queue_.now(), [this](Time delay, std::function<void()> fire) { queue_.schedule_in(delay, std::move(fire)); });
}

Time Simulator::marked_at(RobotId id, Moment moment) const {
  (void)robots_.at(static_cast<std::size_t>(id));  // throws for a robot outside the team
  return triggers_.marked_at(id, moment);
}

bool Simulator::partitioned(RobotId a, RobotId b) const {
  for (std::size_t i = 0; i < partition_sides_.size(); ++i)
    if (partition_active_[i] && partition_sides_[i][static_cast<std::size_t>(a)] != partition_sides_[i][static_cast<std::size_t>(b)])
      return true;
  return false;
}

SimulationSummary Simulator::run(const RunLimits& limits) {
  if (!begun_) {
    if (options_.max_wall_seconds > 0.0)
      deadline_ = std::chrono::steady_clock::now() +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(options_.max_wall_seconds));
    begin();
  }
  RunLimits bounded = limits;
  if (options_.max_wall_seconds > 0.0) {
    // Checked every 16 events: a clock read per event would cost more than most events.
    bounded.stop_when = [this, outer = limits.stop_when, count = std::uint32_t{0}]() mutable {
      if (outer && outer()) return true;
      if ((++count & 15u) != 0) return false;
      over_time_ = over_time_ || std::chrono::steady_clock::now() >= deadline_;
      return over_time_;
    };
  }
  const std::uint64_t done = queue_.executed();
  bounded.max_events = std::min(bounded.max_events, options_.max_events > done ? options_.max_events - done : 0);
  if (over_memory_ || over_time_) {
    totals_.reason = over_memory_ ? StopReason::kMemoryLimit : StopReason::kWallLimit;
    return summary();
  }
  totals_.reason = queue_.run(bounded).reason;
  if (over_memory_) totals_.reason = StopReason::kMemoryLimit;
  else if (over_time_) totals_.reason = StopReason::kWallLimit;
  return summary();
}

void Simulator::stop() {
  if (stopped_) return;
  stopped_ = true;
  for (auto& rt : robots_) rt->agent_->on_stop();
}

SimulationSummary Simulator::summary() const {
  SimulationSummary s = totals_;
  s.final_time = queue_.now();
  s.events_executed = queue_.executed();
  s.medium_busy = medium_.busy_time();
  s.robots.reserve(robots_.size());
  for (const auto& rt : robots_) {
    s.robots.push_back(rt->stats_);
    s.robots.back().alive = rt->alive_;
  }
  for (std::string& line : triggers_.not_applied()) s.faults_not_applied.push_back(std::move(line));
  return s;
}

void Simulator::transmit(RobotId from, RobotId to, Bytes bytes) {
  const Time t = queue_.now();
  const std::size_t n_bytes = bytes.size();
  if (to != kBroadcast && (to < 0 || to >= size() || to == from)) {
    emit({t, TraceKind::kDrop, from, to, n_bytes, bytes, DropReason::kBadDestination});
    return;
  }
  RobotRuntime& sender = *robots_[static_cast<std::size_t>(from)];
  ++sender.stats_.messages_sent;
  sender.stats_.bytes_sent += n_bytes;
  ++totals_.messages_sent;
  totals_.bytes_sent += n_bytes;
  emit({t, TraceKind::kSend, from, to, n_bytes, bytes, DropReason::kNone});

  const Medium::Transmission tx = medium_.reserve(t, n_bytes, to != kBroadcast);
  if (tx.previous_collided)
    if (auto previous = last_fanout_.lock()) previous->collided = true;
  // One shared record per transmission: the payload is not copied per receiver, and the whole
  // fan-out is one event group (one heap entry, one callable).
  auto fanout = std::make_shared<Fanout>();
  last_fanout_ = fanout;
  fanout->from = from;
  fanout->from_life = sender.incarnation_;
  fanout->unicast = to != kBroadcast;
  fanout->payload = std::move(bytes);
  const std::span<const std::uint8_t> payload = fanout->payload;
  const NetworkOptions& net = options_.network;
  const RobotId first = to == kBroadcast ? 0 : to;
  const RobotId last = to == kBroadcast ? size() - 1 : to;
  // Without loss, jitter or bursts the link streams decide nothing: not touching them leaves
  // every outcome as it was, and spares a cache miss per receiver (n^2 streams).
  const bool draws = net.loss_probability > 0.0 || net.jitter.kind != JitterKind::kNone || options_.faults.burst;
  pending_.clear();
  for (RobotId r = first; r <= last; ++r) {
    if (r == from) continue;
    RobotRuntime& receiver = *robots_[static_cast<std::size_t>(r)];
    bool lost = false;
    Time jitter = 0;
    if (draws) {
      // Always draw loss then jitter, so changing one parameter leaves the other's draws intact.
      core::Rng& link = link_rng(from, r);
      lost = link.bernoulli(net.loss_probability);
      jitter = net.jitter.draw(link);
      if (const auto& burst = options_.faults.burst) {
        // Gilbert–Elliott: the link's state moves first, then this copy's loss in that state. Drawn
        // after the uniform loss and jitter so adding bursts leaves their draws intact.
        char& bad = burst_bad_[static_cast<std::size_t>(from) * robots_.size() + static_cast<std::size_t>(r)];
        bad = bad ? !link.bernoulli(burst->p_leave_bad) : link.bernoulli(burst->p_enter_bad);
        lost = link.bernoulli(bad ? burst->loss_bad : burst->loss_good) || lost;
      }
    }
    if (!partition_sides_.empty() && partitioned(from, r)) {
      ++totals_.partition_drops;
      emit({t, TraceKind::kDrop, from, r, n_bytes, payload, DropReason::kPartition});
      continue;
    }
    if (tx.collided) {  // after the loss and jitter draws, so they stay as without collisions
      ++totals_.collision_drops;
      emit({t, TraceKind::kDrop, from, r, n_bytes, payload, DropReason::kCollision});
      continue;
    }
    if (lost || !receiver.alive_) {
      ++(lost ? totals_.losses : totals_.dead_drops);
      if (lost) ++receiver.stats_.messages_lost;
      emit({t, TraceKind::kDrop, from, r, n_bytes, payload, lost ? DropReason::kLoss : DropReason::kReceiverDead});
      continue;
    }
    pending_.push_back({tx.end + jitter + spike_extra_ + net.processing_delay, r, receiver.incarnation_});
  }
  if (pending_.empty()) return;
  // In delivery order (ties by receiver id = the order they were drawn in), so each delivery
  // reads the entry next to the previous one. The group's events keep the (time, draw order)
  // order that one schedule_at per receiver had.
  const auto before = [](const PendingDelivery& a, const PendingDelivery& b) { return a.at != b.at ? a.at < b.at : a.to < b.to; };
  if (!std::is_sorted(pending_.begin(), pending_.end(), before)) std::sort(pending_.begin(), pending_.end(), before);
  group_times_.clear();
  fanout->receivers.reserve(pending_.size());
  for (const PendingDelivery& d : pending_) {
    group_times_.push_back(d.at);
    fanout->receivers.push_back({d.to, d.life});
  }
  in_flight_ += pending_.size();
  if (in_flight_ > options_.max_in_flight && !over_memory_) {
    over_memory_ = true;
    queue_.request_stop();
  }
  queue_.schedule_group(group_times_, [this, fanout = std::move(fanout)](std::uint32_t i) {
    prefetch_ahead(*fanout, i);
    deliver(fanout, i);
  });
}

// Receive processing cost (CpuModel): per message, plus per utility computation the message
// causes at its receiver — one per item of a complex request (the helper's Eq. 2 for the
// service), one per complex reply (ranked by the requester).
Time Simulator::cpu_cost(const Fanout& fanout) const {
  const CpuModel& cpu = options_.network.cpu;
  Time utilities = 0;
  const wire::DecodeResult d = wire::decode(fanout.payload);
  if (const auto* m = std::get_if<wire::Message>(&d)) {
    if (const auto* rq = std::get_if<wire::ComplexRequest>(m)) utilities = static_cast<Time>(rq->items.size());
    else if (std::holds_alternative<wire::ComplexReply>(*m)) utilities = 1;
  }
  return cpu.per_message + utilities * cpu.per_utility;
}

// A fan-out's receivers are each a different robot's memory (runtime, agent): one cache miss
// after another at n = 1000. Hinting a few receivers ahead, in stages (the runtime, then the
// agent it points to), overlaps them. No state changes and no agent code: the simulated
// outcome is the same.
void Simulator::prefetch_ahead(const Fanout& fanout, std::uint32_t i) const {
  const std::size_t n = fanout.receivers.size();
  if (i + 12 < n) {
    const RobotRuntime* rt = robots_[static_cast<std::size_t>(fanout.receivers[i + 12].id)].get();
    __builtin_prefetch(rt);
    __builtin_prefetch(&rt->alive_);
    __builtin_prefetch(&rt->stats_);
  }
  if (i + 8 < n) __builtin_prefetch(robots_[static_cast<std::size_t>(fanout.receivers[i + 8].id)]->agent_.get());
}

void Simulator::deliver(const std::shared_ptr<Fanout>& shared, std::uint32_t i) {
  const Fanout& fanout = *shared;
  if (fanout.collided) {
    --in_flight_;
    ++totals_.collision_drops;
    emit({queue_.now(), TraceKind::kDrop, fanout.from, fanout.receivers[i].id, fanout.payload.size(), fanout.payload,
          DropReason::kCollision});
    return;
  }
  if (options_.network.cpu.serial) {
    // FIFO receive queue: processing starts when the robot's previous message is done.
    Time& free = cpu_free_[static_cast<std::size_t>(fanout.receivers[i].id)];
    free = std::max(free, queue_.now()) + cpu_cost(fanout);
    queue_.schedule_at(free, [this, shared, i] { handle(*shared, i); });
    return;
  }
  handle(fanout, i);
}

void Simulator::handle(const Fanout& fanout, std::uint32_t i) {
  --in_flight_;
  RobotRuntime& receiver = *robots_[static_cast<std::size_t>(fanout.receivers[i].id)];
  const std::span<const std::uint8_t> payload = fanout.payload;
  const Time now = queue_.now();
  // A robot that has not started yet (start offsets, staggered starts) is not listening either.
  if (!receiver.alive_ || receiver.incarnation_ != fanout.receivers[i].life || !receiver.started_) {
    ++totals_.dead_drops;
    emit({now, TraceKind::kDrop, fanout.from, receiver.id_, payload.size(), payload, DropReason::kReceiverDead});
    return;
  }
  const RobotRuntime& sender = *robots_[static_cast<std::size_t>(fanout.from)];
  if (!sender.alive_ || sender.incarnation_ != fanout.from_life) {
    ++totals_.sender_dead_drops;
    emit({now, TraceKind::kDrop, fanout.from, receiver.id_, payload.size(), payload, DropReason::kSenderDead});
    return;
  }
  if (stopped_) return;
  receive(receiver, fanout.from, fanout.unicast, payload);
}

void Simulator::count_rejection(RobotRuntime& receiver, Rejection reason) { tally_rejection(receiver.stats_, totals_, reason); }

void Simulator::receive(RobotRuntime& receiver, RobotId source, bool unicast, std::span<const std::uint8_t> payload) {
  const Time now = queue_.now();
  if (const std::optional<Rejection> why = screen(source, receiver.id_, unicast, size(), payload)) {
    count_rejection(receiver, *why);
    emit({now, TraceKind::kDrop, source, receiver.id_, payload.size(), payload, DropReason::kRejected});
    return;
  }
  ++receiver.stats_.messages_received;
  receiver.stats_.bytes_received += payload.size();
  ++totals_.deliveries;
  emit({now, TraceKind::kDeliver, source, receiver.id_, payload.size(), payload, DropReason::kNone});
  receiver.agent_->on_message(source, payload);
}

void Simulator::inject(Time at, RobotId source, RobotId to, Bytes bytes, bool unicast) {
  if (to < 0 || to >= size())
    throw std::invalid_argument("inject: receiver " + std::to_string(to) + " is not a node of the team of " + std::to_string(size()));
  if (at < queue_.now())
    throw std::invalid_argument("inject: time " + std::to_string(at) + " is before now (" + std::to_string(queue_.now()) + ")");
  queue_.schedule_at(at, [this, source, to, unicast, payload = std::move(bytes)] {
    RobotRuntime& receiver = *robots_[static_cast<std::size_t>(to)];
    const Time now = queue_.now();
    if (!receiver.alive_ || !receiver.started_) {
      ++totals_.dead_drops;
      emit({now, TraceKind::kDrop, source, to, payload.size(), payload, DropReason::kReceiverDead});
      return;
    }
    // Nothing from a dead node is delivered after its death, forged or not (an invariant).
    if (source >= 0 && source < size() && !robots_[static_cast<std::size_t>(source)]->alive_) {
      ++totals_.sender_dead_drops;
      emit({now, TraceKind::kDrop, source, to, payload.size(), payload, DropReason::kSenderDead});
      return;
    }
    if (stopped_) return;
    receive(receiver, source, unicast, payload);
  });
}

void Simulator::die(RobotId id) {
  RobotRuntime& rt = *robots_[static_cast<std::size_t>(id)];
  if (!rt.alive_) return;
  rt.alive_ = false;
  ++rt.incarnation_;
  ++rt.stats_.deaths;
  emit({queue_.now(), TraceKind::kDie, id, kBroadcast, 0, {}, DropReason::kNone});
}

void Simulator::revive(RobotId id) {
  RobotRuntime& rt = *robots_[static_cast<std::size_t>(id)];
  if (rt.alive_ || stopped_) return;
  rt.alive_ = true;
  ++rt.incarnation_;
  emit({queue_.now(), TraceKind::kRevive, id, kBroadcast, 0, {}, DropReason::kNone});
  const Time start_at = options_.start_times.empty() ? 0 : options_.start_times[static_cast<std::size_t>(id)];
  if (rt.started_) {
    rt.agent_->on_revive(rt);
  } else if (queue_.now() >= start_at) {
    rt.started_ = true;
    rt.agent_->start(rt);
  }
  if (rt.started_) tell_lost_sensors(id);
}

// In an event of its own, as any sensor failure: the agent is not re-entered from its start.
void Simulator::tell_lost_sensors(RobotId id) {
  auto& lost = lost_while_down_[static_cast<std::size_t>(id)];
  if (lost.empty()) return;
  const std::uint32_t incarnation = robots_[static_cast<std::size_t>(id)]->incarnation_;
  queue_.schedule_in(0, [this, id, incarnation, sensors = std::move(lost)] {
    RobotRuntime& rt = *robots_[static_cast<std::size_t>(id)];
    if (!rt.alive_ || rt.incarnation_ != incarnation || stopped_) {
      auto& again = lost_while_down_[static_cast<std::size_t>(id)];
      again.insert(again.end(), sensors.begin(), sensors.end());  // down again: at the next start
      return;
    }
    for (core::SensorId s : sensors) rt.agent_->on_sensor_failure(s);
  });
  lost.clear();
}

}  // namespace asymtre::distributed

#include "asymtre/distributed/simulator.hpp"

#include <algorithm>
#include <cassert>
#include <stdexcept>

namespace asymtre::distributed {

std::string_view to_string(TraceKind kind) {
  switch (kind) {
    case TraceKind::Send: return "send";
    case TraceKind::Deliver: return "deliver";
    case TraceKind::Drop: return "drop";
    case TraceKind::Die: return "die";
    case TraceKind::Revive: return "revive";
  }
  return "unknown";
}

std::string_view to_string(DropReason reason) {
  switch (reason) {
    case DropReason::None: return "none";
    case DropReason::Loss: return "loss";
    case DropReason::ReceiverDead: return "receiver_dead";
    case DropReason::BadDestination: return "bad_destination";
  }
  return "unknown";
}

std::string SimulatorOptions::validate() const {
  if (std::string e = network.validate(); !e.empty()) return e;
  for (std::size_t i = 0; i < start_times.size(); ++i) {
    if (start_times[i] < 0)
      return "start_times[" + std::to_string(i) + "]: " + std::to_string(start_times[i]) + " must be >= 0";
  }
  return {};
}

std::string SimulatorOptions::validate(int team_size) const {
  if (std::string e = validate(); !e.empty()) return e;
  if (std::string e = network.validate(team_size); !e.empty()) return e;
  if (!start_times.empty() && start_times.size() != static_cast<std::size_t>(team_size))
    return "start_times: " + std::to_string(start_times.size()) + " entries for a team of " +
           std::to_string(team_size);
  return {};
}

// The per-robot Runtime: a view of the simulator tagged with the robot's id and liveness.
class Simulator::RobotRuntime final : public Runtime {
 public:
  RobotRuntime(Simulator& sim, RobotId id, std::unique_ptr<Agent> agent)
      : sim_(sim), id_(id), agent_(std::move(agent)),
        rng_(core::derive_seed(sim.options_.seed, {kRobotStream, static_cast<std::uint64_t>(id)})) {}

  Time now() const override { return sim_.queue_.now(); }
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
    return id.raw();
  }
  bool cancel(TimerId timer) override {
    return timer != kNoTimer && sim_.queue_.cancel(EventId::from_raw(timer));
  }
  core::Rng& rng() override { return rng_; }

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

Simulator::Simulator(SimulatorOptions options) : options_(std::move(options)), medium_(options_.network) {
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
  for (std::size_t from = 0; from < n; ++from)
    for (std::size_t to = 0; to < n; ++to) links_.emplace_back(core::derive_seed(options_.seed, {kLinkStream, from, to}));
  // Outages first, so a robot dying at its start time is dead before it would start.
  for (const Outage& o : options_.network.outages) {
    const RobotId r = o.robot;
    queue_.schedule_at(o.die_at, [this, r] { die(r); });
    if (o.revive_at) queue_.schedule_at(*o.revive_at, [this, r] { revive(r); });
  }
  for (std::size_t i = 0; i < n; ++i) {
    RobotRuntime* rt = robots_[i].get();
    const Time at = options_.start_times.empty() ? 0 : options_.start_times[i];
    queue_.schedule_at(at, [this, rt] {
      if (!rt->alive_ || rt->started_ || stopped_) return;  // a dead robot starts on revival
      rt->started_ = true;
      rt->agent_->start(*rt);
    });
  }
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
    totals_.reason = over_memory_ ? StopReason::MemoryLimit : StopReason::WallLimit;
    return summary();
  }
  totals_.reason = queue_.run(bounded).reason;
  if (over_memory_) totals_.reason = StopReason::MemoryLimit;
  else if (over_time_) totals_.reason = StopReason::WallLimit;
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
  for (const auto& rt : robots_) s.robots.push_back(rt->stats_);
  return s;
}

void Simulator::transmit(RobotId from, RobotId to, Bytes bytes) {
  const Time t = queue_.now();
  const std::size_t n_bytes = bytes.size();
  if (to != kBroadcast && (to < 0 || to >= size() || to == from)) {
    emit({t, TraceKind::Drop, from, to, n_bytes, bytes, DropReason::BadDestination});
    return;
  }
  RobotRuntime& sender = *robots_[static_cast<std::size_t>(from)];
  ++sender.stats_.messages_sent;
  sender.stats_.bytes_sent += n_bytes;
  ++totals_.messages_sent;
  totals_.bytes_sent += n_bytes;
  emit({t, TraceKind::Send, from, to, n_bytes, bytes, DropReason::None});

  const Medium::Transmission tx = medium_.reserve(t, n_bytes);
  // One shared record per transmission: the payload is not copied per receiver, and the whole
  // fan-out is one event group (one heap entry, one callable).
  auto fanout = std::make_shared<Fanout>();
  fanout->from = from;
  fanout->payload = std::move(bytes);
  const std::span<const std::uint8_t> payload = fanout->payload;
  const NetworkOptions& net = options_.network;
  const RobotId first = to == kBroadcast ? 0 : to;
  const RobotId last = to == kBroadcast ? size() - 1 : to;
  pending_.clear();
  for (RobotId r = first; r <= last; ++r) {
    if (r == from) continue;
    RobotRuntime& receiver = *robots_[static_cast<std::size_t>(r)];
    // Always draw loss then jitter, so changing one parameter leaves the other's draws intact.
    core::Rng& link = link_rng(from, r);
    const bool lost = link.bernoulli(net.loss_probability);
    const Time jitter = net.jitter.draw(link);
    if (lost || !receiver.alive_) {
      ++(lost ? totals_.losses : totals_.dead_drops);
      if (lost) ++receiver.stats_.messages_lost;
      emit({t, TraceKind::Drop, from, r, n_bytes, payload, lost ? DropReason::Loss : DropReason::ReceiverDead});
      continue;
    }
    pending_.push_back({tx.end + jitter + net.processing_delay, r, receiver.incarnation_});
  }
  if (pending_.empty()) return;
  // In delivery order (ties by receiver id = the order they were drawn in), so each delivery
  // reads the entry next to the previous one. The group's events keep the (time, draw order)
  // order that one schedule_at per receiver had.
  std::sort(pending_.begin(), pending_.end(), [](const PendingDelivery& a, const PendingDelivery& b) {
    return a.at != b.at ? a.at < b.at : a.to < b.to;
  });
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
  queue_.schedule_group(group_times_, [this, fanout = std::move(fanout)](std::uint32_t i) { deliver(*fanout, i); });
}

void Simulator::deliver(const Fanout& fanout, std::uint32_t i) {
  --in_flight_;
  RobotRuntime& receiver = *robots_[static_cast<std::size_t>(fanout.receivers[i].id)];
  const std::span<const std::uint8_t> payload = fanout.payload;
  const Time now = queue_.now();
  if (!receiver.alive_ || receiver.incarnation_ != fanout.receivers[i].life) {
    ++totals_.dead_drops;
    emit({now, TraceKind::Drop, fanout.from, receiver.id_, payload.size(), payload, DropReason::ReceiverDead});
    return;
  }
  if (stopped_) return;
  ++receiver.stats_.messages_received;
  receiver.stats_.bytes_received += payload.size();
  ++totals_.deliveries;
  emit({now, TraceKind::Deliver, fanout.from, receiver.id_, payload.size(), payload, DropReason::None});
  receiver.agent_->on_message(fanout.from, payload);
}

void Simulator::die(RobotId id) {
  RobotRuntime& rt = *robots_[static_cast<std::size_t>(id)];
  if (!rt.alive_) return;
  rt.alive_ = false;
  ++rt.incarnation_;
  ++rt.stats_.deaths;
  emit({queue_.now(), TraceKind::Die, id, kBroadcast, 0, {}, DropReason::None});
}

void Simulator::revive(RobotId id) {
  RobotRuntime& rt = *robots_[static_cast<std::size_t>(id)];
  if (rt.alive_ || stopped_) return;
  rt.alive_ = true;
  ++rt.incarnation_;
  emit({queue_.now(), TraceKind::Revive, id, kBroadcast, 0, {}, DropReason::None});
  const Time start_at = options_.start_times.empty() ? 0 : options_.start_times[static_cast<std::size_t>(id)];
  if (rt.started_) {
    rt.agent_->on_revive(rt);
  } else if (queue_.now() >= start_at) {
    rt.started_ = true;
    rt.agent_->start(rt);
  }
}

}  // namespace asymtre::distributed

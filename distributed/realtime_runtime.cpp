#include "asymtre/distributed/realtime_runtime.hpp"

#include <cassert>
#include <stdexcept>
#include <thread>

#include "asymtre/distributed/hosting.hpp"
#include "asymtre/distributed/screening.hpp"

namespace asymtre::distributed {

namespace {

// What the simulator models and a real clock cannot: refused rather than silently ignored.
std::string unsupported(const SimulatorOptions& o) {
  const std::string why = " is the simulator's alone (the real-time runtime runs on the machine's own timing)";
  if (o.network.medium != MediumModel::kIdeal) return "network.medium" + why;
  if (o.network.cpu.serial) return "network.cpu" + why;
  if (o.network.jitter.kind != JitterKind::kNone) return "network.jitter" + why;
  if (!o.faults.partitions.empty()) return "faults.partitions" + why;
  if (!o.faults.spikes.empty()) return "faults.latency_spikes" + why;
  if (o.faults.burst) return "faults.burst" + why;
  return "";
}

}  // namespace

class RealtimeTeam::RobotRuntime final : public Runtime {
 public:
  RobotRuntime(RealtimeTeam& team, RobotId id, std::unique_ptr<Agent> agent, Time offset)
      : team_(team),
        id_(id),
        agent_(std::move(agent)),
        offset_(offset),
        rng_(core::derive_seed(team.options_.seed, {kRobotStream, static_cast<std::uint64_t>(id)})) {}

  Time now() const override { return team_.now() + offset_; }
  // The mission start reaches every robot at the team's time 0, each on its own clock.
  Time mission_start() const override { return offset_; }
  RobotId self() const override { return id_; }
  void broadcast(Bytes bytes) override {
    if (active()) team_.transmit(id_, kBroadcast, std::move(bytes));
  }
  void send(RobotId to, Bytes bytes) override {
    if (active()) team_.transmit(id_, to, std::move(bytes));
  }
  TimerId schedule(Time delay, std::function<void()> fn) override {
    assert(delay >= 0 && "negative timer delay");
    if (!active()) return kNoTimer;
    const std::uint32_t life = incarnation_;
    const Time base = team_.now();
    const Time due = delay > kForever - base ? kForever : base + std::max<Time>(0, delay);
    return TimerId(team_.post(due, [this, life, fn = std::move(fn)] {
      if (!alive_ || incarnation_ != life || team_.stopped_) return;
      ++stats_.timers_fired;
      fn();
    }));
  }
  bool cancel(TimerId timer) override { return timer != kNoTimer && team_.cancel(timer.value()); }
  // The work ran inside the callback that calls this: its real time has passed already.
  void compute(Time /*modelled*/, std::function<void()> then) override { schedule(0, std::move(then)); }
  core::Rng& rng() override { return rng_; }
  void mark(Moment moment) override {
    if (active()) team_.on_mark(id_, moment);
  }
  void reject(Rejection reason) override {
    if (active()) team_.count_rejection(*this, reason);
  }

  bool active() const { return alive_ && !team_.stopped_; }

  RealtimeTeam& team_;
  RobotId id_;
  std::unique_ptr<Agent> agent_;
  Time offset_;
  core::Rng rng_;
  bool alive_ = true;
  bool started_ = false;
  std::uint32_t incarnation_ = 0;
  RobotStats stats_;
};

RealtimeTeam::RealtimeTeam(SimulatorOptions options) : options_(std::move(options)) {
  if (std::string e = options_.validate(); !e.empty()) throw std::invalid_argument(e);
  const RealtimeOptions rt = options_.realtime.value_or(RealtimeOptions{});
  if (std::string e = rt.validate(); !e.empty()) throw std::invalid_argument(e);
  if (std::string e = unsupported(options_); !e.empty()) throw std::invalid_argument(e);
  rate_ = rt.clock_rate;
}

RealtimeTeam::~RealtimeTeam() = default;

RobotId RealtimeTeam::add_agent(std::unique_ptr<Agent> agent) {
  if (begun_) throw std::logic_error("RealtimeTeam::add_agent after run()");
  if (!agent) throw std::invalid_argument("RealtimeTeam::add_agent: null agent");
  const auto id = static_cast<RobotId>(robots_.size());
  const double max_offset = options_.realtime.value_or(RealtimeOptions{}).clock_offset_max;
  core::Rng clock(core::derive_seed(options_.seed, {kClockStream, static_cast<std::uint64_t>(id)}));
  const Time offset = static_cast<Time>(clock.below(static_cast<std::uint64_t>(seconds(max_offset)) + 1));
  robots_.push_back(std::make_unique<RobotRuntime>(*this, id, std::move(agent), offset));
  return id;
}

bool RealtimeTeam::alive(RobotId id) const { return robots_.at(static_cast<std::size_t>(id))->alive_; }
Runtime& RealtimeTeam::runtime(RobotId id) { return *robots_.at(static_cast<std::size_t>(id)); }

Time RealtimeTeam::now() const {
  if (!begun_) return 0;
  if (stopped_at_) return *stopped_at_;
  const double us = std::chrono::duration<double, std::micro>(Clock::now() - origin_).count();
  return static_cast<Time>(us * rate_);
}

void RealtimeTeam::sleep_until(Time due) const {
  const auto real =
      origin_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::micro>(static_cast<double>(due) / rate_));
  std::this_thread::sleep_until(real);
}

std::uint64_t RealtimeTeam::post(Time due, std::function<void()> fn) {
  const std::uint64_t id = next_seq_++;
  heap_.push({due, id});
  pending_.emplace(id, std::move(fn));
  return id;
}

bool RealtimeTeam::cancel(std::uint64_t id) { return pending_.erase(id) != 0; }

void RealtimeTeam::at(Time at, std::function<void()> fn) {
  if (begun_ && at < now()) at = now();
  post(at, std::move(fn));
}

bool RealtimeTeam::skip_cancelled() {
  while (!heap_.empty() && !pending_.count(heap_.top().seq)) heap_.pop();
  return !heap_.empty();
}

std::optional<Time> RealtimeTeam::next_time() {
  if (!skip_cancelled()) return std::nullopt;
  return heap_.top().due;
}

void RealtimeTeam::begin() {
  if (std::string e = options_.validate(size()); !e.empty()) throw std::invalid_argument(e);
  begun_ = true;
  origin_ = Clock::now();
  const std::size_t n = robots_.size();
  links_.clear();
  links_.reserve(n * n);
  for (std::size_t from = 0; from < n; ++from)
    for (std::size_t to = 0; to < n; ++to) links_.emplace_back(core::derive_seed(options_.seed, {kLinkStream, from, to}));
  for (const Outage& o : options_.network.outages) {
    const RobotId r = o.robot;
    at(o.die_at, [this, r] { die(r); });
    if (o.revive_at) at(*o.revive_at, [this, r] { revive(r); });
  }
  schedule_faults();
  for (const Injection& in : options_.injections)
    at(in.at, [this, in] {
      RobotRuntime& receiver = *robots_[static_cast<std::size_t>(in.to)];
      const bool source_is_node = in.source >= 0 && in.source < size();
      if (source_is_node && !robots_[static_cast<std::size_t>(in.source)]->alive_) {
        ++totals_.sender_dead_drops;
        emit({now(), TraceKind::kDrop, in.source, in.to, in.bytes.size(), in.bytes, DropReason::kSenderDead});
        return;
      }
      receive(in.source, in.to, 0, receiver.incarnation_, in.unicast, in.bytes, false);
    });
  for (std::size_t i = 0; i < n; ++i) {
    const auto id = static_cast<RobotId>(i);
    at(start_time(options_, i), [this, id] {
      RobotRuntime& rt = *robots_[static_cast<std::size_t>(id)];
      if (!rt.alive_ || rt.started_ || stopped_) return;  // a dead robot starts on revival
      start_robot(id);
    });
  }
}

void RealtimeTeam::start_robot(RobotId id) {
  RobotRuntime& rt = *robots_[static_cast<std::size_t>(id)];
  rt.started_ = true;
  on_mark(id, Moment::kStart);
  if (!rt.alive_) return;  // killed before its negotiation
  rt.agent_->start(rt);
  tell_lost_sensors(id);
}

SimulationSummary RealtimeTeam::run(const RunLimits& limits) {
  if (!begun_) begin();
  const bool walled = options_.max_wall_seconds > 0.0;
  const auto deadline = origin_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.max_wall_seconds));
  std::uint64_t in_call = 0;
  while (true) {
    if (walled && Clock::now() >= deadline) {
      totals_.reason = StopReason::kWallLimit;
      break;
    }
    if (executed_ >= options_.max_events || in_call >= limits.max_events) {
      totals_.reason = StopReason::kEventLimit;
      break;
    }
    if (!skip_cancelled()) {
      totals_.reason = StopReason::kQuiet;
      break;
    }
    const Entry top = heap_.top();
    if (top.due > limits.until) {
      if (limits.until != kForever && now() < limits.until) sleep_until(limits.until);
      totals_.reason = StopReason::kTimeLimit;
      break;
    }
    if (top.due > now()) {
      // Wake at the event or the wall limit, whichever comes first, and look again.
      if (walled) {
        const Time wall = static_cast<Time>(std::chrono::duration<double, std::micro>(deadline - origin_).count() * rate_);
        sleep_until(std::min(top.due, wall));
      } else {
        sleep_until(top.due);
      }
      continue;
    }
    heap_.pop();
    auto it = pending_.find(top.seq);
    std::function<void()> fn = std::move(it->second);
    pending_.erase(it);
    ++executed_;
    ++in_call;
    fn();
    if (limits.stop_when && limits.stop_when()) {
      totals_.reason = StopReason::kPredicate;
      break;
    }
  }
  return summary();
}

void RealtimeTeam::stop() {
  if (stopped_) return;
  stopped_at_ = now();
  stopped_ = true;
  for (auto& rt : robots_) rt->agent_->on_stop();
}

SimulationSummary RealtimeTeam::summary() const {
  SimulationSummary s = totals_;
  s.final_time = now();
  s.events_executed = executed_;
  for (const auto& rt : robots_) {
    s.robots.push_back(rt->stats_);
    s.robots.back().alive = rt->alive_;
  }
  for (std::string& line : triggers_.not_applied()) s.faults_not_applied.push_back(std::move(line));
  return s;
}

void RealtimeTeam::transmit(RobotId from, RobotId to, Bytes bytes) {
  const Time t = now();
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
  auto payload = std::make_shared<const Bytes>(std::move(bytes));
  const bool unicast = to != kBroadcast;
  for (RobotId r = unicast ? to : 0; r <= (unicast ? to : size() - 1); ++r) {
    if (r == from) continue;
    RobotRuntime& receiver = *robots_[static_cast<std::size_t>(r)];
    const double loss = options_.network.loss_probability;
    const bool lost = loss > 0.0 && links_[static_cast<std::size_t>(from) * robots_.size() + static_cast<std::size_t>(r)].bernoulli(loss);
    if (lost || !receiver.alive_) {
      ++(lost ? totals_.losses : totals_.dead_drops);
      if (lost) ++receiver.stats_.messages_lost;
      emit({t, TraceKind::kDrop, from, r, n_bytes, *payload, lost ? DropReason::kLoss : DropReason::kReceiverDead});
      continue;
    }
    post(t, [this, from, r, from_life = sender.incarnation_, to_life = receiver.incarnation_, unicast, payload] {
      receive(from, r, from_life, to_life, unicast, *payload, true);
    });
  }
}

void RealtimeTeam::receive(RobotId source, RobotId to, std::uint32_t from_life, std::uint32_t to_life, bool unicast, const Bytes& payload,
                           bool check_sender_life) {
  RobotRuntime& receiver = *robots_[static_cast<std::size_t>(to)];
  const Time t = now();
  if (!receiver.alive_ || receiver.incarnation_ != to_life || !receiver.started_) {
    ++totals_.dead_drops;
    emit({t, TraceKind::kDrop, source, to, payload.size(), payload, DropReason::kReceiverDead});
    return;
  }
  if (check_sender_life) {
    const RobotRuntime& sender = *robots_[static_cast<std::size_t>(source)];
    if (!sender.alive_ || sender.incarnation_ != from_life) {
      ++totals_.sender_dead_drops;
      emit({t, TraceKind::kDrop, source, to, payload.size(), payload, DropReason::kSenderDead});
      return;
    }
  }
  if (stopped_) return;
  if (const std::optional<Rejection> why = screen(source, to, unicast, size(), payload)) {
    count_rejection(receiver, *why);
    emit({t, TraceKind::kDrop, source, to, payload.size(), payload, DropReason::kRejected});
    return;
  }
  ++receiver.stats_.messages_received;
  receiver.stats_.bytes_received += payload.size();
  ++totals_.deliveries;
  emit({t, TraceKind::kDeliver, source, to, payload.size(), payload, DropReason::kNone});
  receiver.agent_->on_message(source, payload);
}

void RealtimeTeam::count_rejection(RobotRuntime& receiver, Rejection reason) { tally_rejection(receiver.stats_, totals_, reason); }

void RealtimeTeam::die(RobotId id) {
  RobotRuntime& rt = *robots_[static_cast<std::size_t>(id)];
  if (!rt.alive_) return;
  rt.alive_ = false;
  ++rt.incarnation_;
  ++rt.stats_.deaths;
  emit({now(), TraceKind::kDie, id, kBroadcast, 0, {}, DropReason::kNone});
}

void RealtimeTeam::revive(RobotId id) {
  RobotRuntime& rt = *robots_[static_cast<std::size_t>(id)];
  if (rt.alive_ || stopped_) return;
  rt.alive_ = true;
  ++rt.incarnation_;
  emit({now(), TraceKind::kRevive, id, kBroadcast, 0, {}, DropReason::kNone});
  const Time start_at = options_.start_times.empty() ? 0 : options_.start_times[static_cast<std::size_t>(id)];
  if (rt.started_) {
    rt.agent_->on_revive(rt);
    tell_lost_sensors(id);
  } else if (now() >= start_at) {
    start_robot(id);
  }
}

void RealtimeTeam::record(AppliedFault::Kind kind, RobotId robot, core::SensorId sensor, const When* when) {
  totals_.faults.push_back({kind, to_seconds(now()), robot, sensor, when ? when->to_string() : std::string()});
}

void RealtimeTeam::at_when(RobotId robot, const When& when, std::function<void()> fire, bool immediate) {
  if (when.moment) triggers_.add(robot, *when.moment, when.seconds, std::move(fire), immediate);
  else at(seconds(when.seconds), std::move(fire));
}

void RealtimeTeam::kill(RobotId robot, const When& when, std::optional<double> revive_after) {
  at_when(
      robot, when,
      [this, robot, when, revive_after] {
        if (!robots_[static_cast<std::size_t>(robot)]->alive_) return;
        die(robot);
        record(AppliedFault::Kind::kDeath, robot, -1, &when);
        if (revive_after)
          at(now() + seconds(*revive_after), [this, robot] {
            if (robots_[static_cast<std::size_t>(robot)]->alive_ || stopped_) return;
            revive(robot);
            record(AppliedFault::Kind::kRevival, robot, -1, nullptr);
          });
      },
      true);
}

void RealtimeTeam::fail_sensor(RobotId robot, core::SensorId sensor, const When& when) {
  at_when(
      robot, when,
      [this, robot, sensor, when] {
        RobotRuntime& rt = *robots_[static_cast<std::size_t>(robot)];
        record(AppliedFault::Kind::kSensorFailure, robot, sensor, &when);
        if (rt.alive_ && rt.started_ && !stopped_) rt.agent_->on_sensor_failure(sensor);
        else lost_while_down_[static_cast<std::size_t>(robot)].push_back(sensor);
      },
      false);
}

void RealtimeTeam::schedule_faults() {
  const FaultSchedule& f = options_.faults;
  triggers_.resize(robots_.size());
  lost_while_down_.assign(robots_.size(), {});
  for (const RobotDeath& d : f.deaths) kill(d.robot, d.when, d.revive_after);
  if (f.base_death) {
    if (options_.base == kBroadcast) totals_.faults_not_applied.push_back("base_death: the method has no base station");
    else kill(options_.base, *f.base_death, std::nullopt);
  }
  for (const SensorFailure& sf : f.sensor_failures) fail_sensor(sf.robot, sf.sensor, sf.when);
}

void RealtimeTeam::tell_lost_sensors(RobotId id) {
  auto& lost = lost_while_down_[static_cast<std::size_t>(id)];
  if (lost.empty()) return;
  const std::uint32_t life = robots_[static_cast<std::size_t>(id)]->incarnation_;
  at(now(), [this, id, life, sensors = std::move(lost)] {
    RobotRuntime& rt = *robots_[static_cast<std::size_t>(id)];
    if (!rt.alive_ || rt.incarnation_ != life || stopped_) {
      auto& again = lost_while_down_[static_cast<std::size_t>(id)];
      again.insert(again.end(), sensors.begin(), sensors.end());
      return;
    }
    for (core::SensorId s : sensors) rt.agent_->on_sensor_failure(s);
  });
  lost.clear();
}

void RealtimeTeam::on_mark(RobotId id, Moment moment) {
  triggers_.mark(id, moment, now(), [this](Time delay, std::function<void()> fire) { at(now() + delay, std::move(fire)); });
}

}  // namespace asymtre::distributed

#include "asymtre/distributed/dds_runtime.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include <dds/dds.h>

#include "asymtre/distributed/hosting.hpp"
#include "asymtre/distributed/screening.hpp"
#include "asymtre_msgs.h"  // idlc_generate, in the build tree

namespace asymtre::distributed {

namespace {

using Frame = asymtre_msgs_msg_dds__Frame_;
using Presence = asymtre_msgs_msg_dds__Presence_;
using Guid = std::array<std::uint8_t, 16>;

constexpr RobotId kNoSource = -2;  // a frame from a participant that announced no presence
constexpr std::uint32_t kTakeBatch = 32;

dds_entity_t check(dds_entity_t e, const char* what) {
  if (e < 0) throw std::runtime_error(std::string("dds: ") + what + ": " + dds_strretcode(e));
  return e;
}

dds_duration_t nanos(double real_seconds) { return static_cast<dds_duration_t>(std::llround(real_seconds * 1e9)); }

std::string range_error(const char* field, double value, double lo, double hi) {
  if (std::isfinite(value) && value >= lo && value <= hi) return "";
  std::ostringstream m;
  m << field << ": " << value << " is outside [" << lo << ", " << hi << "]";
  return m.str();
}

}  // namespace

std::string DdsOptions::validate() const {
  if (team_size < 2 || team_size > kMaxDdsTeam)
    return "team_size: " + std::to_string(team_size) + " is outside [2, " + std::to_string(kMaxDdsTeam) + "]";
  if (self < 0 || self >= team_size) return "self: robot " + std::to_string(self) + " is not in a team of " + std::to_string(team_size);
  if (domain_id < 0 || domain_id > kMaxDdsDomain)
    return "domain_id: " + std::to_string(domain_id) + " is outside [0, " + std::to_string(kMaxDdsDomain) + "]";
  for (const std::string& e : {range_error("clock_rate", clock_rate, 0.01, 100.0), range_error("lease", lease, 0.05, 60.0),
                               range_error("discovery_timeout", discovery_timeout, 0.1, 600.0), range_error("linger", linger, 0.0, 60.0),
                               range_error("deadline", deadline, 0.1, 86400.0)})
    if (!e.empty()) return e;
  return "";
}

std::string loopback_config(int team_size) {
  return "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast></General>"
         "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>" +
         std::to_string(2 * team_size + 2) +
         "</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";
}
std::string broadcast_topic() { return "rt/asymtre/broadcast"; }
std::string inbox_topic(RobotId robot) { return "rt/asymtre/r" + std::to_string(robot) + "/inbox"; }
std::string presence_topic() { return "rt/asymtre/presence"; }
std::string team_partition(std::uint32_t team_key) { return "asymtre_" + std::to_string(team_key); }

struct DdsRuntime::Dds {
  struct Peer {
    bool seen = false;   // a presence arrived
    bool alive = false;  // ... and its writer is alive
    bool idle = false;
    std::uint32_t life = 0;
    Guid participant{};
  };
  dds_entity_t domain = 0, participant = 0, publisher = 0, subscriber = 0, waitset = 0;
  dds_entity_t frame_topic = 0, presence_topic = 0;
  dds_entity_t broadcast_writer = 0, broadcast_reader = 0, inbox_reader = 0;
  dds_entity_t presence_writer = 0, presence_reader = 0;
  std::vector<dds_entity_t> inbox_writers;  // by addressee (0 for self)
  std::vector<Peer> peers;
  std::map<dds_instance_handle_t, RobotId> sources;  // publication -> robot, once bound
  std::uint32_t life = 0;
  bool idle_published = false, presence_written = false;

  ~Dds() {
    if (participant > 0) dds_delete(participant);
    if (domain > 0) dds_delete(domain);
  }

  static Guid guid_of(const dds_guid_t& g) {
    Guid out{};
    std::memcpy(out.data(), g.v, out.size());
    return out;
  }
  // The participant a publication matched by `reader` belongs to.
  static std::optional<Guid> participant_of(dds_entity_t reader, dds_instance_handle_t publication) {
    dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, publication);
    if (!ep) return std::nullopt;
    const Guid g = guid_of(ep->participant_key);
    dds_builtintopic_free_endpoint(ep);
    return g;
  }
  RobotId source_of(dds_entity_t reader, dds_instance_handle_t publication) {
    if (auto it = sources.find(publication); it != sources.end()) return it->second;
    const std::optional<Guid> g = participant_of(reader, publication);
    if (!g) return kNoSource;
    for (std::size_t r = 0; r < peers.size(); ++r)
      if (peers[r].seen && peers[r].participant == *g) return sources[publication] = static_cast<RobotId>(r);
    return kNoSource;  // not cached: its presence may come later
  }
};

DdsRuntime::DdsRuntime(const DdsOptions& options, Agent& agent)
    : options_(options),
      agent_(agent),
      dds_(std::make_unique<Dds>()),
      rng_(core::derive_seed(options.seed, {kRobotStream, static_cast<std::uint64_t>(options.self)})) {
  if (std::string e = options_.validate(); !e.empty()) throw std::invalid_argument(e);
  core::Rng clock(core::derive_seed(options_.seed, {kClockStream, static_cast<std::uint64_t>(options_.self)}));
  offset_ = static_cast<Time>(clock.below(static_cast<std::uint64_t>(seconds(1000.0)) + 1));
  // A new incarnation per process: a restarted robot is told apart from its previous life.
  dds_->life = static_cast<std::uint32_t>(std::chrono::system_clock::now().time_since_epoch().count() & 0x7fffffff) | 1u;
  const int n = options_.team_size;
  Dds& d = *dds_;
  d.peers.assign(static_cast<std::size_t>(n), {});
  const auto domain = static_cast<dds_domainid_t>(options_.domain_id);
  d.domain = check(dds_create_domain(domain, loopback_config(n).c_str()), "create_domain (loopback configuration)");
  d.participant = check(dds_create_participant(domain, nullptr, nullptr), "create_participant");
  d.frame_topic = check(dds_create_topic(d.participant, &asymtre_msgs_msg_dds__Frame__desc, broadcast_topic().c_str(), nullptr, nullptr),
                        "create_topic broadcast");
  d.presence_topic =
      check(dds_create_topic(d.participant, &asymtre_msgs_msg_dds__Presence__desc, presence_topic().c_str(), nullptr, nullptr),
            "create_topic presence");

  dds_qos_t* partition = dds_create_qos();
  const std::string team = team_partition(options_.team_key);
  dds_qset_partition1(partition, team.c_str());
  d.publisher = check(dds_create_publisher(d.participant, partition, nullptr), "create_publisher");
  d.subscriber = check(dds_create_subscriber(d.participant, partition, nullptr), "create_subscriber");
  dds_delete_qos(partition);

  // Negotiation: best effort, a deep enough reader history that a burst is not overwritten
  // before the loop takes it.
  dds_qos_t* frames = dds_create_qos();
  if (options_.reliable) {
    dds_qset_reliability(frames, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_history(frames, DDS_HISTORY_KEEP_ALL, 0);
  } else {
    dds_qset_reliability(frames, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(frames, DDS_HISTORY_KEEP_LAST, 256);
  }
  d.broadcast_writer = check(dds_create_writer(d.publisher, d.frame_topic, frames, nullptr), "create_writer broadcast");
  d.broadcast_reader = check(dds_create_reader(d.subscriber, d.frame_topic, frames, nullptr), "create_reader broadcast");
  d.inbox_writers.assign(static_cast<std::size_t>(n), 0);
  for (RobotId r = 0; r < n; ++r) {
    const dds_entity_t topic =
        check(dds_create_topic(d.participant, &asymtre_msgs_msg_dds__Frame__desc, inbox_topic(r).c_str(), nullptr, nullptr),
              "create_topic inbox");
    if (r == options_.self) d.inbox_reader = check(dds_create_reader(d.subscriber, topic, frames, nullptr), "create_reader inbox");
    else
      d.inbox_writers[static_cast<std::size_t>(r)] = check(dds_create_writer(d.publisher, topic, frames, nullptr), "create_writer inbox");
  }
  dds_delete_qos(frames);

  // Presence: reliable and transient-local (a late robot learns who is up), one sample per
  // robot; the writer's automatic liveliness is asserted by Cyclone while the process runs.
  dds_qos_t* presence = dds_create_qos();
  dds_qset_reliability(presence, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(presence, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(presence, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_liveliness(presence, DDS_LIVELINESS_AUTOMATIC, nanos(options_.lease));
  d.presence_writer = check(dds_create_writer(d.publisher, d.presence_topic, presence, nullptr), "create_writer presence");
  d.presence_reader = check(dds_create_reader(d.subscriber, d.presence_topic, presence, nullptr), "create_reader presence");
  dds_delete_qos(presence);

  d.waitset = check(dds_create_waitset(d.participant), "create_waitset");
  for (dds_entity_t reader : {d.broadcast_reader, d.inbox_reader, d.presence_reader}) {
    check(dds_set_status_mask(reader, DDS_DATA_AVAILABLE_STATUS), "set_status_mask");
    check(dds_waitset_attach(d.waitset, reader, reader), "waitset_attach");
  }
}

DdsRuntime::~DdsRuntime() = default;

double DdsRuntime::real_seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - origin_).count(); }

Time DdsRuntime::now() const { return static_cast<Time>(real_seconds() * 1e6 * options_.clock_rate) + offset_; }

void DdsRuntime::publish_presence(bool idle) {
  Dds& d = *dds_;
  if (d.presence_written && d.idle_published == idle) return;
  Presence p{};
  p.robot = options_.self;
  p.life = d.life;
  p.idle = idle;
  check(dds_write(d.presence_writer, &p), "write presence");
  d.presence_written = true;
  d.idle_published = idle;
}

void DdsRuntime::broadcast(Bytes bytes) {
  if (started_ && !stopped_) write_frame(kBroadcast, bytes);
}

void DdsRuntime::send(RobotId to, Bytes bytes) {
  if (started_ && !stopped_ && to >= 0 && to < options_.team_size && to != options_.self) write_frame(to, bytes);
}

void DdsRuntime::write_frame(RobotId to, Bytes& bytes) {
  Frame f{};
  f.from = options_.self;
  f.to = to;
  f.life = dds_->life;
  f.payload._buffer = bytes.data();
  f.payload._length = static_cast<std::uint32_t>(bytes.size());
  f.payload._maximum = f.payload._length;
  f.payload._release = false;
  const dds_entity_t writer = to == kBroadcast ? dds_->broadcast_writer : dds_->inbox_writers[static_cast<std::size_t>(to)];
  if (dds_write(writer, &f) < 0) return;  // best effort: a failed write is a lost message
  ++summary_.stats.messages_sent;
  summary_.stats.bytes_sent += bytes.size();
}

TimerId DdsRuntime::schedule(Time delay, std::function<void()> fn) {
  if (stopped_) return kNoTimer;
  const Time base = now();
  const Time due = delay > kForever - base ? kForever : base + std::max<Time>(0, delay);
  const std::uint64_t id = next_seq_++;
  heap_.push_back({due, id});
  std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
  pending_.emplace(id, std::move(fn));
  return TimerId(id);
}

bool DdsRuntime::cancel(TimerId timer) { return timer != kNoTimer && pending_.erase(timer.value()) != 0; }

void DdsRuntime::reject(Rejection reason) { ++summary_.stats.rejected[static_cast<std::size_t>(reason)]; }

void DdsRuntime::run_due_timers() {
  while (!heap_.empty() && !stopped_) {
    const Timer top = heap_.front();
    auto it = pending_.find(top.seq);
    if (it == pending_.end()) {
      std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
      heap_.pop_back();
      continue;
    }
    if (top.due > now()) return;
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
    heap_.pop_back();
    std::function<void()> fn = std::move(it->second);
    pending_.erase(it);
    ++summary_.stats.timers_fired;
    fn();
  }
}

void DdsRuntime::deliver(RobotId source, bool unicast, const Bytes& payload) {
  if (stopped_) return;
  if (!started_) {
    early_.push_back({source, {unicast, payload}});
    return;
  }
  if (const std::optional<Rejection> why = screen(source, options_.self, unicast, options_.team_size, payload)) {
    reject(*why);
    return;
  }
  ++summary_.stats.messages_received;
  summary_.stats.bytes_received += payload.size();
  agent_.on_message(source, payload);
}

void DdsRuntime::take_frames(bool inbox) {
  Dds& d = *dds_;
  const dds_entity_t reader = inbox ? d.inbox_reader : d.broadcast_reader;
  while (!stopped_) {
    std::array<void*, kTakeBatch> samples{};
    std::array<dds_sample_info_t, kTakeBatch> infos{};
    const dds_return_t got = dds_take(reader, samples.data(), infos.data(), kTakeBatch, kTakeBatch);
    if (got <= 0) return;
    // Copied out before any agent runs: the loan goes back first.
    const double at = real_seconds();
    for (dds_return_t i = 0; i < got; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (!infos[k].valid_data) continue;
      const auto* f = static_cast<const Frame*>(samples[k]);
      unresolved_.push_back(
          {inbox, infos[k].publication_handle, f->life, at, Bytes(f->payload._buffer, f->payload._buffer + f->payload._length)});
    }
    dds_return_loan(reader, samples.data(), got);
    last_frame_at_ = at;
    deliver_resolved();
  }
}

void DdsRuntime::deliver_resolved() {
  Dds& d = *dds_;
  // A frame can come before its sender's presence (two topics, no order between them): it
  // waits for it, in arrival order, for up to a lease; then its sender is unknown.
  std::vector<std::pair<RobotId, Pending>> out;
  std::size_t kept = 0;
  const double now_s = real_seconds();
  for (std::size_t i = 0; i < unresolved_.size(); ++i) {
    Pending& f = unresolved_[i];
    const RobotId source = d.source_of(f.inbox ? d.inbox_reader : d.broadcast_reader, f.publication);
    if (source == kNoSource && now_s - f.arrived < options_.lease) {
      if (kept != i) unresolved_[kept] = std::move(f);  // never a self-move: it would empty the bytes
      ++kept;
      continue;
    }
    out.push_back({source, std::move(f)});
  }
  unresolved_.resize(kept);
  for (auto& [source, f] : out) {
    if (source == options_.self) continue;  // our own broadcast, read back
    if (source >= 0) {
      const Dds::Peer& p = d.peers[static_cast<std::size_t>(source)];
      // A frame of an earlier life, or from a robot whose liveliness is gone, is stale.
      if (!p.alive || f.life != p.life) {
        ++summary_.stats.messages_lost;
        continue;
      }
    }
    deliver(source, f.inbox, f.bytes);
  }
}

void DdsRuntime::take_presence() {
  Dds& d = *dds_;
  while (true) {
    std::array<void*, kTakeBatch> samples{};
    std::array<dds_sample_info_t, kTakeBatch> infos{};
    const dds_return_t got = dds_take(d.presence_reader, samples.data(), infos.data(), kTakeBatch, kTakeBatch);
    if (got <= 0) return;
    for (dds_return_t i = 0; i < got; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const auto* p = static_cast<const Presence*>(samples[k]);
      if (p->robot < 0 || p->robot >= options_.team_size) continue;
      Dds::Peer& peer = d.peers[static_cast<std::size_t>(p->robot)];
      if (infos[k].valid_data) {
        const std::optional<Guid> g = Dds::participant_of(d.presence_reader, infos[k].publication_handle);
        if (!g) continue;
        // The first participant to announce a robot is that robot for this run; a new life
        // of it (a restarted process) takes over once the old one is gone.
        if (peer.seen && peer.participant != *g && peer.alive) continue;
        if (peer.participant != *g)
          for (auto it = d.sources.begin(); it != d.sources.end();) it = it->second == p->robot ? d.sources.erase(it) : std::next(it);
        peer.seen = peer.alive = true;
        peer.participant = *g;
        peer.life = p->life;
        peer.idle = p->idle;
      } else if (infos[k].instance_state != DDS_IST_ALIVE && peer.alive) {
        // Its writer's lease expired, or it left (deleted its writer): its frames are dropped
        // from now on. A robot that was busy when this happened died.
        peer.alive = false;
        if (p->robot != options_.self && !peer.idle)
          summary_.losses.push_back({p->robot, started_ ? to_seconds(mission_time(*this)) : 0.0});
      }
    }
    dds_return_loan(d.presence_reader, samples.data(), got);
  }
}

void DdsRuntime::poll(double max_wait_seconds) {
  dds_waitset_wait(dds_->waitset, nullptr, 0, nanos(std::max(0.0, max_wait_seconds)));
  take_presence();
  deliver_resolved();
  take_frames(false);
  take_frames(true);
}

bool DdsRuntime::discovered() const {
  const Dds& d = *dds_;
  for (const Dds::Peer& p : d.peers)
    if (!p.seen) return false;
  const auto n = static_cast<std::uint32_t>(options_.team_size);
  dds_publication_matched_status_t st{};
  if (dds_get_publication_matched_status(d.broadcast_writer, &st) < 0 || st.current_count < n) return false;  // n - 1 peers and itself
  for (RobotId r = 0; r < options_.team_size; ++r) {
    if (r == options_.self) continue;
    if (dds_get_publication_matched_status(d.inbox_writers[static_cast<std::size_t>(r)], &st) < 0 || st.current_count < 1) return false;
  }
  return true;
}

bool DdsRuntime::team_idle() const {
  for (std::size_t r = 0; r < dds_->peers.size(); ++r) {
    const Dds::Peer& p = dds_->peers[r];
    if (static_cast<RobotId>(r) != options_.self && p.alive && !p.idle) return false;
  }
  return true;
}

DdsSummary DdsRuntime::run() {
  if (started_ || stopped_) throw std::logic_error("DdsRuntime::run: once only");
  origin_ = std::chrono::steady_clock::now();
  publish_presence(false);
  while (real_seconds() < std::min(options_.discovery_timeout, options_.deadline)) {
    poll(0.02);
    if ((summary_.team_discovered = discovered())) break;
  }
  summary_.discovery_seconds = real_seconds();
  summary_.mission_start_unix_us =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  mission_start_ = now();
  started_ = true;
  agent_.start(*this);
  std::vector<std::pair<RobotId, std::pair<bool, Bytes>>> early = std::move(early_);
  for (const auto& [source, frame] : early) deliver(source, frame.first, frame.second);

  // When the whole team last became idle; negative: not idle (a plain double: GCC's
  // -Wmaybe-uninitialized misreads an optional<double> here under -fsanitize=thread).
  double idle_since = -1.0;
  summary_.reason = "deadline";
  while (real_seconds() < options_.deadline) {
    run_due_timers();
    const bool idle = pending_.empty();
    publish_presence(idle);
    const double t = real_seconds();
    if (idle && team_idle()) {
      if (idle_since < 0) idle_since = t;
      if (t - idle_since >= options_.linger && t - last_frame_at_ >= options_.linger) {
        summary_.reason = "team idle";
        break;
      }
    } else {
      idle_since = -1.0;
    }
    double wait = 0.05;
    while (!heap_.empty() && !pending_.count(heap_.front().seq)) {
      std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
      heap_.pop_back();
    }
    if (!heap_.empty()) wait = std::min(wait, static_cast<double>(heap_.front().due - now()) / 1e6 / options_.clock_rate);
    poll(std::min(wait, options_.deadline - real_seconds()));
  }
  stopped_ = true;
  agent_.on_stop();
  summary_.wall_seconds = real_seconds();
  summary_.stats.alive = true;
  return summary_;
}

}  // namespace asymtre::distributed

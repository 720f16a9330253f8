// Network model of the simulator: a shared broadcast medium (one transmission at a time, as on
// a single wireless channel), per-message processing delay at the receiver, latency jitter,
// independent per-receiver loss, and a per-robot death/revival schedule.
//
// Timing of one message of B payload bytes handed to the medium at time t:
//   start   = max(t, time the medium becomes free)      (transmissions queue FIFO)
//   airtime = ceil((B + header_bytes) * 8 / bandwidth_bps seconds), in ticks
//   each receiver r: delivered at start + airtime + jitter(s->r) + processing_delay
//                    unless lost (probability loss_probability, drawn on the s->r link stream).
// Example: 11 bytes at 11 Mb/s = 88 bits = 8 us airtime; with the default 100 us processing a
// lone broadcast at t = 0 arrives at t = 108.
//
// That is the default ("ideal") model. The "paper" timing model (timing_model() below, selected
// per trial) adds the two mechanisms the paper's Sec. IV.C appeals to:
//  - an 802.11b-like shared medium (Medium with MediumModel::kDcf80211b): every frame pays the
//    PLCP preamble and header, DIFS, a contention back-off when it found the medium busy, MAC/LLC
//    header bytes, and (unicast) SIFS + ACK; two frames that contend for the same idle period and
//    draw the same back-off slot collide: a collided broadcast is lost for every receiver (802.11
//    does not retransmit broadcasts), a collided unicast is retransmitted with a doubled window;
//  - per-robot serial processing (CpuModel::serial): each received message waits in its robot's
//    receive queue and costs per_message CPU time plus per_utility for each utility computation
//    it causes (one per item of a complex request, one per complex reply to rank); the agent sees
//    it when that processing ends.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "asymtre/core/random.hpp"
#include "asymtre/distributed/runtime.hpp"

namespace asymtre::distributed {

enum class JitterKind { kNone, kUniform, kExponential, kNormal };

// Extra latency per (message, receiver), drawn from the sender->receiver link stream, in ticks.
struct Jitter {
  JitterKind kind = JitterKind::kNone;
  Time a = 0;  // Uniform: upper bound (draws in [0, a]); Exponential: mean; Normal: mean
  Time b = 0;  // Normal: standard deviation
  static Jitter none() { return {}; }
  static Jitter uniform(Time max) { return {JitterKind::kUniform, max, 0}; }
  static Jitter exponential(Time mean) { return {JitterKind::kExponential, mean, 0}; }
  static Jitter normal(Time mean, Time stddev) { return {JitterKind::kNormal, mean, stddev}; }
  // Rounded to whole ticks; Normal draws are clipped at 0 (no message arrives early).
  Time draw(core::Rng& rng) const;
};

// Robot `robot` dies at `die_at` and, if given, comes back at `revive_at` (> die_at). Dying
// when already dead or reviving when alive is a no-op, so overlapping outages simply merge.
struct Outage {
  RobotId robot = 0;
  Time die_at = 0;
  std::optional<Time> revive_at = std::nullopt;
};

enum class MediumModel { kIdeal, kDcf80211b };
const char* to_string(MediumModel model);

// IEEE 802.11b-1999 DSSS PHY, DCF basic access (Clause 15 PHY characteristics, Clause 9 MAC):
// aSlotTime 20 us, SIFS 10 us, DIFS = SIFS + 2 slots = 50 us, aCWmin 31, aCWmax 1023, long PLCP
// preamble + header 192 us (sent at 1 Mb/s), MAC header 24 + FCS 4 bytes plus 8 bytes LLC/SNAP,
// ACK = 192 us PLCP + 14 bytes at 2 Mb/s (56 us), retry limit 7 (dot11ShortRetryLimit).
struct Dcf {
  Time slot = 20, sifs = 10, difs = 50, plcp = 192, ack = 248;
  int cw_min = 31, cw_max = 1023, retry_limit = 7;
  std::size_t mac_overhead_bytes = 36;
};

// Per-robot serial processing of received messages. Not from the paper (it gives no figures):
// 1 ms per message is the order of a user-space UDP receive, decode and dispatch on the
// paper's 2005-era robot computers, 0.2 ms per utility evaluation (Eq. 2 over a handful of
// schemas plus bookkeeping); both are parameters (cpu_message_us, cpu_utility_us).
struct CpuModel {
  bool serial = false;  // false: no receive queue (the ideal model's processing_delay applies)
  Time per_message = 1000;
  Time per_utility = 200;
};

struct NetworkOptions {
  double bandwidth_bps = 11e6;  // paper: 11 Mb/s wireless (Eq. 3)
  MediumModel medium = MediumModel::kIdeal;
  Dcf dcf;
  CpuModel cpu;
  // Each robot starts up to this many ticks late, drawn per robot from the trial seed (clocks
  // and boot times differ, so a seed changes the run); 0 = every robot on time.
  Time start_offset_max = 0;
  // Bytes added to every message for airtime only (e.g. 0 = count just our encoding, as the
  // paper's ~11 bytes/message does; ~60 would model UDP/IP + 802.11 MAC headers). Not counted in
  // bytes_sent statistics, which are payload bytes.
  std::size_t header_bytes = 0;
  // Time a receiver needs to take a message in (stack + decode), added to every delivery. A pure
  // delay: receivers are not modeled as a queue. 100 us is a typical embedded UDP receive path.
  Time processing_delay = 100;
  Jitter jitter;
  double loss_probability = 0.0;  // independently per receiver and message
  std::vector<Outage> outages;

  // Empty when valid, else one message naming the field: "network.loss_probability: 1.5 is
  // not in [0, 1]". The second form also checks robot ids against the team size.
  std::string validate() const;
  std::string validate(int team_size) const;

  // Ticks the medium is occupied by a message of `payload_bytes` (ceil, so never optimistic).
  // Under Dcf80211b: PLCP + (payload + header_bytes + MAC overhead) at bandwidth_bps.
  Time airtime(std::size_t payload_bytes) const;
};

// The "paper" timing model: 802.11b DCF medium and serial per-robot processing, no fixed
// processing delay (the receive queue replaces it), 11 Mb/s.
NetworkOptions timing_model(const std::string& name);  // "ideal" | "paper"; throws std::invalid_argument

// The shared medium's occupancy. Reservations are made in call order. Ideal: a message that
// finds the medium busy waits for it (a perfect MAC: no collisions, no back-off). Dcf80211b:
// see the top of this file; frames keep the order they were handed over (the deliveries of
// earlier frames are already scheduled), back-off adds idle slots, and a frame that contends
// with the previous one (handed over before that one started) and draws the same slot
// collides with it.
class Medium {
 public:
  explicit Medium(const NetworkOptions& options, std::uint64_t seed = 0) : options_(&options), rng_(seed) {}
  struct Transmission {
    Time start;
    Time end;
    bool collided = false;           // this frame collided (a broadcast is then lost)
    bool previous_collided = false;  // ... and destroyed the previous frame (a broadcast)
    int attempts = 1;
  };
  Transmission reserve(Time now, std::size_t payload_bytes, bool unicast = false);
  Time free_at() const { return free_at_; }
  Time busy_time() const { return busy_; }  // total airtime so far
  std::uint64_t collisions() const { return collisions_; }

 private:
  Transmission reserve_dcf(Time now, std::size_t payload_bytes, bool unicast);
  const NetworkOptions* options_;
  core::Rng rng_;
  Time free_at_ = 0;
  Time busy_ = 0;
  // The previous frame, for collisions: its start, its back-off slot (-1: sent without
  // contention) and whether it was a broadcast.
  Time last_start_ = -1;
  int last_slot_ = -1;
  bool last_broadcast_ = false;
  std::uint64_t collisions_ = 0;
};

}  // namespace asymtre::distributed

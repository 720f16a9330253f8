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
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "asymtre/core/random.hpp"
#include "asymtre/distributed/runtime.hpp"

namespace asymtre::distributed {

enum class JitterKind { None, Uniform, Exponential, Normal };

// Extra latency per (message, receiver), drawn from the sender->receiver link stream, in ticks.
struct Jitter {
  JitterKind kind = JitterKind::None;
  Time a = 0;  // Uniform: upper bound (draws in [0, a]); Exponential: mean; Normal: mean
  Time b = 0;  // Normal: standard deviation
  static Jitter none() { return {}; }
  static Jitter uniform(Time max) { return {JitterKind::Uniform, max, 0}; }
  static Jitter exponential(Time mean) { return {JitterKind::Exponential, mean, 0}; }
  static Jitter normal(Time mean, Time stddev) { return {JitterKind::Normal, mean, stddev}; }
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

struct NetworkOptions {
  double bandwidth_bps = 11e6;        // paper: 11 Mb/s wireless (Eq. 3)
  // Bytes added to every message for airtime only (e.g. 0 = count just our encoding, as the
  // paper's ~11 bytes/message does; ~60 would model UDP/IP + 802.11 MAC headers). Not counted in
  // bytes_sent statistics, which are payload bytes.
  std::size_t header_bytes = 0;
  // Time a receiver needs to take a message in (stack + decode), added to every delivery. A pure
  // delay: receivers are not modeled as a queue. 100 us is a typical embedded UDP receive path.
  Time processing_delay = 100;
  Jitter jitter;
  double loss_probability = 0.0;      // independently per receiver and message
  std::vector<Outage> outages;

  // Empty when valid, else one message naming the field: "network.loss_probability: 1.5 is
  // not in [0, 1]". The second form also checks robot ids against the team size.
  std::string validate() const;
  std::string validate(int team_size) const;

  // Ticks the medium is occupied by a message of `payload_bytes` (ceil, so never optimistic).
  Time airtime(std::size_t payload_bytes) const;
};

// The shared medium's occupancy. Reservations are made in call order; a message that finds the
// medium busy waits for it (a perfect MAC: no collisions, no back-off).
class Medium {
 public:
  explicit Medium(const NetworkOptions& options) : options_(&options) {}
  struct Transmission {
    Time start;
    Time end;
  };
  Transmission reserve(Time now, std::size_t payload_bytes);
  Time free_at() const { return free_at_; }
  Time busy_time() const { return busy_; }  // total airtime so far

 private:
  const NetworkOptions* options_;
  Time free_at_ = 0;
  Time busy_ = 0;
};

}  // namespace asymtre::distributed

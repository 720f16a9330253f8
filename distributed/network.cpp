#include "asymtre/distributed/network.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace asymtre::distributed {

Time Jitter::draw(core::Rng& rng) const {
  double v = 0.0;
  switch (kind) {
    case JitterKind::kNone:
      return 0;
    case JitterKind::kUniform:
      v = rng.uniform(0.0, static_cast<double>(a));
      break;
    case JitterKind::kExponential:
      v = rng.exponential(static_cast<double>(a));
      break;
    case JitterKind::kNormal:
      v = rng.normal(static_cast<double>(a), static_cast<double>(b));
      break;
  }
  if (!(v > 0.0)) return 0;
  // Bounded so a pathological draw cannot overflow the clock.
  v = std::min(v, 1e15);
  // std::llround without the libm call: for 0 < v < 2^52 the truncation and the fraction are
  // exact, so this is round-half-away-from-zero bit for bit.
  const auto whole = static_cast<Time>(v);
  return whole + (v - static_cast<double>(whole) >= 0.5 ? 1 : 0);
}

namespace {
template <class T>
std::string field_error(const std::string& field, const T& value, const char* what) {
  std::ostringstream s;
  s << "network." << field << ": " << value << " " << what;
  return s.str();
}
}  // namespace

const char* to_string(MediumModel model) {
  switch (model) {
    case MediumModel::kIdeal:
      return "ideal";
    case MediumModel::kDcf80211b:
      return "802.11b";
  }
  return "?";
}

NetworkOptions timing_model(const std::string& name) {
  NetworkOptions o;
  if (name == "ideal") return o;
  if (name != "paper") throw std::invalid_argument("timing model \"" + name + "\" is not one of ideal, paper");
  o.medium = MediumModel::kDcf80211b;
  o.cpu.serial = true;
  o.processing_delay = 0;
  return o;
}

std::string NetworkOptions::validate() const {
  if (!std::isfinite(bandwidth_bps) || bandwidth_bps <= 0.0) return field_error("bandwidth_bps", bandwidth_bps, "must be finite and > 0");
  for (const auto& [name, t] : std::initializer_list<std::pair<const char*, Time>>{{"dcf.slot", dcf.slot},
                                                                                   {"dcf.sifs", dcf.sifs},
                                                                                   {"dcf.difs", dcf.difs},
                                                                                   {"dcf.plcp", dcf.plcp},
                                                                                   {"dcf.ack", dcf.ack},
                                                                                   {"cpu.per_message", cpu.per_message},
                                                                                   {"cpu.per_utility", cpu.per_utility},
                                                                                   {"start_offset_max", start_offset_max}})
    if (t < 0 || t > kTicksPerSecond * 1'000'000) return field_error(name, t, "must be in [0, 1e12] ticks");
  if (dcf.cw_min < 0 || dcf.cw_max < dcf.cw_min || dcf.cw_max > 65535)
    return field_error("dcf.cw_max", dcf.cw_max, "must be in [cw_min, 65535] with cw_min >= 0");
  if (dcf.retry_limit < 0 || dcf.retry_limit > 255) return field_error("dcf.retry_limit", dcf.retry_limit, "must be in [0, 255]");
  if (dcf.mac_overhead_bytes > (1U << 20)) return field_error("dcf.mac_overhead_bytes", dcf.mac_overhead_bytes, "exceeds 1 MiB");
  if (header_bytes > (1U << 20)) return field_error("header_bytes", header_bytes, "exceeds 1 MiB");
  if (processing_delay < 0) return field_error("processing_delay", processing_delay, "must be >= 0");
  if (jitter.a < 0) return field_error("jitter.a", jitter.a, "must be >= 0");
  if (jitter.b < 0) return field_error("jitter.b", jitter.b, "must be >= 0");
  if (jitter.kind != JitterKind::kNormal && jitter.b != 0)
    return field_error("jitter.b", jitter.b, "is only used by normal jitter (set it to 0)");
  if (!(loss_probability >= 0.0 && loss_probability <= 1.0)) return field_error("loss_probability", loss_probability, "is not in [0, 1]");
  for (std::size_t i = 0; i < outages.size(); ++i) {
    const Outage& o = outages[i];
    const std::string at = "outages[" + std::to_string(i) + "]";
    if (o.robot < 0) return field_error(at + ".robot", o.robot, "must be >= 0");
    if (o.die_at < 0) return field_error(at + ".die_at", o.die_at, "must be >= 0");
    if (o.revive_at && *o.revive_at <= o.die_at) return field_error(at + ".revive_at", *o.revive_at, "must be after die_at");
  }
  return {};
}

std::string NetworkOptions::validate(int team_size) const {
  if (std::string e = validate(); !e.empty()) return e;
  for (std::size_t i = 0; i < outages.size(); ++i) {
    if (outages[i].robot >= team_size)
      return field_error("outages[" + std::to_string(i) + "].robot", outages[i].robot,
                         ("is not a robot of the team of " + std::to_string(team_size)).c_str());
  }
  return {};
}

Time NetworkOptions::airtime(std::size_t payload_bytes) const {
  const bool dcf80211 = medium == MediumModel::kDcf80211b;
  const double bits = static_cast<double>(payload_bytes + header_bytes + (dcf80211 ? dcf.mac_overhead_bytes : 0)) * 8.0;
  const double ticks = bits * static_cast<double>(kTicksPerSecond) / bandwidth_bps;
  // The small slack keeps exact quotients (88 bits at 11 Mb/s = 8 us) from rounding up.
  return static_cast<Time>(std::ceil(ticks - 1e-9)) + (dcf80211 ? dcf.plcp : 0);
}

Medium::Transmission Medium::reserve_dcf(Time now, std::size_t payload_bytes, bool unicast) {
  const Dcf& d = options_->dcf;
  const Time air = options_->airtime(payload_bytes);
  Transmission tx{now, now, false, false, 0};
  int cw = d.cw_min;
  Time t = now;
  for (;;) {
    ++tx.attempts;
    int slot = -1;
    Time start = 0;
    if (t >= free_at_ && tx.attempts == 1) {
      start = std::max(t, free_at_ + d.difs);  // idle medium: DIFS, no back-off
    } else {
      slot = static_cast<int>(rng_.below(static_cast<std::uint64_t>(cw) + 1));
      start = std::max(t, free_at_) + d.difs + slot * d.slot;
    }
    // Counting down in the same idle period as the previous frame, on the same slot: both
    // transmit at once.
    const bool collide = slot >= 0 && last_slot_ == slot && t < last_start_;
    if (collide) {
      ++collisions_;
      start = last_start_;
      if (last_broadcast_) tx.previous_collided = true;
    }
    const Time end = start + air;
    busy_ += std::max<Time>(0, end - std::max(start, free_at_));
    free_at_ = std::max(free_at_, end);
    last_start_ = start;
    last_slot_ = slot;
    last_broadcast_ = !unicast;
    tx.start = tx.attempts == 1 ? start : tx.start;
    if (!collide) {
      tx.end = unicast ? end + d.sifs + d.ack : end;
      if (unicast) free_at_ = std::max(free_at_, tx.end);
      return tx;
    }
    if (!unicast || tx.attempts > d.retry_limit) {
      tx.collided = true;
      tx.end = end;
      return tx;
    }
    // No ACK: retransmit after the collision with a doubled contention window.
    cw = std::min(2 * cw + 1, d.cw_max);
    t = end + d.sifs + d.ack;
  }
}

Medium::Transmission Medium::reserve(Time now, std::size_t payload_bytes, bool unicast) {
  if (options_->medium == MediumModel::kDcf80211b) return reserve_dcf(now, payload_bytes, unicast);
  const Time start = std::max(now, free_at_);
  const Time air = options_->airtime(payload_bytes);
  free_at_ = start + air;
  busy_ += air;
  return {start, free_at_, false, false, 1};
}

}  // namespace asymtre::distributed

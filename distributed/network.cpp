#include "asymtre/distributed/network.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace asymtre::distributed {

Time Jitter::draw(core::Rng& rng) const {
  double v = 0.0;
  switch (kind) {
    case JitterKind::None: return 0;
    case JitterKind::Uniform: v = rng.uniform(0.0, static_cast<double>(a)); break;
    case JitterKind::Exponential: v = rng.exponential(static_cast<double>(a)); break;
    case JitterKind::Normal: v = rng.normal(static_cast<double>(a), static_cast<double>(b)); break;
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

std::string NetworkOptions::validate() const {
  if (!std::isfinite(bandwidth_bps) || bandwidth_bps <= 0.0)
    return field_error("bandwidth_bps", bandwidth_bps, "must be finite and > 0");
  if (header_bytes > (1U << 20)) return field_error("header_bytes", header_bytes, "exceeds 1 MiB");
  if (processing_delay < 0) return field_error("processing_delay", processing_delay, "must be >= 0");
  if (jitter.a < 0) return field_error("jitter.a", jitter.a, "must be >= 0");
  if (jitter.b < 0) return field_error("jitter.b", jitter.b, "must be >= 0");
  if (jitter.kind != JitterKind::Normal && jitter.b != 0)
    return field_error("jitter.b", jitter.b, "is only used by normal jitter (set it to 0)");
  if (!(loss_probability >= 0.0 && loss_probability <= 1.0))
    return field_error("loss_probability", loss_probability, "is not in [0, 1]");
  for (std::size_t i = 0; i < outages.size(); ++i) {
    const Outage& o = outages[i];
    const std::string at = "outages[" + std::to_string(i) + "]";
    if (o.robot < 0) return field_error(at + ".robot", o.robot, "must be >= 0");
    if (o.die_at < 0) return field_error(at + ".die_at", o.die_at, "must be >= 0");
    if (o.revive_at && *o.revive_at <= o.die_at)
      return field_error(at + ".revive_at", *o.revive_at, "must be after die_at");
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
  const double bits = static_cast<double>(payload_bytes + header_bytes) * 8.0;
  const double ticks = bits * static_cast<double>(kTicksPerSecond) / bandwidth_bps;
  // The small slack keeps exact quotients (88 bits at 11 Mb/s = 8 us) from rounding up.
  return static_cast<Time>(std::ceil(ticks - 1e-9));
}

Medium::Transmission Medium::reserve(Time now, std::size_t payload_bytes) {
  const Time start = std::max(now, free_at_);
  const Time air = options_->airtime(payload_bytes);
  free_at_ = start + air;
  busy_ += air;
  return {start, free_at_};
}

}  // namespace asymtre::distributed

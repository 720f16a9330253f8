#include "asymtre/distributed/capability_wire.hpp"

#include "asymtre/distributed/byte_codec.hpp"

#include <bit>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <type_traits>

namespace asymtre::distributed::capwire {

namespace {

template <class>
[[maybe_unused]] inline constexpr bool kAlwaysFalse = false;

using codec::kMaxU32;
using codec::put_f64;
using codec::put_robot;
using codec::put_u64le;
using codec::put_varint;

template <class T>
void put_list(Bytes& out, const std::vector<T>& v) {
  assert(v.size() <= kMaxList);
  put_varint(out, v.size());
  for (const T& x : v) put_varint(out, static_cast<std::uint64_t>(x));
}

// A strictly increasing list (sorted, unique), as the encoder writes sets.
class Reader : public codec::Reader {
 public:
  using codec::Reader::Reader;
  std::vector<std::uint32_t> set(const std::string& field) {
    std::vector<std::uint32_t> v;
    const std::size_t n = count(field + " count", kMaxList);
    for (std::size_t i = 0; i < n && !failed(); ++i) {
      const std::size_t at = pos();
      const std::uint32_t x = u32(field + "[" + std::to_string(i) + "]");
      if (!failed() && !v.empty() && x <= v.back())
        fail(at, field + "[" + std::to_string(i) + "] " + std::to_string(x) + " is not above the previous entry");
      v.push_back(x);
    }
    return v;
  }
};

void put(Bytes& out, const Capability& m) {
  put_robot(out, m.robot);
  put_varint(out, m.epoch);
  put_varint(out, m.departed ? 1 : 0);
  put_list(out, m.sensors);
  put_list(out, m.schemas);
  assert(m.overrides.size() <= kMaxList);
  put_varint(out, m.overrides.size());
  for (const Override& o : m.overrides) {
    put_varint(out, o.schema);
    put_varint(out, (o.cost ? 1U : 0U) | (o.probability ? 2U : 0U));
    if (o.cost) put_f64(out, *o.cost);
    if (o.probability) put_f64(out, *o.probability);
  }
}
void put(Bytes& out, const CapabilityAck& m) {
  put_robot(out, m.robot);
  put_varint(out, m.epoch);
}
void put(Bytes& out, const SolutionPlan& m) {
  assert(m.robots.size() <= kMaxRobots);
  put_varint(out, m.plan);
  put_varint(out, m.robots.size());
  for (const PlanEntry& e : m.robots) {
    put_varint(out, e.assigned ? 1 : 0);
    if (!e.assigned) continue;
    assert(e.activate.size() <= kMaxList && e.receive.size() <= kMaxReceipts);
    put_varint(out, e.activate.size());
    for (auto s : e.activate) put_varint(out, s);
    put_varint(out, e.receive.size());
    for (const PlanReceipt& r : e.receive) {
      put_varint(out, r.info);
      put_varint(out, r.sent);
      put_varint(out, r.via);
      put_robot(out, r.from);
    }
  }
}
void put(Bytes& out, const SolutionAck& m) { put_varint(out, m.plan); }
void put(Bytes& out, const Digest& m) {
  assert(m.entries.size() <= kMaxList);
  put_varint(out, m.entries.size());
  for (const DigestEntry& e : m.entries) {
    put_robot(out, e.robot);
    put_varint(out, e.epoch);
  }
  put_u64le(out, m.hash);
}
void put(Bytes& out, const CapabilityRequest& m) {
  assert(m.robots.size() <= kMaxRobots);
  put_varint(out, m.robots.size());
  for (RobotId r : m.robots) put_robot(out, r);
}

void put(Bytes& out, const Heartbeat& m) {
  put_varint(out, m.term);
  put_varint(out, m.plan);
  put_varint(out, m.base ? 1 : 0);
  put_varint(out, m.incarnation);
}

Capability get_capability(Reader& in) {
  Capability m;
  m.robot = in.robot("robot");
  m.epoch = in.u32("epoch");
  const std::size_t flags_at = in.pos();
  const auto flags = in.varint("flags", kMaxU32);
  if (!in.failed() && flags > 1) in.fail(flags_at, "flags " + std::to_string(flags) + " has unknown bits");
  m.departed = flags == 1;
  m.sensors = in.set("sensors");
  m.schemas = in.set("schemas");
  const std::size_t n = in.count("override count", kMaxList);
  for (std::size_t i = 0; i < n && !in.failed(); ++i) {
    const std::string prefix = "overrides[" + std::to_string(i) + "].";
    Override o;
    const std::size_t at = in.pos();
    o.schema = in.u32(prefix + "schema");
    if (!in.failed() && !m.overrides.empty() && o.schema <= m.overrides.back().schema)
      in.fail(at, prefix + "schema " + std::to_string(o.schema) + " is not above the previous override");
    const std::size_t mask_at = in.pos();
    const auto mask = in.varint(prefix + "mask", kMaxU32);
    if (!in.failed() && (mask == 0 || mask > 3)) in.fail(mask_at, prefix + "mask " + std::to_string(mask) + " is not 1, 2 or 3");
    if ((mask & 1U) != 0) o.cost = in.f64(prefix + "cost");
    if ((mask & 2U) != 0) o.probability = in.f64(prefix + "probability");
    m.overrides.push_back(o);
  }
  return m;
}

SolutionPlan get_plan(Reader& in) {
  SolutionPlan m;
  m.plan = in.u32("plan");
  const std::size_t n = in.count("robot count", kMaxRobots);
  for (std::size_t i = 0; i < n && !in.failed(); ++i) {
    const std::string prefix = "robots[" + std::to_string(i) + "].";
    PlanEntry e;
    const std::size_t at = in.pos();
    const auto status = in.varint(prefix + "status", kMaxU32);
    if (!in.failed() && status > 1) in.fail(at, prefix + "status " + std::to_string(status) + " is not 0 or 1");
    e.assigned = status == 1;
    if (e.assigned) {
      const std::size_t na = in.count(prefix + "activate count", kMaxList);
      for (std::size_t a = 0; a < na && !in.failed(); ++a) e.activate.push_back(in.u32(prefix + "activate"));
      const std::size_t nr = in.count(prefix + "receipt count", kMaxReceipts);
      for (std::size_t r = 0; r < nr && !in.failed(); ++r) {
        PlanReceipt rc;
        rc.info = in.u32(prefix + "receive.info");
        rc.sent = in.u32(prefix + "receive.sent");
        rc.via = in.u32(prefix + "receive.via");
        rc.from = in.robot(prefix + "receive.from");
        e.receive.push_back(rc);
      }
    }
    m.robots.push_back(std::move(e));
  }
  return m;
}

Digest get_digest(Reader& in) {
  Digest m;
  const std::size_t n = in.count("entry count", kMaxList);
  for (std::size_t i = 0; i < n && !in.failed(); ++i) {
    const std::size_t at = in.pos();
    DigestEntry e;
    e.robot = in.robot("entries[" + std::to_string(i) + "].robot");
    if (!in.failed() && !m.entries.empty() && e.robot <= m.entries.back().robot)
      in.fail(at, "entries[" + std::to_string(i) + "].robot " + std::to_string(e.robot) + " is not above the previous entry");
    e.epoch = in.u32("entries[" + std::to_string(i) + "].epoch");
    m.entries.push_back(e);
  }
  m.hash = in.u64le("hash");
  return m;
}

CapabilityRequest get_request(Reader& in) {
  CapabilityRequest m;
  const std::size_t at = in.pos();
  const std::size_t n = in.count("robot count", kMaxRobots);
  if (!in.failed() && n == 0) in.fail(at, "robot count 0: a request names at least 1 robot");
  for (std::size_t i = 0; i < n && !in.failed(); ++i) m.robots.push_back(in.robot("robots[" + std::to_string(i) + "]"));
  return m;
}

}  // namespace

bool is_capability_kind(std::span<const std::uint8_t> bytes) { return bytes.size() >= 2 && bytes[1] >= 0x10 && bytes[1] <= 0x1f; }

Kind kind_of(const Message& message) {
  return std::visit(
      [](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, Capability>) return Kind::kCapability;
        else if constexpr (std::is_same_v<T, CapabilityAck>) return Kind::kCapabilityAck;
        else if constexpr (std::is_same_v<T, SolutionPlan>) return Kind::kSolutionPlan;
        else if constexpr (std::is_same_v<T, SolutionAck>) return Kind::kSolutionAck;
        else if constexpr (std::is_same_v<T, Digest>) return Kind::kDigest;
        else if constexpr (std::is_same_v<T, CapabilityRequest>) return Kind::kCapabilityRequest;
        else if constexpr (std::is_same_v<T, Heartbeat>) return Kind::kHeartbeat;
        else static_assert(kAlwaysFalse<T>, "message kind without a number");
      },
      message);
}

std::string_view kind_name(Kind kind) {
  switch (kind) {
    case Kind::kCapability:
      return "Capability";
    case Kind::kCapabilityAck:
      return "CapabilityAck";
    case Kind::kSolutionPlan:
      return "SolutionPlan";
    case Kind::kSolutionAck:
      return "SolutionAck";
    case Kind::kDigest:
      return "Digest";
    case Kind::kCapabilityRequest:
      return "CapabilityRequest";
    case Kind::kHeartbeat:
      return "Heartbeat";
  }
  return "unknown";
}

Bytes encode(const Message& message) {
  Bytes out;
  out.reserve(32);
  out.push_back(wire::kWireVersion);
  out.push_back(static_cast<std::uint8_t>(kind_of(message)));
  std::visit([&out](const auto& m) { put(out, m); }, message);
  return out;
}

namespace {
// Heartbeats are most of the traffic at scale (every robot hears every other's, ~50 M receptions
// at n = 1000): a well-formed one is read here without the general Reader and its error strings.
// Anything this does not accept takes the general path, so results and errors are unchanged: a
// canonical varint of at most 2^32 - 1 has at most 5 bytes; a longer one is rejected there.
// It repeats codec::Reader::varint on purpose: going through the Reader here is measurably
// slower at scale (paper/MEASUREMENTS.md "Figures behind code decisions").
std::optional<Heartbeat> fast_heartbeat(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 6 || bytes[0] != wire::kWireVersion || bytes[1] != static_cast<std::uint8_t>(Kind::kHeartbeat)) return std::nullopt;
  std::size_t pos = 2;
  auto u32 = [&bytes, &pos](std::uint32_t& out) {
    std::uint64_t v = 0;
    for (int shift = 0; shift < 35; shift += 7) {
      if (pos >= bytes.size()) return false;
      const std::uint8_t b = bytes[pos++];
      v |= std::uint64_t{b & 0x7fU} << shift;
      if ((b & 0x80) == 0) {
        if ((b == 0 && shift > 0) || v > kMaxU32) return false;
        out = static_cast<std::uint32_t>(v);
        return true;
      }
    }
    return false;
  };
  Heartbeat m;
  std::uint32_t flags = 0;
  if (!u32(m.term) || !u32(m.plan) || !u32(flags) || flags > 1 || !u32(m.incarnation) || pos != bytes.size()) return std::nullopt;
  m.base = flags == 1;
  return m;
}
}  // namespace

DecodeResult decode(std::span<const std::uint8_t> bytes) {
  if (const std::optional<Heartbeat> hb = fast_heartbeat(bytes)) return Message{*hb};
  if (bytes.empty()) return DecodeError{"empty message", 0};
  if (bytes[0] != wire::kWireVersion) return DecodeError{"unsupported version " + std::to_string(bytes[0]), 0};
  if (bytes.size() < 2) return DecodeError{"truncated header: missing kind byte", 1};
  Reader in(bytes, 2);
  Message message;
  switch (static_cast<Kind>(bytes[1])) {
    case Kind::kCapability:
      message = get_capability(in);
      break;
    case Kind::kCapabilityAck: {
      CapabilityAck m;
      m.robot = in.robot("robot");
      m.epoch = in.u32("epoch");
      message = m;
      break;
    }
    case Kind::kSolutionPlan:
      message = get_plan(in);
      break;
    case Kind::kSolutionAck:
      message = SolutionAck{in.u32("plan")};
      break;
    case Kind::kDigest:
      message = get_digest(in);
      break;
    case Kind::kCapabilityRequest:
      message = get_request(in);
      break;
    case Kind::kHeartbeat: {
      Heartbeat m;
      m.term = in.u32("term");
      m.plan = in.u32("plan");
      const std::size_t at = in.pos();
      const auto flags = in.varint("flags", kMaxU32);
      if (!in.failed() && flags > 1) in.fail(at, "flags " + std::to_string(flags) + " has unknown bits");
      m.base = flags == 1;
      m.incarnation = in.u32("incarnation");
      message = m;
      break;
    }
    default: {
      char buf[64];
      std::snprintf(buf, sizeof buf, "unknown capability message kind 0x%02x", static_cast<unsigned>(bytes[1]));
      return DecodeError{buf, 1};
    }
  }
  if (in.failed()) return in.take_error();
  if (in.remaining() != 0) {
    const std::size_t at = in.pos();
    return DecodeError{std::to_string(in.remaining()) + " trailing bytes at byte " + std::to_string(at), at};
  }
  return message;
}

}  // namespace asymtre::distributed::capwire

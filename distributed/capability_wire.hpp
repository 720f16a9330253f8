// Binary wire format of the base-station / capability messages of the `central` and
// `replicated` methods (Table V rows 2 and 3), kinds 0x10-0x1f of distributed/wire.hpp's
// numbering. Kept in its own codec (same header bytes, same canonical-varint rules) so the
// negotiation codec's Message variant stays unchanged; a receiver tells the two apart by the
// kind byte (is_capability_kind).
//
// Layout (unsigned LEB128 varints, canonical only; f64 = IEEE-754 double, little-endian):
//   byte 0 version (wire::kWireVersion), byte 1 kind
//   Capability        robot, epoch, flags (bit 0: departed), sensor count, sensors...,
//                     schema count, schemas..., override count,
//                     override x (schema, mask (bit 0 cost, bit 1 probability), [f64 cost], [f64 p])
//   CapabilityAck     robot, epoch
//   SolutionPlan      plan, robot count, robot x (status 0 failed | 1 assigned,
//                       [activate count, schemas..., receipt count, receipt x (info, sent, via, from)])
//   SolutionAck       plan
//   Digest            entry count, entry x (robot, epoch), hash (8 bytes little-endian)
//   CapabilityRequest robot count, robots...
//   Heartbeat         term, plan, flags (bit 0: sent by a base station), incarnation (wire version 2)
// A capability carries what the search needs of a robot: its sensors, the schemas
// pre-programmed on it and its per-robot cost/probability overrides (schema definitions are
// the shared catalogue every robot is programmed with). The simple case's type-I robot: 13 bytes.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "asymtre/distributed/runtime.hpp"
#include "asymtre/distributed/wire.hpp"

namespace asymtre::distributed::capwire {

enum class Kind : std::uint8_t {
  kCapability = 0x10,
  kCapabilityAck = 0x11,
  kSolutionPlan = 0x12,
  kSolutionAck = 0x13,
  kDigest = 0x14,
  kCapabilityRequest = 0x15,
  kHeartbeat = 0x16,
};
inline constexpr std::size_t kKinds = 7;
inline constexpr std::size_t kind_index(Kind k) { return static_cast<std::size_t>(k) - 0x10; }

inline constexpr std::size_t kMaxList = 1024;    // sensors, schemas, overrides, digest entries
inline constexpr std::size_t kMaxRobots = 4096;  // robots in a plan / request
inline constexpr std::size_t kMaxReceipts = 64;  // per robot in a plan

// True when byte 1 of a message names one of this codec's kinds (0x10-0x1f range).
bool is_capability_kind(std::span<const std::uint8_t> bytes);

struct Override {
  std::uint32_t schema = 0;
  std::optional<double> cost;
  std::optional<double> probability;
  friend bool operator==(const Override&, const Override&) = default;
};

struct Capability {
  RobotId robot = 0;                   // whose capability (may be forwarded by another robot)
  std::uint32_t epoch = 0;             // bumped at every change of this robot (join, sensor loss, leave)
  bool departed = false;               // the robot left the team
  std::vector<std::uint32_t> sensors;  // sorted, unique
  std::vector<std::uint32_t> schemas;  // sorted, unique
  std::vector<Override> overrides;     // sorted by schema
  friend bool operator==(const Capability&, const Capability&) = default;
};

struct CapabilityAck {
  RobotId robot = 0;
  std::uint32_t epoch = 0;
  friend bool operator==(const CapabilityAck&, const CapabilityAck&) = default;
};

struct PlanReceipt {
  std::uint32_t info = 0, sent = 0, via = 0;
  RobotId from = 0;
  friend bool operator==(const PlanReceipt&, const PlanReceipt&) = default;
};
struct PlanEntry {
  bool assigned = false;
  std::vector<std::uint32_t> activate;
  std::vector<PlanReceipt> receive;
  friend bool operator==(const PlanEntry&, const PlanEntry&) = default;
};
struct SolutionPlan {
  std::uint32_t plan = 0;         // plan number (re-plans after team changes count up)
  std::vector<PlanEntry> robots;  // by robot id
  friend bool operator==(const SolutionPlan&, const SolutionPlan&) = default;
};

struct SolutionAck {
  std::uint32_t plan = 0;
  friend bool operator==(const SolutionAck&, const SolutionAck&) = default;
};

struct DigestEntry {
  RobotId robot = 0;
  std::uint32_t epoch = 0;
  friend bool operator==(const DigestEntry&, const DigestEntry&) = default;
};
// Summary of a knowledge base: which capabilities (robot, epoch) it holds and a hash of them.
struct Digest {
  std::vector<DigestEntry> entries;  // sorted by robot
  std::uint64_t hash = 0;
  friend bool operator==(const Digest&, const Digest&) = default;
};

struct CapabilityRequest {
  std::vector<RobotId> robots;  // capabilities wanted
  friend bool operator==(const CapabilityRequest&, const CapabilityRequest&) = default;
};

// Liveness during execution: robots tell their base (central) or everyone
// (replicated) that they are alive and which plan they run; a base station broadcasts its own,
// with the election term it was elected in (0: the deployed base; a fallback base claims the
// role with term + 1, and the lowest id wins a term).
// `incarnation` counts the sender's lives: 0 as deployed, + 1 at every revival (a robot that
// revives has lost its volatile state; a higher incarnation from the same id means the old one
// died, paper/MODEL.md "Incarnations").
struct Heartbeat {
  std::uint32_t term = 0;
  std::uint32_t plan = 0;  // plan number the sender holds (0: none)
  bool base = false;       // the sender acts as the base station
  std::uint32_t incarnation = 0;
  friend bool operator==(const Heartbeat&, const Heartbeat&) = default;
};

using Message = std::variant<Capability, CapabilityAck, SolutionPlan, SolutionAck, Digest, CapabilityRequest, Heartbeat>;

Kind kind_of(const Message& message);
std::string_view kind_name(Kind kind);

using DecodeError = wire::DecodeError;
using DecodeResult = std::variant<Message, DecodeError>;

// Encodes a well-formed message (ids >= 0, lists within the limits, finite override values;
// violations are caller bugs, asserted in debug builds).
Bytes encode(const Message& message);
// Total: never throws or reads out of bounds; malformed bytes give a DecodeError with a reason.
// Accepts exactly the canonical encodings (encode(decode(b)) == b).
DecodeResult decode(std::span<const std::uint8_t> bytes);

inline const Message* message_if(const DecodeResult& r) { return std::get_if<Message>(&r); }
inline const DecodeError* error_if(const DecodeResult& r) { return std::get_if<DecodeError>(&r); }

}  // namespace asymtre::distributed::capwire

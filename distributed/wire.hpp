// Binary wire format of the ASyMTRe-D negotiation messages (paper Table II). The paper's tags
// ('F1', 'F2', 'H1', 'H2', 'C', 'A') clash with information-type names (F1 = own global
// position), so in code the kinds are named for what they are; paper_tag() gives the paper's tag.
// Two kinds are not in the paper: HelpEnded (tag "E"), sent only by sequential help (a helper has
// finished helping a receiver; robots that reported failure may try again), and Stream (tag "S"),
// the execution phase's periodic message from a helper to a receiver (execution.hpp).
//
// Layout (all integers are unsigned LEB128 varints, canonical — shortest form — only):
//   byte 0   version (kWireVersion = 2; version 1 had no incarnation in capwire::Heartbeat)
//   byte 1   kind    (MessageKind)
//   SimpleRequest / ComplexRequest: from, request_id, count (1..kMaxItems),
//                                   count x (info, sent, cs)
//   SimpleReply / Confirmation / Cancellation: from, to, request_id, item
//   HelpEnded: from, to, request_id (the round whose confirmation started the help)
//   Stream: from, to, request_id (the receiver's round the helper serves), items (wire version 2:
//           a bit mask of that round's request positions the helper serves, bit i = position i)
//   ComplexReply: from, to, request_id, item, utility (IEEE-754 float32, little-endian, 4 bytes)
// Typical sizes with ids < 128: request 5 + 3 per item bytes (2 items: 11, the paper's ~11),
// replies/confirmations/cancellations 6, complex reply 10, help ended 5, stream 6.
//
// Utility precision: float32 keeps ~7 significant decimal digits (relative error <= 2^-24);
// the protocol ranks replies by utility and breaks ties first-come-first-served, so values that
// differ by less than that are treated as ties. Utilities must be finite and >= 0 (Eq. 2).
//
// Extending: new messages get a struct, an entry in Message, and one case each in the encoder
// and decoder in wire.cpp (the only place that knows byte layouts). Kind numbers 0x01-0x0f are
// for negotiation, 0x10-0x1f are reserved for base-station / capability messages (central and
// replicated methods), 0x20+ for later use; 0x00 and 0xff are never used. A layout change of an
// existing kind bumps kWireVersion.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "asymtre/distributed/runtime.hpp"

namespace asymtre::distributed::wire {

inline constexpr std::uint8_t kWireVersion = 2;
inline constexpr std::size_t kMaxItems = 64;  // per request; decoder rejects more

enum class MessageKind : std::uint8_t {
  kSimpleRequest = 0x01,   // paper 'F1'
  kComplexRequest = 0x02,  // paper 'F2'
  kSimpleReply = 0x03,     // paper 'H1'
  kComplexReply = 0x04,    // paper 'H2'
  kConfirmation = 0x05,    // paper 'C'
  kCancellation = 0x06,    // paper 'A'
  kHelpEnded = 0x07,       // not in the paper ("E"): sequential help only
  kStream = 0x08,          // not in the paper ("S"): execution phase, helper -> receiver
};

// One requested piece of information: the information type wanted at the requester, the type
// the provider must send, and the communication schema that carries it (scenario ids; small
// integers assigned by the model).
struct Item {
  std::uint32_t info = 0;
  std::uint32_t sent = 0;
  std::uint32_t cs = 0;
  friend bool operator==(const Item&, const Item&) = default;
};

// `request_id` names the request round (session) so replies, confirmations and cancellations
// can be matched to it; `item` is an index into that request's item list.
struct SimpleRequest {
  RobotId from = 0;
  std::uint32_t request_id = 0;
  std::vector<Item> items;
  friend bool operator==(const SimpleRequest&, const SimpleRequest&) = default;
};
struct ComplexRequest {
  RobotId from = 0;
  std::uint32_t request_id = 0;
  std::vector<Item> items;
  friend bool operator==(const ComplexRequest&, const ComplexRequest&) = default;
};
struct SimpleReply {
  RobotId from = 0;
  RobotId to = 0;
  std::uint32_t request_id = 0;
  std::uint32_t item = 0;
  friend bool operator==(const SimpleReply&, const SimpleReply&) = default;
};
struct ComplexReply {
  RobotId from = 0;
  RobotId to = 0;
  std::uint32_t request_id = 0;
  std::uint32_t item = 0;
  float utility = 0.0F;  // float32 on the wire, so what you encode is exactly what arrives
  friend bool operator==(const ComplexReply&, const ComplexReply&) = default;
};
// Sent by the requester to the chosen helper (broadcast, so other willing helpers are released).
struct Confirmation {
  RobotId from = 0;
  RobotId to = 0;
  std::uint32_t request_id = 0;
  std::uint32_t item = 0;
  friend bool operator==(const Confirmation&, const Confirmation&) = default;
};
struct Cancellation {
  RobotId from = 0;
  RobotId to = 0;
  std::uint32_t request_id = 0;
  std::uint32_t item = 0;
  friend bool operator==(const Cancellation&, const Cancellation&) = default;
};

// Not in the paper: sequential help only. The helper has finished helping `to` (the task is
// done, nothing is withdrawn); broadcast, so robots that reported failure may try again.
struct HelpEnded {
  RobotId from = 0;
  RobotId to = 0;
  std::uint32_t request_id = 0;
  friend bool operator==(const HelpEnded&, const HelpEnded&) = default;
};

// Not in the paper: the execution phase. Every period a helper sends what it provides to the
// receiver that confirmed it in round `request_id`; the first one acknowledges the confirmation,
// silence tells the receiver its provider is gone.
// After the mission end its request_id also carries kStreamConfirmed: the helper's own solution
// is confirmed (asymtre_d_agent.hpp, "confirmed at the end"); rounds never reach that bit.
// `items` says which of the round's items it serves (bit i: request position i; positions are
// below kMaxItems = 64): a receiver that confirmed two items with one helper and lost one
// confirmation hears a stream that does not cover both (a belief mismatch the soak found).
struct Stream {
  RobotId from = 0;
  RobotId to = 0;
  std::uint32_t request_id = 0;
  std::uint64_t items = 0;
  friend bool operator==(const Stream&, const Stream&) = default;
};
inline constexpr std::uint32_t kStreamConfirmed = 0x80000000U;

using Message = std::variant<SimpleRequest, ComplexRequest, SimpleReply, ComplexReply, Confirmation, Cancellation, HelpEnded, Stream>;

struct DecodeError {
  std::string reason;      // e.g. "truncated varint at byte 5 (request_id)"
  std::size_t offset = 0;  // byte where decoding failed
  friend bool operator==(const DecodeError&, const DecodeError&) = default;
};
using DecodeResult = std::variant<Message, DecodeError>;

MessageKind kind_of(const Message& message);
std::string_view kind_name(MessageKind kind);  // "SimpleRequest", ...
std::string_view paper_tag(MessageKind kind);  // "F1", "F2", "H1", "H2", "C", "A"; "E", "S" (not in the paper)

// Encodes a well-formed message (robot ids >= 0, 1..kMaxItems items, utility finite and >= 0;
// violations are caller bugs, asserted in debug builds).
Bytes encode(const Message& message);
// Total function: never throws, never reads out of bounds; every malformed input yields a
// DecodeError whose reason names what is wrong. Accepted inputs are exactly the canonical
// encodings: encode(decode(b)) == b for every accepted b.
DecodeResult decode(std::span<const std::uint8_t> bytes);

// The addressee of a reply (SimpleReply or ComplexReply) read from its first fields, without
// decoding the rest; nullopt for other kinds or when those fields are malformed. Replies are
// broadcast, so a receiver can skip the ones meant for another robot; decode() alone decides
// whether a message is valid.
std::optional<RobotId> peek_reply_addressee(std::span<const std::uint8_t> bytes);

// Who a negotiation message (any kind above) says it is from and, for the kinds that have one,
// whom it is addressed to, read from its first fields without decoding the rest; nullopt for
// other kinds (capability messages) or when those fields are malformed. The runtime checks them
// against the link (Rejection::kSpoofedSender, kMisaddressed) before any agent sees the message.
struct Parties {
  RobotId from = 0;
  std::optional<RobotId> to;
};
std::optional<Parties> peek_parties(std::span<const std::uint8_t> bytes);

// Convenience accessors for DecodeResult (nullptr when it holds the other alternative). Not
// callable on temporaries: the pointer would dangle (`message_if(decode(b))` does not compile).
inline const Message* message_if(const DecodeResult& r) { return std::get_if<Message>(&r); }
inline const DecodeError* error_if(const DecodeResult& r) { return std::get_if<DecodeError>(&r); }
const Message* message_if(const DecodeResult&& r) = delete;
const DecodeError* error_if(const DecodeResult&& r) = delete;

// Human-readable one-line rendering for logs and traces, e.g.
// "ComplexReply{from=3,to=1,request=7,item=0,utility=0.85}".
std::string describe(const Message& message);

}  // namespace asymtre::distributed::wire

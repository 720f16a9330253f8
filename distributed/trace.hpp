// Typed message traces, one for every protocol: the simulator's TraceRecord (time, event,
// sender, receiver, size, raw bytes) decoded once into a TraceEvent that names the message kind
// and carries the decoded message of either codec (negotiation, wire.hpp; capability,
// capability_wire.hpp). The JSONL writer and every consumer (the harness, tests) read the typed
// event; nobody parses trace text back.
//
// JSONL line (one per event; the golden trace of the simple case pins the format):
//   {"event","from","msg","reason"?,"size","t","to","type"}   msg/type only for decodable bytes
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "asymtre/distributed/capability_wire.hpp"
#include "asymtre/distributed/simulator.hpp"
#include "asymtre/distributed/wire.hpp"

namespace asymtre::distributed {

struct TraceEvent {
  Time time = 0;
  TraceKind event = TraceKind::kSend;
  RobotId from = kBroadcast;  // sender (Send, Deliver, Drop) or the robot (Die, Revive)
  RobotId to = kBroadcast;    // destination, kBroadcast for broadcasts
  std::size_t size = 0;
  DropReason reason = DropReason::kNone;
  // The decoded message (monostate: no bytes, or bytes neither codec accepts).
  std::variant<std::monostate, wire::Message, capwire::Message> message;
  std::string type;  // paper tag ("F2", "H2", ...) or capability kind name; empty when undecoded
  bool is_message_event() const { return event == TraceKind::kSend || event == TraceKind::kDeliver || event == TraceKind::kDrop; }
};
using TraceEventHook = std::function<void(const TraceEvent&)>;

TraceEvent decode_trace(const TraceRecord& record);
// The simulator-level hook that decodes every record and passes it on (nullptr for nullptr).
TraceHook typed_trace(TraceEventHook hook);

// Records every network event as one JSONL line.
struct TraceSink {
  std::vector<std::string> lines;
};
TraceHook jsonl_trace(TraceSink& sink);

// One JSONL line (no newline).
std::string to_jsonl(const TraceEvent& event);
// "Capability{robot=1,epoch=0,sensors=2,schemas=4}"-style one-line description.
std::string describe(const capwire::Message& message);

}  // namespace asymtre::distributed

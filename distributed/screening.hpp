// Link-level screening of a received message, shared by every runtime: before an agent sees a
// frame, its runtime knows which link it came over, and this decides whether the protocol's own
// header agrees. A source outside the team, a negotiation message whose sender field names
// another robot, and an addressee outside the team (or, on a unicast, other than the receiver)
// never reach the agent. The payload's parties are read with the negotiation codec
// (wire::peek_parties); the full decode is the agent's (each protocol speaks its own codec and
// rejects malformed bytes itself through Runtime::reject). Capability messages carry no sender
// field (a forwarded capability names its subject): their agents check what they claim.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "asymtre/distributed/runtime.hpp"

namespace asymtre::distributed {

// nullopt: hand the message to the agent; else why the runtime drops it (Rejection's first three).
std::optional<Rejection> screen(RobotId source, RobotId receiver, bool unicast, int team_size, std::span<const std::uint8_t> payload);

}  // namespace asymtre::distributed

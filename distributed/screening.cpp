#include "asymtre/distributed/screening.hpp"

#include "asymtre/distributed/wire.hpp"

namespace asymtre::distributed {

std::optional<Rejection> screen(RobotId source, RobotId receiver, bool unicast, int team_size, std::span<const std::uint8_t> payload) {
  if (source < 0 || source >= team_size) return Rejection::kUnknownSender;
  const std::optional<wire::Parties> p = wire::peek_parties(payload);
  if (!p) return std::nullopt;
  if (p->from != source) return Rejection::kSpoofedSender;
  if (p->to && (*p->to >= team_size || (unicast && *p->to != receiver))) return Rejection::kMisaddressed;
  return std::nullopt;
}

}  // namespace asymtre::distributed

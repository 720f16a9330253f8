// What a robot reports about itself at the end of a run (DESIGN §4a): what it runs, what it
// receives from whom, what it provides to whom. Every protocol delivers one per robot; the
// method boundary (compare/team_judgement.hpp) assembles the team solution from them and core
// judges it.
#pragma once

#include <optional>
#include <vector>

#include "asymtre/core/solution.hpp"

namespace asymtre::distributed {

struct Provision {
  core::RobotIdx to = core::kNoRobot;
  core::ReceivedItem item;
  friend bool operator==(const Provision&, const Provision&) = default;
};

struct Belief {
  std::optional<core::Assignment> own;  // what it runs; receipts name their providers (team ids)
  std::vector<Provision> provides;      // what it believes it sends, to whom
  // Still negotiating at the end: neither solved nor having reported failure (a robot left
  // waiting breaks the "nothing lost" invariant, compare/invariants.hpp).
  bool waiting = false;
  bool solved() const { return own.has_value(); }
  friend bool operator==(const Belief&, const Belief&) = default;
};

}  // namespace asymtre::distributed

// One result assembly for every protocol (DESIGN §4a). At the end of a run each robot reports
// its final belief — what it runs, what it receives from whom, what it provides to whom — and
// assemble_team() builds the team solution from those beliefs alone, the same way for every
// method; core then judges it. Nothing is repaired before judgement.
//
// Rules:
//  - a robot that is dead or absent at the end reports nothing (nullopt) and is failed;
//  - a received item arrives only when its provider is alive, believes it provides that item
//    to that receiver, and can produce it given what it itself runs in the assembled solution
//    (a provider whose own solution did not come together provides only what it derives
//    locally, DESIGN §2). A receiver whose items do not all arrive is failed; this propagates
//    down relay chains (information physically stops flowing), not by asking the validator;
//  - a robot whose own assignment is not one of its potential solutions on the true team (it
//    lost a sensor it relies on) is failed;
//  - belief_mismatch: robots that believe they are solved but are failed in the assembly.
#pragma once

#include <optional>
#include <vector>

#include "asymtre/core/problem.hpp"
#include "asymtre/core/solution.hpp"
#include "asymtre/core/validator.hpp"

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

struct TeamAssembly {
  core::TeamSolution solution;
  core::Evaluation evaluation;            // core::evaluate(truth, solution)
  std::vector<core::RobotIdx> believed_solved;  // robots reporting a solution
  std::vector<core::RobotIdx> mismatched;       // believed solved, failed in the assembly
  std::vector<core::RobotIdx> waiting;          // reported waiting (Belief::waiting)
  int belief_mismatch() const { return static_cast<int>(mismatched.size()); }
};

// `beliefs[r]`: robot r's final report, nullopt when it is dead or absent. Size = truth.size().
TeamAssembly assemble_team(const core::Problem& truth, const std::vector<std::optional<Belief>>& beliefs);

}  // namespace asymtre::distributed

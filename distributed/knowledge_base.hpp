// What a base station (central) or every robot (replicated) knows about the team: one
// capability per robot, newest epoch wins. Turns that knowledge into a core::Problem the
// centralized search can solve, and the search's answer back into team indices; also the
// solution-plan encoding and the assembly of a team solution from what each robot believes.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "asymtre/core/problem.hpp"
#include "asymtre/core/solution.hpp"
#include "asymtre/core/validator.hpp"
#include "asymtre/distributed/capability_wire.hpp"

namespace asymtre::distributed {

// Robot r's capability as it would announce it: its type's sensors and schemas, its overrides.
capwire::Capability capability_of(const core::Scenario& scenario, core::RobotIdx r, std::uint32_t epoch = 0);
// The same for `robot` of `library`'s types, announced as node `id`.
capwire::Capability capability_of(const core::Scenario& library, const core::Robot& robot, RobotId id, std::uint32_t epoch);

class KnowledgeBase {
 public:
  KnowledgeBase() = default;
  KnowledgeBase(const KnowledgeBase& other);  // the copy's index points into its own entries
  KnowledgeBase& operator=(const KnowledgeBase& other);
  KnowledgeBase(KnowledgeBase&&) = default;  // map nodes move with the map: the index stays valid
  KnowledgeBase& operator=(KnowledgeBase&&) = default;

  // Stores `c` when it is new or has a higher epoch than what is held; true when it changed.
  bool update(const capwire::Capability& c);
  const capwire::Capability* find(RobotId robot) const;
  std::size_t size() const { return entries_.size(); }
  // Robots present (not departed); counted as capabilities arrive (read on every arrival).
  std::size_t present() const { return present_; }
  // Cached until the next change: every heartbeat heard reads it, and encoding the whole
  // knowledge base each time made replicated O(n^2) per heartbeat period.
  const capwire::Digest& digest() const;
  // Robots whose capability `theirs` holds newer than we do (what to request from its sender).
  std::vector<RobotId> newer_in(const capwire::Digest& theirs) const;
  const std::map<RobotId, capwire::Capability>& entries() const { return entries_; }
  friend bool operator==(const KnowledgeBase& a, const KnowledgeBase& b) { return a.entries_ == b.entries_; }

 private:
  capwire::Capability* slot(RobotId robot) const;  // held capability or nullptr
  void reindex();

  std::map<RobotId, capwire::Capability> entries_;
  // The entries by robot id, for ids in [0, kIndexed): every capability heard is looked up
  // (n^2 look-ups at deployment), and a walk down a map of 1000 robots was most of that.
  static constexpr RobotId kIndexed = 1 << 16;
  std::vector<capwire::Capability*> index_;
  mutable std::optional<capwire::Digest> digest_;
  std::size_t present_ = 0;
};

// The problem a node can pose from its knowledge: the catalogue's information types, schemas,
// task and parameters, and a team of the known, present robots (ascending robot id), one robot
// type per distinct (sensors, schemas) so interchangeable robots stay one class for the search.
// Capabilities naming schemas or sensors outside the catalogue are skipped (counted).
struct KnownProblem {
  std::optional<core::Problem> problem;  // nullopt when nobody is known
  std::vector<RobotId> robots;           // sub index -> team robot id
  int rejected = 0;                      // capabilities that did not fit the catalogue
};
// `c_max`: Eq. 2's normaliser (default: from the known robots). Robots are named "#<id>".
KnownProblem pose_problem(const core::Scenario& catalogue, const KnowledgeBase& kb, std::optional<double> c_max = std::nullopt);

// A sub-problem's solution in team indices (team size n; unknown robots failed).
core::TeamSolution lift(const KnownProblem& known, const core::TeamSolution& sub, int n);

capwire::SolutionPlan to_plan(const core::TeamSolution& solution, std::uint32_t plan);
// Entries beyond n are ignored, missing ones failed; bad providers are kept as kNoRobot.
core::TeamSolution from_plan(const capwire::SolutionPlan& plan, int n);

}  // namespace asymtre::distributed

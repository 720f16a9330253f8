// The planning step of the central and replicated protocols: a node poses the problem of what it
// knows and runs the anytime search on it, optionally through a private memo of earlier results.
#pragma once

#include <cstdint>
#include <map>

#include "asymtre/centralized/anytime_search.hpp"
#include "asymtre/core/model.hpp"
#include "asymtre/core/solution.hpp"
#include "asymtre/distributed/capability_wire.hpp"
#include "asymtre/distributed/knowledge_base.hpp"

namespace asymtre::distributed {

// Documented default: 1 us of robot CPU per major operation (one utility evaluation and
// comparison, the paper's unit), i.e. a 2007-era embedded CPU doing Eq. 2 in ~1000 cycles.
inline constexpr double kDefaultSecondsPerOperation = 1e-6;
// Default search budget of the protocols: 200 000 operations (0.2 s of virtual time).
inline constexpr std::int64_t kDefaultOperationBudget = 200'000;

// The planning step both methods share: pose the problem of `kb` (with the team's C_max the
// node is programmed with), search, lift to team indices. Deterministic in `kb`; `cache`
// (optional, private to one node) reuses the result for an identical knowledge base.
struct PlanOutcome {
  core::TeamSolution solution;  // team indices
  std::int64_t operations = 0;
  double cpu_seconds = 0.0;
  int known = 0;
};
class PlanCache {
 public:
  const PlanOutcome* find(const Bytes& key) const;
  void put(Bytes key, PlanOutcome outcome);
  std::size_t size() const { return entries_.size(); }

 private:
  std::map<Bytes, PlanOutcome> entries_;
};
PlanOutcome plan_from_knowledge(const core::Scenario& catalogue, const KnowledgeBase& kb, int team_size, double c_max,
                                const centralized::AnytimeSearch::Options& search, PlanCache* cache = nullptr);

}  // namespace asymtre::distributed

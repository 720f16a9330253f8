#include "asymtre/distributed/plan_cache.hpp"

#include <chrono>

#include "asymtre/distributed/robot_knowledge.hpp"

namespace asymtre::distributed {

const PlanOutcome* PlanCache::find(const Bytes& key) const {
  auto it = entries_.find(key);
  return it == entries_.end() ? nullptr : &it->second;
}
void PlanCache::put(Bytes key, PlanOutcome outcome) { entries_.emplace(std::move(key), std::move(outcome)); }

PlanOutcome plan_from_knowledge(const core::Scenario& catalogue, const KnowledgeBase& kb, int team_size, double c_max,
                                const centralized::AnytimeSearch::Options& search, PlanCache* cache) {
  Bytes key;
  if (cache) {
    for (const auto& [robot, c] : kb.entries()) {
      const Bytes b = capwire::encode(c);
      key.insert(key.end(), b.begin(), b.end());
    }
    if (const PlanOutcome* hit = cache->find(key)) return *hit;
  }
  PlanOutcome out;
  out.solution = core::TeamSolution::all_failed(team_size);
  const auto t0 = std::chrono::steady_clock::now();
  const KnownProblem known = pose_problem(catalogue, kb, c_max);
  out.known = static_cast<int>(known.robots.size());
  if (known.problem) {
    const auto summary = centralized::AnytimeSearch::solve(*known.problem, search);
    out.operations = summary.operations;
    out.solution = lift(known, summary.best, team_size);
  }
  out.cpu_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (cache) cache->put(std::move(key), out);
  return out;
}

}  // namespace asymtre::distributed

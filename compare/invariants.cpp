#include "asymtre/compare/invariants.hpp"

namespace asymtre::compare {

namespace {
std::string name(const core::Problem& p, core::RobotIdx r) {
  return r >= 0 && r < p.size() ? p.scenario().team[static_cast<std::size_t>(r)].id : "#" + std::to_string(r);
}
// At most this many entries per invariant: a broken run of 1000 robots stays readable.
constexpr std::size_t kListed = 5;
std::string listed(const core::Problem& p, const std::vector<core::RobotIdx>& robots) {
  std::string s;
  for (std::size_t i = 0; i < robots.size() && i < kListed; ++i) s += (i ? ", " : "") + name(p, robots[i]);
  if (robots.size() > kListed) s += ", … (" + std::to_string(robots.size()) + " robots)";
  return s;
}
}  // namespace

void DeathWatch::observe(const distributed::TraceRecord& e) {
  using distributed::TraceKind;
  const auto in_team = [&](distributed::RobotId r) { return r >= 0 && static_cast<std::size_t>(r) < dead_.size(); };
  if (!in_team(e.from)) return;
  if (e.kind == TraceKind::kDie) dead_[static_cast<std::size_t>(e.from)] = 1;
  else if (e.kind == TraceKind::kRevive) dead_[static_cast<std::size_t>(e.from)] = 0;
  else if (e.kind == TraceKind::kDeliver && dead_[static_cast<std::size_t>(e.from)] && violations_.size() < kListed)
    violations_.push_back("a message from dead robot #" + std::to_string(e.from) + " was delivered to #" + std::to_string(e.to) + " at " +
                          std::to_string(distributed::to_seconds(e.time)) + " s");
}

std::vector<std::string> check_invariants(const core::Problem& problem, const Result& result, std::optional<double> mission_end) {
  const Summary& s = result.summary;
  const core::Evaluation& e = result.evaluation;
  std::vector<std::string> out;
  const auto alive = [&](core::RobotIdx r) {
    return s.alive.empty() || (static_cast<std::size_t>(r) < s.alive.size() && s.alive[static_cast<std::size_t>(r)]);
  };
  // A run its budget cut short has no end state: its robots are mid-negotiation, which its
  // status (budget_exhausted) already says; the other invariants still hold at any moment.
  if (!result.waiting.empty() && s.termination.kind != Termination::Kind::kBudget)
    out.push_back("robots left waiting (neither solved nor failed): " + listed(problem, result.waiting));
  const bool undetectable = mission_end && s.last_fault_at && *s.last_fault_at >= *mission_end;
  if (!result.mismatched.empty() && !undetectable)
    out.push_back("belief_mismatch " + std::to_string(result.mismatched.size()) + ": " + listed(problem, result.mismatched));
  std::vector<core::RobotIdx> relying;
  for (std::size_t r = 0; r < result.solution.robots.size(); ++r) {
    if (!alive(static_cast<core::RobotIdx>(r)) || !result.solution.robots[r]) continue;
    for (const auto& rc : result.solution.robots[r]->receive)
      if (rc.from != core::kNoRobot && !alive(rc.from)) {
        relying.push_back(static_cast<core::RobotIdx>(r));
        break;
      }
  }
  if (!relying.empty()) out.push_back("live robots rely on a dead one: " + listed(problem, relying));
  if (s.open_holds) out.push_back(std::to_string(s.open_holds) + " capacity holds outlive the run");
  if (!e.valid) {
    std::string v = "the team solution is invalid";
    if (!e.violations.empty()) v += ": " + e.violations.front().message;
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace asymtre::compare

#include "asymtre/distributed/belief.hpp"

#include <algorithm>

namespace asymtre::distributed {

TeamAssembly assemble_team(const core::Problem& truth, const std::vector<std::optional<Belief>>& beliefs) {
  const int n = truth.size();
  TeamAssembly out;
  out.solution = core::TeamSolution::all_failed(n);
  auto belief = [&](int r) -> const Belief* {
    if (r < 0 || r >= n || static_cast<std::size_t>(r) >= beliefs.size() || !beliefs[static_cast<std::size_t>(r)]) return nullptr;
    return &*beliefs[static_cast<std::size_t>(r)];
  };
  std::vector<int> choice(static_cast<std::size_t>(n), -1);  // potential-solution index in the assembly
  for (int r = 0; r < n; ++r) {
    const Belief* b = belief(r);
    if (b && b->waiting) out.waiting.push_back(r);
    if (!b || !b->own) continue;
    out.believed_solved.push_back(r);
    // What it believes it runs must be something it can run now (a sensor it lost, a schema it
    // no longer has): else it is failed, and a mismatch.
    const int k = core::find_potential(truth, r, *b->own);
    if (k < 0) continue;
    out.solution.robots[static_cast<std::size_t>(r)] = b->own;
    choice[static_cast<std::size_t>(r)] = k;
  }
  // Information flows only from providers that send it and can make it: drop receivers whose
  // items do not arrive until nothing changes (at most n rounds: every round fails a robot).
  for (bool changed = true; changed;) {
    changed = false;
    for (int r = 0; r < n; ++r) {
      auto& a = out.solution.robots[static_cast<std::size_t>(r)];
      if (!a) continue;
      const bool arrives = std::all_of(a->receive.begin(), a->receive.end(), [&](const core::Receipt& rc) {
        const Belief* p = belief(rc.from);
        if (!p || rc.from == r) return false;
        if (std::find(p->provides.begin(), p->provides.end(), Provision{r, rc.item}) == p->provides.end()) return false;
        const int item = truth.find_item(rc.item);
        return item >= 0 && truth.service(rc.from, choice[static_cast<std::size_t>(rc.from)], item).has_value();
      });
      if (arrives) continue;
      a.reset();
      choice[static_cast<std::size_t>(r)] = -1;
      changed = true;
    }
  }
  for (core::RobotIdx r : out.believed_solved)
    if (!out.solution.robots[static_cast<std::size_t>(r)]) out.mismatched.push_back(r);
  out.evaluation = core::evaluate(truth, out.solution);
  return out;
}

}  // namespace asymtre::distributed

#include "asymtre/core/solution.hpp"

#include <algorithm>
#include <cassert>

namespace asymtre::core {

Assignment make_assignment(const Problem& problem, RobotIdx r, int solution, const std::vector<RobotIdx>& providers) {
  const PotentialSolution& p = problem.potential(r)[static_cast<std::size_t>(solution)];
  assert(providers.size() == p.receive.size());
  Assignment a;
  a.activate = p.activate;
  for (std::size_t i = 0; i < p.receive.size(); ++i)
    a.receive.push_back({problem.items()[static_cast<std::size_t>(p.receive[i])], providers[i]});
  return a;
}

int find_potential(const Problem& problem, RobotIdx r, const Assignment& a) {
  std::vector<SchemaId> act = a.activate;
  std::sort(act.begin(), act.end());
  std::vector<int> items;
  for (const Receipt& rc : a.receive) {
    const int i = problem.find_item(rc.item);
    if (i < 0) return -1;
    items.push_back(i);
  }
  std::sort(items.begin(), items.end());
  const auto& sols = problem.potential(r);
  for (std::size_t k = 0; k < sols.size(); ++k)
    if (sols[k].activate == act && sols[k].receive == items) return static_cast<int>(k);
  return -1;
}

}  // namespace asymtre::core

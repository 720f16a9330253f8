#include "asymtre/core/coalition.hpp"

#include <algorithm>

namespace asymtre::core {

void CoalitionTracker::reset(int n) {
  parent_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) parent_[static_cast<std::size_t>(i)] = i;
  size_.assign(static_cast<std::size_t>(n), 1);
}

int CoalitionTracker::merged_size(std::span<const RobotIdx> members) const {
  // Members are few (one robot's providers): a quadratic de-duplication beats allocating.
  int total = 0;
  for (std::size_t i = 0; i < members.size(); ++i) {
    const RobotIdx ri = root(members[i]);
    bool seen = false;
    for (std::size_t j = 0; j < i && !seen; ++j) seen = root(members[j]) == ri;
    if (!seen) total += root_size(ri);
  }
  return total;
}

namespace {

Coalitions number(const CoalitionTracker& t) {
  const int n = t.robots();
  Coalitions out;
  out.of.assign(static_cast<std::size_t>(n), -1);
  std::vector<int> index(static_cast<std::size_t>(n), -1);  // by root
  for (RobotIdx r = 0; r < n; ++r) {
    const RobotIdx root = t.root(r);
    int& c = index[static_cast<std::size_t>(root)];
    if (c < 0) {
      c = static_cast<int>(out.size.size());
      out.size.push_back(t.root_size(root));
    }
    out.of[static_cast<std::size_t>(r)] = c;
  }
  return out;
}

bool in_range(RobotIdx r, int n) { return r >= 0 && r < n; }

}  // namespace

Coalitions coalitions(int n, const std::set<std::pair<RobotIdx, RobotIdx>>& edges) {
  CoalitionTracker t(n);
  for (const auto& [from, to] : edges)
    if (in_range(from, n) && in_range(to, n)) t.join(from, to);
  return number(t);
}

Coalitions coalitions(const TeamSolution& solution) {
  const int n = static_cast<int>(solution.robots.size());
  CoalitionTracker t(n);
  for (RobotIdx r = 0; r < n; ++r)
    if (const auto& a = solution.robots[static_cast<std::size_t>(r)])
      for (const Receipt& rc : a->receive)
        if (in_range(rc.from, n)) t.join(rc.from, r);
  return number(t);
}

double base_quality(const Problem& problem, const TeamSolution& solution, RobotIdx r) {
  const auto& a = solution.robots[static_cast<std::size_t>(r)];
  if (!a) return 0.0;
  const int n = static_cast<int>(solution.robots.size());
  double q = 0.0;
  for (SchemaId c : a->activate) q += problem.utility(r, c);
  for (const Receipt& rc : a->receive) {
    const int item = problem.find_item(rc.item);
    if (item < 0 || !in_range(rc.from, std::min(n, problem.size()))) continue;
    const auto& pa = solution.robots[static_cast<std::size_t>(rc.from)];
    const int own = pa ? find_potential(problem, rc.from, *pa) : -1;
    if (const auto& sv = problem.service(rc.from, own, item)) q += sv->utility;
  }
  return q;
}

double robot_quality(const Problem& problem, const TeamSolution& solution, RobotIdx r, int coalition_size) {
  if (!solution.robots[static_cast<std::size_t>(r)]) return 0.0;
  return penalized_quality(base_quality(problem, solution, r), coalition_size, problem.scenario().parameters.coalition_penalty);
}

int merged_coalition_size(const std::set<std::pair<RobotIdx, RobotIdx>>& edges, const std::set<RobotIdx>& members, RobotIdx self) {
  // Compact the ids that occur, then one CoalitionTracker over them.
  std::vector<RobotIdx> ids;
  for (const auto& [a, b] : edges)
    if (a >= 0 && b >= 0) {
      ids.push_back(a);
      ids.push_back(b);
    }
  for (RobotIdx m : members)
    if (m >= 0) ids.push_back(m);
  if (self >= 0) ids.push_back(self);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  const auto at = [&](RobotIdx r) { return static_cast<RobotIdx>(std::lower_bound(ids.begin(), ids.end(), r) - ids.begin()); };
  CoalitionTracker t(static_cast<int>(ids.size()));
  for (const auto& [a, b] : edges)
    if (a >= 0 && b >= 0) t.join(at(a), at(b));
  RobotIdx first = kNoRobot;
  const auto link = [&](RobotIdx m) {
    if (m < 0) return;
    if (first == kNoRobot) first = at(m);
    t.join(first, at(m));
  };
  for (RobotIdx m : members) link(m);
  link(self);
  return first == kNoRobot ? 0 : t.size(first);
}

}  // namespace asymtre::core

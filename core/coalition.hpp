// Coalitions (weakly connected components of the helps graph provider -> receiver) and the
// robot quality Q_r of DESIGN §2: the one implementation the validator, the searches and the
// agents share.
#pragma once

#include <algorithm>
#include <set>
#include <span>
#include <utility>
#include <vector>

#include "asymtre/core/solution.hpp"

namespace asymtre::core {

// Union-find by size over robots 0..n-1 for incremental use in searches. No path compression,
// so find() is const and joins can be undone in LIFO order (branch and bound); union by size
// keeps the depth at most log2(n). Copying is cheap (two vectors of n ints).
class CoalitionTracker {
 public:
  explicit CoalitionTracker(int n = 0) { reset(n); }
  // Every robot alone again; reuses the storage.
  void reset(int n);
  int robots() const { return static_cast<int>(parent_.size()); }

  // Representative of r's coalition; equal roots mean the same coalition.
  RobotIdx root(RobotIdx r) const {
    while (parent_[static_cast<std::size_t>(r)] != r) r = parent_[static_cast<std::size_t>(r)];
    return r;
  }
  // Size of the coalition whose root is `root` (saves a second find in hot loops).
  int root_size(RobotIdx root) const { return size_[static_cast<std::size_t>(root)]; }
  int size(RobotIdx r) const { return root_size(root(r)); }
  bool same(RobotIdx a, RobotIdx b) const { return root(a) == root(b); }
  // Size of the coalition a and b would form if joined.
  int merged_size(RobotIdx a, RobotIdx b) const {
    const RobotIdx ra = root(a), rb = root(b);
    return ra == rb ? root_size(ra) : root_size(ra) + root_size(rb);
  }
  // Size of the coalition all of `members` would form if joined (distinct coalitions summed).
  int merged_size(std::span<const RobotIdx> members) const;

  // Joins the coalitions of a and b. Returns an undo token: the absorbed root, or -1 when a and
  // b were already in one coalition.
  int join(RobotIdx a, RobotIdx b) {
    a = root(a);
    b = root(b);
    if (a == b) return -1;
    if (root_size(a) < root_size(b)) std::swap(a, b);
    parent_[static_cast<std::size_t>(b)] = a;
    size_[static_cast<std::size_t>(a)] += size_[static_cast<std::size_t>(b)];
    return b;
  }
  // Undoes the join that returned `token`; joins must be undone last-in first-out.
  void undo(int token) {
    if (token < 0) return;
    const RobotIdx a = parent_[static_cast<std::size_t>(token)];
    size_[static_cast<std::size_t>(a)] -= size_[static_cast<std::size_t>(token)];
    parent_[static_cast<std::size_t>(token)] = token;
  }

 private:
  std::vector<RobotIdx> parent_;
  std::vector<int> size_;
};

// The coalitions of a team: robots numbered 0..n-1, coalitions numbered in order of their
// lowest robot.
struct Coalitions {
  std::vector<int> of;    // coalition index of each robot
  std::vector<int> size;  // size of each coalition
  int size_of(RobotIdx r) const { return size[static_cast<std::size_t>(of[static_cast<std::size_t>(r)])]; }
};

// From distinct helps edges (provider, receiver); edges with an endpoint outside [0, n) are
// ignored.
Coalitions coalitions(int n, const std::set<std::pair<RobotIdx, RobotIdx>>& edges);
// From a team solution's receipts (n = solution.robots.size()); providers out of range are
// ignored.
Coalitions coalitions(const TeamSolution& solution);

// Q_r from its value before the penalty: max(0, base − λ·(coalition_size − 1)). Inline: the
// searches call it per candidate.
inline double penalized_quality(double base, int coalition_size, double lambda) {
  return std::max(0.0, base - lambda * (coalition_size - 1));
}
// Q_r before the penalty: Σ U of r's own activations + Σ over its received items of the
// provider's dedicated-service utility (given the provider's own chosen solution). 0 for a
// failed robot; a receipt whose provider is out of range or cannot serve it adds nothing
// (the validator reports those).
double base_quality(const Problem& problem, const TeamSolution& solution, RobotIdx r);
// Q_r of DESIGN §2: penalized_quality(base_quality(...), coalition_size, λ of the scenario);
// 0 for a failed robot.
double robot_quality(const Problem& problem, const TeamSolution& solution, RobotIdx r, int coalition_size);

// Size of the weakly connected component of the graph `edges` (pairs of robot ids, either
// direction) that contains every robot of `members` and `self` once they are all joined: the
// coalition a robot would end up in by linking with `members`. Robots need not be 0..n-1;
// negative ids (kNoRobot for `self`) are not robots and are ignored; 0 when no robot is left.
int merged_coalition_size(const std::set<std::pair<RobotIdx, RobotIdx>>& edges, const std::set<RobotIdx>& members,
                          RobotIdx self = kNoRobot);

}  // namespace asymtre::core

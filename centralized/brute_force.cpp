#include "asymtre/centralized/brute_force.hpp"

#include <algorithm>
#include <bit>
#include <stdexcept>
#include <string>
#include <vector>

#include "asymtre/core/coalition.hpp"

namespace asymtre::centralized {

using core::Problem;
using core::RobotIdx;

namespace {

// Deliberately simple and independent of the exact search: no bounds, no symmetry.
class Enumerator {
 public:
  explicit Enumerator(const Problem& p) : p_(p), n_(p.size()), choice_(static_cast<std::size_t>(n_), -1) {}

  void run() {
    best_ = core::TeamSolution::all_failed(n_);
    choices(0);
  }
  core::TeamSolution best_;
  std::int64_t count_ = 0;

 private:
  struct Slot {
    RobotIdx r;
    int pos;
    int item;
  };

  void choices(RobotIdx r) {
    if (r == n_) {
      slots_.clear();
      for (RobotIdx x = 0; x < n_; ++x) {
        const int c = choice_[static_cast<std::size_t>(x)];
        if (c < 0) continue;
        const auto& recv = p_.potential(x)[static_cast<std::size_t>(c)].receive;
        for (int pos = 0; pos < static_cast<int>(recv.size()); ++pos) slots_.push_back({x, pos, recv[static_cast<std::size_t>(pos)]});
      }
      from_.assign(slots_.size(), core::kNoRobot);
      helped_.assign(static_cast<std::size_t>(n_), 0);
      providers(0);
      return;
    }
    const auto& sols = p_.potential(r);
    for (int c = -1; c < static_cast<int>(sols.size()); ++c) {
      if (c >= 0 && p_.self_sufficient(r) && !sols[static_cast<std::size_t>(c)].local()) continue;
      choice_[static_cast<std::size_t>(r)] = c;
      choices(r + 1);
    }
    choice_[static_cast<std::size_t>(r)] = -1;
  }

  void providers(std::size_t i) {
    if (i == slots_.size()) {
      leaf();
      return;
    }
    const Slot& s = slots_[i];
    for (RobotIdx q = 0; q < n_; ++q) {
      if (q == s.r || !p_.service(q, choice_[static_cast<std::size_t>(q)], s.item)) continue;
      const unsigned before = helped_[static_cast<std::size_t>(q)];
      helped_[static_cast<std::size_t>(q)] |= 1u << s.r;
      if (std::popcount(helped_[static_cast<std::size_t>(q)]) <= p_.scenario().parameters.max_to_help) {
        from_[i] = q;
        providers(i + 1);
      }
      helped_[static_cast<std::size_t>(q)] = before;
    }
  }

  void leaf() {
    // Acyclic: repeatedly remove robots nobody still unremoved provides to.
    unsigned left = (1u << n_) - 1u;
    bool progress = true;
    while (left && progress) {
      progress = false;
      for (RobotIdx v = 0; v < n_; ++v) {
        if (!(left & (1u << v))) continue;
        bool has_provider = false;
        for (RobotIdx u = 0; u < n_; ++u)
          if ((left & (1u << u)) && (helped_[static_cast<std::size_t>(u)] & (1u << v))) has_provider = true;
        if (!has_provider) {
          left &= ~(1u << v);
          progress = true;
        }
      }
    }
    if (left) return;  // a cycle remains
    core::CoalitionTracker coalitions(n_);
    for (RobotIdx v = 0; v < n_; ++v)
      for (RobotIdx u = 0; u < n_; ++u)
        if (helped_[static_cast<std::size_t>(v)] & (1u << u)) coalitions.join(v, u);
    if (const auto cap = p_.scenario().parameters.max_coalition_size)
      for (RobotIdx r = 0; r < n_; ++r)
        if (coalitions.size(r) > *cap) return;
    ++count_;
    int solved = 0;
    double total = 0.0;
    std::vector<double> q(static_cast<std::size_t>(n_), 0.0);
    for (RobotIdx r = 0; r < n_; ++r)
      if (choice_[static_cast<std::size_t>(r)] >= 0) {
        ++solved;
        q[static_cast<std::size_t>(r)] = p_.local_utility(r, choice_[static_cast<std::size_t>(r)]);
      }
    for (std::size_t i = 0; i < slots_.size(); ++i)
      q[static_cast<std::size_t>(slots_[i].r)] +=
          p_.service(from_[i], choice_[static_cast<std::size_t>(from_[i])], slots_[i].item)->utility;
    for (RobotIdx r = 0; r < n_; ++r)
      if (choice_[static_cast<std::size_t>(r)] >= 0)
        total += core::penalized_quality(q[static_cast<std::size_t>(r)], coalitions.size(r), p_.scenario().parameters.coalition_penalty);
    const double quality = n_ > 0 ? total / n_ : 0.0;
    if (count_ > 1 && (solved < best_solved_ || (solved == best_solved_ && quality <= best_quality_ + 1e-12))) return;
    best_solved_ = solved;
    best_quality_ = quality;
    best_ = core::TeamSolution::all_failed(n_);
    std::vector<std::vector<RobotIdx>> prov(static_cast<std::size_t>(n_));
    for (RobotIdx r = 0; r < n_; ++r)
      if (choice_[static_cast<std::size_t>(r)] >= 0)
        prov[static_cast<std::size_t>(r)].assign(
            p_.potential(r)[static_cast<std::size_t>(choice_[static_cast<std::size_t>(r)])].receive.size(), core::kNoRobot);
    for (std::size_t i = 0; i < slots_.size(); ++i)
      prov[static_cast<std::size_t>(slots_[i].r)][static_cast<std::size_t>(slots_[i].pos)] = from_[i];
    for (RobotIdx r = 0; r < n_; ++r)
      if (choice_[static_cast<std::size_t>(r)] >= 0)
        best_.robots[static_cast<std::size_t>(r)] =
            core::make_assignment(p_, r, choice_[static_cast<std::size_t>(r)], prov[static_cast<std::size_t>(r)]);
  }

  const Problem& p_;
  const int n_;
  std::vector<int> choice_;
  std::vector<Slot> slots_;
  std::vector<RobotIdx> from_;
  std::vector<unsigned> helped_;  // per provider: bitmask of distinct receivers
  int best_solved_ = 0;
  double best_quality_ = 0.0;
};

}  // namespace

BruteForceResult brute_force(const Problem& problem) {
  if (problem.size() > kMaxBruteForceRobots)
    throw std::invalid_argument("brute_force: at most " + std::to_string(kMaxBruteForceRobots) + " robots, got " +
                                std::to_string(problem.size()));
  Enumerator e(problem);
  e.run();
  BruteForceResult out;
  out.best = std::move(e.best_);
  out.evaluation = core::evaluate(problem, out.best);
  out.solutions = e.count_;
  return out;
}

}  // namespace asymtre::centralized

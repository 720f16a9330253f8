// Composable termination conditions for the centralized searches (OMPL's
// PlannerTerminationCondition, DESIGN §5): a condition is a predicate over the search's
// Progress, combinable with || and &&, and reports which of its parts fired so a Summary can
// say why the search stopped.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace asymtre::centralized {

enum class TerminationKind {
  kNone,             // not terminated (or the condition never fired)
  kWallTime,         // wall-clock budget spent
  kOperationBudget,  // major-operation budget spent (utility evaluations; B&B nodes for exact)
  kIterationBudget,  // ordering budget (anytime) or node budget (exact) spent
  kFirstSolution,    // a first complete team solution exists
  kExhausted,        // every ordering tried / the branch-and-bound tree closed
  kProvenOptimal,    // the incumbent meets an upper bound
};

const char* to_string(TerminationKind kind);

// What a search exposes to its termination condition. Updated by the search; cheap to read.
struct Progress {
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  std::int64_t operations = 0;  // the paper's "major operation": utility evaluations
  std::int64_t iterations = 0;  // orderings tried (anytime) / nodes expanded (exact)
  std::int64_t solutions = 0;   // complete team solutions produced so far
  bool exhausted = false;
  bool proven_optimal = false;
  double elapsed_seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); }
};

class TerminationCondition {
 public:
  using Predicate = std::function<bool(const Progress&)>;

  // Never fires (the search still stops when its space is exhausted).
  TerminationCondition();
  TerminationCondition(TerminationKind kind, std::string description, Predicate predicate);
  // A leaf that also states its bound (limit()).
  TerminationCondition(TerminationKind kind, std::string description, Predicate predicate, double limit);

  // The kind of the part that fired, or kNone. For a && b: the kind of b when both fired.
  TerminationKind check(const Progress& progress) const;
  bool operator()(const Progress& progress) const { return check(progress) != TerminationKind::kNone; }
  const std::string& description() const;
  // The bound this condition puts on one quantity, for a solver or a simulation that cannot poll
  // a predicate (CBC's deadline, a simulation's event budget): the wall seconds of wall_time(),
  // the count of operation_budget() or iteration_budget(). a || b: the smaller of the two; a && b:
  // the larger, and none unless both sides bound it. nullopt: unbounded.
  std::optional<double> limit(TerminationKind kind) const;

  friend TerminationCondition operator||(const TerminationCondition& a, const TerminationCondition& b);
  friend TerminationCondition operator&&(const TerminationCondition& a, const TerminationCondition& b);

 private:
  struct Node;
  explicit TerminationCondition(std::shared_ptr<const Node> node) : node_(std::move(node)) {}
  std::shared_ptr<const Node> node_;  // shared: copies are cheap, conditions are immutable
};

TerminationCondition never();
TerminationCondition wall_time(double seconds);  // seconds >= 0
TerminationCondition operation_budget(std::int64_t operations);
TerminationCondition iteration_budget(std::int64_t iterations);
TerminationCondition first_solution();
TerminationCondition exhausted();
TerminationCondition proven_optimal();

}  // namespace asymtre::centralized

#include "asymtre/centralized/termination.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace asymtre::centralized {

const char* to_string(TerminationKind kind) {
  switch (kind) {
    case TerminationKind::kNone:
      return "none";
    case TerminationKind::kWallTime:
      return "wall_time";
    case TerminationKind::kOperationBudget:
      return "operation_budget";
    case TerminationKind::kIterationBudget:
      return "iteration_budget";
    case TerminationKind::kFirstSolution:
      return "first_solution";
    case TerminationKind::kExhausted:
      return "exhausted";
    case TerminationKind::kProvenOptimal:
      return "proven_optimal";
  }
  return "?";
}

// A leaf (kind + predicate) or a binary combination of two conditions.
struct TerminationCondition::Node {
  enum class Op { kLeaf, kOr, kAnd } op = Op::kLeaf;
  TerminationKind kind = TerminationKind::kNone;
  std::string description;
  Predicate predicate;
  std::optional<double> limit;  // a leaf's stated bound on its kind's quantity
  std::shared_ptr<const Node> left, right;

  std::optional<double> limit_of(TerminationKind k) const {
    if (op == Op::kLeaf) return kind == k ? limit : std::nullopt;
    const std::optional<double> a = left->limit_of(k), b = right->limit_of(k);
    if (op == Op::kOr) {
      if (a && b) return std::min(*a, *b);
      return a ? a : b;
    }
    if (a && b) return std::max(*a, *b);
    return std::nullopt;
  }

  TerminationKind check(const Progress& p) const {
    switch (op) {
      case Op::kLeaf:
        return predicate && predicate(p) ? kind : TerminationKind::kNone;
      case Op::kOr: {
        const TerminationKind a = left->check(p);
        return a != TerminationKind::kNone ? a : right->check(p);
      }
      case Op::kAnd: {
        if (left->check(p) == TerminationKind::kNone) return TerminationKind::kNone;
        return right->check(p);
      }
    }
    return TerminationKind::kNone;
  }
};

TerminationCondition::TerminationCondition() : TerminationCondition(TerminationKind::kNone, "never", nullptr) {}

TerminationCondition::TerminationCondition(TerminationKind kind, std::string description, Predicate predicate) {
  auto node = std::make_shared<Node>();
  node->kind = kind;
  node->description = std::move(description);
  node->predicate = std::move(predicate);
  node_ = std::move(node);
}

TerminationCondition::TerminationCondition(TerminationKind kind, std::string description, Predicate predicate, double limit)
    : TerminationCondition(kind, std::move(description), std::move(predicate)) {
  auto node = std::make_shared<Node>(*node_);
  node->limit = limit;
  node_ = std::move(node);
}

std::optional<double> TerminationCondition::limit(TerminationKind kind) const { return node_->limit_of(kind); }

TerminationKind TerminationCondition::check(const Progress& progress) const { return node_->check(progress); }

const std::string& TerminationCondition::description() const { return node_->description; }

TerminationCondition operator||(const TerminationCondition& a, const TerminationCondition& b) {
  auto node = std::make_shared<TerminationCondition::Node>();
  node->op = TerminationCondition::Node::Op::kOr;
  node->description = "(" + a.description() + " || " + b.description() + ")";
  node->left = a.node_;
  node->right = b.node_;
  return TerminationCondition(std::shared_ptr<const TerminationCondition::Node>(std::move(node)));
}

TerminationCondition operator&&(const TerminationCondition& a, const TerminationCondition& b) {
  auto node = std::make_shared<TerminationCondition::Node>();
  node->op = TerminationCondition::Node::Op::kAnd;
  node->description = "(" + a.description() + " && " + b.description() + ")";
  node->left = a.node_;
  node->right = b.node_;
  return TerminationCondition(std::shared_ptr<const TerminationCondition::Node>(std::move(node)));
}

TerminationCondition never() { return TerminationCondition(); }

TerminationCondition wall_time(double seconds) {
  if (!(seconds >= 0.0)) throw std::invalid_argument("wall_time: seconds must be >= 0");
  // Convert once so polling is one clock read and one comparison.
  const auto budget = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(seconds));
  return {TerminationKind::kWallTime, "wall_time(" + std::to_string(seconds) + " s)",
          [budget](const Progress& p) { return std::chrono::steady_clock::now() - p.start >= budget; }, seconds};
}

TerminationCondition operation_budget(std::int64_t operations) {
  if (operations < 0) throw std::invalid_argument("operation_budget: must be >= 0");
  return {TerminationKind::kOperationBudget, "operation_budget(" + std::to_string(operations) + ")",
          [operations](const Progress& p) { return p.operations >= operations; }, static_cast<double>(operations)};
}

TerminationCondition iteration_budget(std::int64_t iterations) {
  if (iterations < 0) throw std::invalid_argument("iteration_budget: must be >= 0");
  return {TerminationKind::kIterationBudget, "iteration_budget(" + std::to_string(iterations) + ")",
          [iterations](const Progress& p) { return p.iterations >= iterations; }, static_cast<double>(iterations)};
}

TerminationCondition first_solution() {
  return {TerminationKind::kFirstSolution, "first_solution", [](const Progress& p) { return p.solutions > 0; }};
}

TerminationCondition exhausted() {
  return {TerminationKind::kExhausted, "exhausted", [](const Progress& p) { return p.exhausted; }};
}

TerminationCondition proven_optimal() {
  return {TerminationKind::kProvenOptimal, "proven_optimal", [](const Progress& p) { return p.proven_optimal; }};
}

}  // namespace asymtre::centralized

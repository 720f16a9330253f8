#include "asymtre/centralized/termination.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace asymtre::centralized {
namespace {

TEST(Termination, LeavesFireOnTheirOwnFigures) {
  Progress p;
  EXPECT_EQ(never().check(p), TerminationKind::kNone);
  EXPECT_EQ(first_solution().check(p), TerminationKind::kNone);
  p.solutions = 1;
  EXPECT_EQ(first_solution().check(p), TerminationKind::kFirstSolution);
  EXPECT_FALSE(operation_budget(10)(p));
  p.operations = 10;
  EXPECT_EQ(operation_budget(10).check(p), TerminationKind::kOperationBudget);
  p.iterations = 3;
  EXPECT_EQ(iteration_budget(3).check(p), TerminationKind::kIterationBudget);
  EXPECT_FALSE(exhausted()(p));
  p.exhausted = true;
  EXPECT_TRUE(exhausted()(p));
  p.proven_optimal = true;
  EXPECT_EQ(proven_optimal().check(p), TerminationKind::kProvenOptimal);
}

TEST(Termination, WallTime) {
  Progress p;
  EXPECT_EQ(wall_time(0.0).check(p), TerminationKind::kWallTime);
  EXPECT_EQ(wall_time(3600.0).check(p), TerminationKind::kNone);
  EXPECT_THROW(wall_time(-1.0), std::invalid_argument);
  EXPECT_THROW(operation_budget(-1), std::invalid_argument);
}

TEST(Termination, OrReportsTheFirstPartThatFiredAndAndNeedsBoth) {
  Progress p;
  p.operations = 5;
  const auto either = wall_time(3600.0) || operation_budget(5) || first_solution();
  EXPECT_EQ(either.check(p), TerminationKind::kOperationBudget);
  const auto both = first_solution() && operation_budget(5);
  EXPECT_EQ(both.check(p), TerminationKind::kNone);
  p.solutions = 1;
  EXPECT_EQ(both.check(p), TerminationKind::kOperationBudget);
  EXPECT_EQ(both.description(), "(first_solution && operation_budget(5))");
  // Copies share the immutable tree.
  // NOLINTNEXTLINE(performance-unnecessary-copy-initialization): the copy is the subject
  const TerminationCondition copy = both;
  EXPECT_EQ(copy.check(p), TerminationKind::kOperationBudget);
  EXPECT_STREQ(to_string(TerminationKind::kProvenOptimal), "proven_optimal");
}

TEST(Termination, LimitStatesTheBoundOfEachKind) {
  EXPECT_FALSE(never().limit(TerminationKind::kWallTime));
  EXPECT_FALSE(first_solution().limit(TerminationKind::kWallTime));
  const auto t = wall_time(2.5) || iteration_budget(40) || wall_time(1.5);
  EXPECT_EQ(t.limit(TerminationKind::kWallTime), 1.5);  // either stops it: the sooner
  EXPECT_EQ(t.limit(TerminationKind::kIterationBudget), 40.0);
  EXPECT_FALSE(t.limit(TerminationKind::kOperationBudget));
  EXPECT_EQ((wall_time(2.0) && wall_time(3.0)).limit(TerminationKind::kWallTime), 3.0);  // both must fire: the later
  EXPECT_FALSE((wall_time(2.0) && first_solution()).limit(TerminationKind::kWallTime));  // the other part may never fire
  EXPECT_EQ(operation_budget(7).limit(TerminationKind::kOperationBudget), 7.0);
}

}  // namespace
}  // namespace asymtre::centralized

#include "asymtre/core/coalition.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "asymtre/core/random.hpp"
#include "asymtre/core/validator.hpp"
#include "tests/core/fixtures.hpp"

namespace asymtre::core {
namespace {

TEST(CoalitionTracker, JoinSizesAndLifoUndo) {
  CoalitionTracker t(6);
  EXPECT_EQ(t.robots(), 6);
  for (RobotIdx r = 0; r < 6; ++r) EXPECT_EQ(t.size(r), 1);
  const int a = t.join(0, 1);
  const int b = t.join(2, 1);  // {0, 1, 2}
  const int c = t.join(4, 5);  // {4, 5}
  EXPECT_GE(a, 0);
  EXPECT_GE(b, 0);
  EXPECT_GE(c, 0);
  EXPECT_EQ(t.join(0, 2), -1);  // already one coalition
  EXPECT_EQ(t.size(0), 3);
  EXPECT_EQ(t.size(2), 3);
  EXPECT_EQ(t.size(3), 1);
  EXPECT_EQ(t.size(5), 2);
  EXPECT_EQ(t.root_size(t.root(4)), 2);
  EXPECT_TRUE(t.same(0, 2));
  EXPECT_FALSE(t.same(0, 4));
  EXPECT_EQ(t.merged_size(0, 4), 5);
  EXPECT_EQ(t.merged_size(1, 2), 3);
  const std::vector<RobotIdx> set{1, 3, 5, 0, 4};
  EXPECT_EQ(t.merged_size(set), 6);  // {0,1,2} + {3} + {4,5}
  EXPECT_EQ(t.merged_size(std::vector<RobotIdx>{3}), 1);
  EXPECT_EQ(t.merged_size(std::vector<RobotIdx>{}), 0);

  const CoalitionTracker copy = t;
  t.undo(-1);  // no-op token
  t.undo(c);
  EXPECT_EQ(t.size(4), 1);
  EXPECT_EQ(t.size(5), 1);
  t.undo(b);
  EXPECT_EQ(t.size(0), 2);
  EXPECT_EQ(t.size(2), 1);
  EXPECT_FALSE(t.same(1, 2));
  t.undo(a);
  for (RobotIdx r = 0; r < 6; ++r) EXPECT_EQ(t.size(r), 1);
  EXPECT_EQ(copy.size(0), 3);  // the copy is independent
  t.reset(3);
  EXPECT_EQ(t.robots(), 3);
  EXPECT_EQ(t.size(2), 1);
}

TEST(Coalitions, HandMadeHelpsGraph) {
  // 4 -> 1, 4 -> 2, 0 -> 3; robot 5 alone; (5, 9) and (-1, 2) are out of range.
  const std::set<std::pair<RobotIdx, RobotIdx>> edges{{4, 1}, {4, 2}, {0, 3}, {5, 9}, {-1, 2}};
  const Coalitions c = coalitions(6, edges);
  EXPECT_EQ(c.of, (std::vector<int>{0, 1, 1, 0, 1, 2}));
  EXPECT_EQ(c.size, (std::vector<int>{2, 3, 1}));
  EXPECT_EQ(c.size_of(2), 3);
  EXPECT_EQ(c.size_of(5), 1);
  const Coalitions none = coalitions(3, {});
  EXPECT_EQ(none.of, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(none.size, (std::vector<int>{1, 1, 1}));
}

class CoalitionQuality : public ::testing::Test {
 protected:
  CoalitionQuality() : problem_(testing::transport_simple(2)), s_(problem_.scenario()) {}
  SchemaId sc(const char* n) const { return s_.find_schema(n); }
  ReceivedItem item(const char* info, const char* sent) const { return {s_.find_information(info), s_.find_information(sent), sc("CS1")}; }
  Assignment local() const { return {{sc("PS1"), sc("PS2"), sc("MS1")}, {}}; }
  Assignment helped_ii(RobotIdx from) const { return {{sc("PS2"), sc("MS1")}, {{item("F1", "F2"), from}}}; }
  Assignment helped_iii(RobotIdx from) const { return {{sc("PS2"), sc("PS3"), sc("PS4"), sc("MS1")}, {{item("F2", "F1"), from}}}; }
  // Fig. 3 left: r5 gives F1 to r2 and r3, r1 gives F2 to r4.
  TeamSolution fig3_left() const { return {{local(), helped_ii(4), helped_ii(4), helped_iii(0), local()}}; }

  Problem problem_;
  const Scenario& s_;
};

// Utilities as in validator_test.cpp (w = 0.5, C_max = 3).
constexpr double kU345 = 0.35 - 1.0 / 3.0;
constexpr double kUcs = 0.45 - 1.0 / 6.0;
constexpr double kLocal = 0.0 + 0.5 + 0.45;
constexpr double kHelpedII = 0.5 + 0.45 + 2 * kU345 + kUcs;
constexpr double kHelpedIII = 0.5 + kU345 + kU345 + 0.45 + kUcs;

TEST_F(CoalitionQuality, TeamSolutionComponents) {
  TeamSolution sol = fig3_left();
  Coalitions c = coalitions(sol);
  EXPECT_EQ(c.of, (std::vector<int>{0, 1, 1, 0, 1}));
  EXPECT_EQ(c.size, (std::vector<int>{2, 3}));
  // An unknown provider adds no edge; a failed robot stays alone.
  sol.robots[3]->receive[0].from = kNoRobot;
  sol.robots[2] = std::nullopt;
  c = coalitions(sol);
  EXPECT_EQ(c.of, (std::vector<int>{0, 1, 2, 3, 1}));
  EXPECT_EQ(c.size, (std::vector<int>{1, 2, 1, 1}));
}

TEST_F(CoalitionQuality, RobotQualityPenaltyAndFloor) {
  const TeamSolution sol = fig3_left();
  EXPECT_NEAR(base_quality(problem_, sol, 0), kLocal, 1e-12);
  EXPECT_NEAR(base_quality(problem_, sol, 1), kHelpedII, 1e-12);
  EXPECT_NEAR(base_quality(problem_, sol, 3), kHelpedIII, 1e-12);
  // λ = 0.05: r2 in a coalition of 3, r4 in one of 2.
  EXPECT_NEAR(robot_quality(problem_, sol, 1, 3), kHelpedII - 0.10, 1e-12);
  EXPECT_NEAR(robot_quality(problem_, sol, 3, 2), kHelpedIII - 0.05, 1e-12);
  EXPECT_NEAR(robot_quality(problem_, sol, 0, 1), kLocal, 1e-12);  // alone: no penalty
  // The validator uses exactly this function.
  const Evaluation ev = evaluate(problem_, sol);
  ASSERT_TRUE(ev.valid);
  for (RobotIdx r = 0; r < 5; ++r)
    EXPECT_EQ(ev.robot_quality[static_cast<std::size_t>(r)],
              robot_quality(problem_, sol, r, ev.coalition_size[static_cast<std::size_t>(ev.coalition[static_cast<std::size_t>(r)])]));
  // A failed robot has Q_r = 0 whatever its coalition.
  TeamSolution failed = sol;
  failed.robots[0] = std::nullopt;
  EXPECT_EQ(base_quality(problem_, failed, 0), 0.0);
  EXPECT_EQ(robot_quality(problem_, failed, 0, 2), 0.0);
  // Penalty and floor, exact in binary.
  EXPECT_EQ(penalized_quality(1.0, 1, 0.5), 1.0);
  EXPECT_EQ(penalized_quality(1.0, 3, 0.25), 0.5);
  EXPECT_EQ(penalized_quality(1.0, 5, 0.25), 0.0);
  EXPECT_EQ(penalized_quality(0.5, 4, 0.25), 0.0);  // 0.5 − 0.75 floored
  EXPECT_EQ(penalized_quality(0.75, 3, 0.0), 0.75);
  // With a large λ the floor binds for the helped robots: 0.95 − 20·2 < 0.
  Scenario big = problem_.scenario();
  big.parameters.coalition_penalty = 20.0;
  const Problem pb(big);
  EXPECT_EQ(robot_quality(pb, sol, 4, 3), 0.0);
  EXPECT_NEAR(robot_quality(pb, sol, 4, 1), kLocal, 1e-12);
}

TEST(MergedCoalitionSize, HandMade) {
  const std::set<std::pair<RobotIdx, RobotIdx>> edges{{1, 2}, {4, 3}, {4, 5}, {20, 10}};
  EXPECT_EQ(merged_coalition_size(edges, {}, 1), 2);       // {1, 2}
  EXPECT_EQ(merged_coalition_size(edges, {2}, 1), 2);      // already together
  EXPECT_EQ(merged_coalition_size(edges, {3}, 1), 5);      // {1, 2} + {3, 4, 5}
  EXPECT_EQ(merged_coalition_size(edges, {7}, 1), 3);      // 7 knows nobody
  EXPECT_EQ(merged_coalition_size(edges, {10, 5}, 0), 6);  // {0} + {10, 20} + {3, 4, 5}
  EXPECT_EQ(merged_coalition_size(edges, {1, 5}), 5);      // no self
  EXPECT_EQ(merged_coalition_size(edges, {}), 0);
  EXPECT_EQ(merged_coalition_size({}, {}, 6), 1);
  EXPECT_EQ(merged_coalition_size({{-1, 2}}, {2}, 6), 2);  // negative ids are not robots
}

// The ASyMTRe-D agent's flood fill (distributed/asymtre_d_agent.cpp merged_size) as reference.
int flood_fill(const std::set<std::pair<RobotIdx, RobotIdx>>& edges, std::set<RobotIdx> seen) {
  std::vector<RobotIdx> stack(seen.begin(), seen.end());
  while (!stack.empty()) {
    const RobotIdx x = stack.back();
    stack.pop_back();
    for (const auto& [a, b] : edges) {
      const RobotIdx y = a == x ? b : (b == x ? a : -1);
      if (y >= 0 && seen.insert(y).second) stack.push_back(y);
    }
  }
  return static_cast<int>(seen.size());
}

TEST(MergedCoalitionSize, MatchesFloodFillOnRandomGraphs) {
  Rng rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    const auto n = static_cast<int>(2 + rng.below(12));
    std::set<std::pair<RobotIdx, RobotIdx>> edges;
    const auto m = rng.below(static_cast<std::uint64_t>(n) + 3);
    for (std::uint64_t i = 0; i < m; ++i) {
      const auto a = static_cast<RobotIdx>(rng.below(static_cast<std::uint64_t>(n)));
      const auto b = static_cast<RobotIdx>(rng.below(static_cast<std::uint64_t>(n)));
      if (a != b) edges.emplace(a, b);
    }
    const auto self = static_cast<RobotIdx>(rng.below(static_cast<std::uint64_t>(n)));
    std::set<RobotIdx> members;
    for (std::uint64_t i = rng.below(4); i > 0; --i) members.insert(static_cast<RobotIdx>(rng.below(static_cast<std::uint64_t>(n))));
    std::set<RobotIdx> all = members;
    all.insert(self);
    EXPECT_EQ(merged_coalition_size(edges, members, self), flood_fill(edges, all)) << "trial " << trial;
    // Same answer as the coalitions of the whole graph when the members are one robot.
    if (members.empty()) {
      EXPECT_EQ(merged_coalition_size(edges, {}, self), coalitions(n, edges).size_of(self));
    }
  }
}

}  // namespace
}  // namespace asymtre::core

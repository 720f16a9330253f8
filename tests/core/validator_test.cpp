#include "asymtre/core/validator.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "tests/core/fixtures.hpp"

namespace asymtre::core {
namespace {

class ValidatorTest : public ::testing::Test {
 protected:
  explicit ValidatorTest(int k = 2) : problem_(testing::transport_simple(k)), s_(problem_.scenario()) {}

  SchemaId sc(const char* n) const { return s_.find_schema(n); }
  InfoId in(const char* n) const { return s_.find_information(n); }
  ReceivedItem item(const char* info, const char* sent) const { return {in(info), in(sent), sc("CS1")}; }
  Assignment local() const { return {{sc("PS1"), sc("PS2"), sc("MS1")}, {}}; }
  Assignment helped_ii(RobotIdx from) const { return {{sc("PS2"), sc("MS1")}, {{item("F1", "F2"), from}}}; }
  Assignment helped_iii(RobotIdx from) const { return {{sc("PS2"), sc("PS3"), sc("PS4"), sc("MS1")}, {{item("F2", "F1"), from}}}; }

  // Fig. 3 left: IV (r5) gives F1 to both IIs, I (r1) gives F2 to III (r4).
  TeamSolution fig3_left() const { return {{local(), helped_ii(4), helped_ii(4), helped_iii(0), local()}}; }
  // Fig. 3 right: I -> III -> II (r2), and IV -> II (r3).
  TeamSolution fig3_right() const { return {{local(), helped_ii(3), helped_ii(4), helped_iii(0), local()}}; }

  static bool has(const Evaluation& ev, const std::string& kind, RobotIdx robot) {
    return std::any_of(ev.violations.begin(), ev.violations.end(), [&](const Violation& v) { return v.kind == kind && v.robot == robot; });
  }

  Problem problem_;
  const Scenario& s_;
};

// Hand computation, default levels, w = 0.5, C_max = 3, lambda = 0.05:
// U(PS1) = 0, U(PS2) = 0.5, U(PS3..5) = 0.35 - 1/3, U(CS1) = 0.45 - 1/6, U(MS1) = 0.45.
constexpr double kU345 = 0.35 - 1.0 / 3.0;
constexpr double kUcs = 0.45 - 1.0 / 6.0;
constexpr double kLocal = 0.0 + 0.5 + 0.45;                       // PS1 PS2 MS1
constexpr double kHelpedII = 0.5 + 0.45 + 2 * kU345 + kUcs;       // own PS2 MS1 + provider's PS3 PS5 CS1
constexpr double kHelpedIII = 0.5 + kU345 + kU345 + 0.45 + kUcs;  // own PS2 PS3 PS4 MS1 + CS1

TEST_F(ValidatorTest, Fig3LeftQualityByHand) {
  const Evaluation ev = evaluate(problem_, fig3_left());
  ASSERT_TRUE(ev.valid) << ev.violations.front().message;
  EXPECT_TRUE(ev.success);
  EXPECT_EQ(ev.solved, 5);
  // Coalitions {r5, r2, r3} (size 3) and {r1, r4} (size 2).
  const double q1 = kLocal - 0.05, q5 = kLocal - 0.10, q2 = kHelpedII - 0.10, q4 = kHelpedIII - 0.05;
  EXPECT_NEAR(ev.robot_quality[0], q1, 1e-12);
  EXPECT_NEAR(ev.robot_quality[1], q2, 1e-12);
  EXPECT_NEAR(ev.robot_quality[2], q2, 1e-12);
  EXPECT_NEAR(ev.robot_quality[3], q4, 1e-12);
  EXPECT_NEAR(ev.robot_quality[4], q5, 1e-12);
  EXPECT_NEAR(ev.quality, (q1 + 2 * q2 + q4 + q5) / 5, 1e-12);
  EXPECT_NEAR(ev.quality, 1.06, 1e-12);
  EXPECT_EQ(ev.coalition_size.size(), 2u);
  EXPECT_EQ(ev.coalition[1], ev.coalition[4]);
  EXPECT_EQ(ev.coalition[0], ev.coalition[3]);
  EXPECT_NE(ev.coalition[0], ev.coalition[4]);
}

TEST_F(ValidatorTest, Fig3RightQualityByHand) {
  const Evaluation ev = evaluate(problem_, fig3_right());
  ASSERT_TRUE(ev.valid) << ev.violations.front().message;
  // Coalitions {r1, r4, r2} (a chain, size 3) and {r5, r3} (size 2).
  const double q1 = kLocal - 0.10, q4 = kHelpedIII - 0.10, q2 = kHelpedII - 0.10;
  const double q5 = kLocal - 0.05, q3 = kHelpedII - 0.05;
  EXPECT_NEAR(ev.quality, (q1 + q2 + q3 + q4 + q5) / 5, 1e-12);
  EXPECT_NEAR(ev.robot_quality[1], q2, 1e-12);  // r4 provides PS3 PS5 CS1 to r2, as IV would
  EXPECT_EQ(ev.coalition[0], ev.coalition[1]);
  EXPECT_EQ(ev.coalition[0], ev.coalition[3]);
}

TEST_F(ValidatorTest, AllFailedIsValidButUnsuccessful) {
  const Evaluation ev = evaluate(problem_, TeamSolution::all_failed(5));
  EXPECT_TRUE(ev.valid);
  EXPECT_FALSE(ev.success);
  EXPECT_EQ(ev.solved, 0);
  EXPECT_DOUBLE_EQ(ev.quality, 0.0);
}

TEST_F(ValidatorTest, ComparisonPrefersMoreSolvedThenQuality) {
  TeamSolution partial = fig3_left();
  partial.robots[1].reset();
  const Evaluation full = evaluate(problem_, fig3_left()), part = evaluate(problem_, partial);
  ASSERT_TRUE(part.valid);
  EXPECT_EQ(part.solved, 4);
  EXPECT_TRUE(better(full, part));
  EXPECT_FALSE(better(part, full));
  EXPECT_EQ(compare(full, evaluate(problem_, fig3_right())), 0);  // both 1.06
  TeamSolution bad = fig3_left();
  bad.robots[1]->receive[0].from = 0;
  EXPECT_TRUE(better(part, evaluate(problem_, bad)));  // invalid ranks last
}

TEST_F(ValidatorTest, MissingInput) {
  TeamSolution t = fig3_left();
  t.robots[3]->receive.clear();  // PS4 without F2
  const Evaluation ev = evaluate(problem_, t);
  EXPECT_FALSE(ev.valid);
  EXPECT_TRUE(has(ev, violation::kMissingInput, 3));
}

TEST_F(ValidatorTest, SchemaNotOnRobot) {
  TeamSolution t = fig3_left();
  t.robots[1] = local();  // a type II has no PS1
  EXPECT_TRUE(has(evaluate(problem_, t), violation::kSchemaNotOnRobot, 1));
}

TEST_F(ValidatorTest, SensorMissing) {
  auto b = testing::transport_builder();
  b.type("IIIb", {"comm"}, {"PS2", "PS3", "PS4", "CS1", "MS1"}).robot("r1", "I").robot("r2", "IIIb");
  const Problem p(b.build());
  const Scenario& s = p.scenario();
  TeamSolution t{{Assignment{{s.find_schema("PS1"), s.find_schema("PS2"), s.find_schema("MS1")}, {}},
                  Assignment{{s.find_schema("PS2"), s.find_schema("PS3"), s.find_schema("PS4"), s.find_schema("MS1")},
                             {{ReceivedItem{s.find_information("F2"), s.find_information("F1"), s.find_schema("CS1")}, 0}}}}};
  const Evaluation ev = evaluate(p, t);
  EXPECT_TRUE(has(ev, violation::kSensorMissing, 1));
  EXPECT_EQ(ev.violations.size(), 2u);  // PS3 and PS4 both need the camera
}

TEST_F(ValidatorTest, TaskNotCovered) {
  TeamSolution t = fig3_left();
  t.robots[0]->activate = {sc("PS1"), sc("PS2")};
  EXPECT_TRUE(has(evaluate(problem_, t), violation::kTaskNotCovered, 0));
}

TEST_F(ValidatorTest, BadTransfer) {
  TeamSolution t = fig3_left();
  t.robots[1]->receive[0].item = item("F1", "F3");  // CS1 has no F3 -> F1 transfer
  EXPECT_TRUE(has(evaluate(problem_, t), violation::kBadTransfer, 1));
}

TEST_F(ValidatorTest, CsUnavailable) {
  auto b = testing::transport_builder();
  b.type("mute", {}, {"PS2", "MS1"}).robot("r1", "IV").robot("r2", "mute");
  const Problem p(b.build());
  const Scenario& s = p.scenario();
  TeamSolution t{{Assignment{{s.find_schema("PS1"), s.find_schema("PS2"), s.find_schema("MS1")}, {}},
                  Assignment{{s.find_schema("PS2"), s.find_schema("MS1")},
                             {{ReceivedItem{s.find_information("F1"), s.find_information("F2"), s.find_schema("CS1")}, 0}}}}};
  EXPECT_TRUE(has(evaluate(p, t), violation::kCsUnavailable, 1));
  EXPECT_TRUE(p.potential(1).empty());
}

TEST_F(ValidatorTest, NotMinimal) {
  TeamSolution t = fig3_left();
  t.robots[4]->activate.push_back(sc("PS3"));  // an unneeded activation
  EXPECT_TRUE(has(evaluate(problem_, t), violation::kNotMinimal, 4));
  t = fig3_left();
  t.robots[1]->activate.push_back(sc("MS1"));  // listed twice: not the potential solution either
  EXPECT_TRUE(has(evaluate(problem_, t), violation::kNotMinimal, 1));
}

TEST_F(ValidatorTest, SelfSufficientReceives) {
  TeamSolution t = fig3_left();
  t.robots[0] = Assignment{{sc("PS2"), sc("MS1")}, {{item("F1", "F2"), 3}}};
  t.robots[3].reset();
  EXPECT_TRUE(has(evaluate(problem_, t), violation::kSelfSufficientReceives, 0));
}

TEST_F(ValidatorTest, UnknownProvider) {
  TeamSolution t = fig3_left();
  t.robots[1]->receive[0].from = 99;
  EXPECT_TRUE(has(evaluate(problem_, t), violation::kUnknownProvider, 1));
  t.robots[1]->receive[0].from = kNoRobot;
  EXPECT_TRUE(has(evaluate(problem_, t), violation::kUnknownProvider, 1));
}

TEST_F(ValidatorTest, SelfProvider) {
  TeamSolution t = fig3_left();
  t.robots[1]->receive[0].from = 1;
  EXPECT_TRUE(has(evaluate(problem_, t), violation::kSelfProvider, 1));
}

TEST_F(ValidatorTest, ProviderCannotProduce) {
  TeamSolution t = fig3_left();
  t.robots[1]->receive[0].from = 0;  // a type I cannot compute F2 about another robot
  const Evaluation ev = evaluate(problem_, t);
  EXPECT_TRUE(has(ev, violation::kProviderCannotProduce, 1));
  EXPECT_EQ(ev.violations.size(), 1u);
  // A failed type III cannot provide F1 either: it has no F1 of its own to build F2 from.
  t = fig3_right();
  t.robots[3].reset();
  EXPECT_TRUE(has(evaluate(problem_, t), violation::kProviderCannotProduce, 1));
}

TEST_F(ValidatorTest, KExceeded) {
  const Problem p1(testing::transport_simple(1));
  const Evaluation ev = evaluate(p1, fig3_left());
  EXPECT_TRUE(has(ev, violation::kKExceeded, 4));  // r5 helps r2 and r3
  EXPECT_EQ(ev.violations.size(), 1u);
  // Two items from one provider to one receiver count once.
  EXPECT_TRUE(evaluate(p1, fig3_right()).valid);
}

TEST_F(ValidatorTest, Cycle) {
  TeamSolution t = fig3_left();
  // r2 (II) takes F1 from r4 (III), and r4 takes F2 from r2: each depends on the other.
  t.robots[1] = helped_ii(3);
  t.robots[3] = helped_iii(1);
  const Evaluation ev = evaluate(problem_, t);
  EXPECT_FALSE(ev.valid);
  EXPECT_TRUE(std::any_of(ev.violations.begin(), ev.violations.end(), [](const Violation& v) { return v.kind == violation::kCycle; }));
}

TEST_F(ValidatorTest, CoalitionTooLarge) {
  auto sc2 = testing::transport_simple();
  sc2.parameters.max_coalition_size = 2;
  const Problem p(sc2);
  const Evaluation ev = evaluate(p, fig3_left());
  EXPECT_TRUE(has(ev, violation::kCoalitionTooLarge, 1));  // {r2, r3, r5}, reported once
  EXPECT_EQ(ev.violations.size(), 1u);
}

TEST_F(ValidatorTest, WrongSize) { EXPECT_TRUE(has(evaluate(problem_, TeamSolution::all_failed(4)), violation::kWrongSize, kNoRobot)); }

TEST_F(ValidatorTest, PenaltyFloorsRobotQualityAtZero) {
  auto sc2 = testing::transport_simple();
  sc2.parameters.coalition_penalty = 1.0;
  const Problem p(sc2);
  const Evaluation ev = evaluate(p, fig3_left());
  ASSERT_TRUE(ev.valid);
  EXPECT_DOUBLE_EQ(ev.robot_quality[4], 0.0);  // 0.95 - 2 < 0
  EXPECT_NEAR(ev.robot_quality[3], kHelpedIII - 1.0, 1e-12);
}

}  // namespace
}  // namespace asymtre::core

#include "asymtre/core/problem.hpp"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>

#include "asymtre/core/builder.hpp"
#include "tests/core/fixtures.hpp"
#include "tests/core/large_scenarios.hpp"

namespace asymtre::core {
namespace {

// A potential solution written as "PS1 PS2 MS1 | F1<F2:CS1" (received: info<sent:via).
std::string show(const Problem& p, const PotentialSolution& sol) {
  const Scenario& s = p.scenario();
  std::set<std::string> names;
  for (SchemaId c : sol.activate) names.insert(s.schemas[static_cast<std::size_t>(c)].name);
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : " ") + n;
  out += " |";
  for (int i : sol.receive) {
    const ReceivedItem& it = p.items()[static_cast<std::size_t>(i)];
    out += " " + s.information[static_cast<std::size_t>(it.info)].name + "<" + s.information[static_cast<std::size_t>(it.sent)].name + ":" +
           s.schemas[static_cast<std::size_t>(it.via)].name;
  }
  return out;
}

std::set<std::string> shown(const Problem& p, RobotIdx r) {
  std::set<std::string> out;
  for (const auto& sol : p.potential(r)) out.insert(show(p, sol));
  return out;
}

TEST(PotentialSolutions, Fig1ExampleWithBothSensors) {
  const Problem p(testing::fig1(true));
  // The paper's two examples, {PS1,PS2,PS3,MS1} and {PS2,CS1,CS2,MS1}, plus the two mixed ones.
  EXPECT_EQ(shown(p, 0), (std::set<std::string>{
                             "MS1 PS1 PS2 PS3 |",
                             "MS1 PS2 | F2<F2:CS2 F3<F3:CS1",
                             "MS1 PS1 PS2 | F2<F2:CS2",
                             "MS1 PS2 PS3 | F3<F3:CS1",
                         }));
  EXPECT_TRUE(p.self_sufficient(0));
}

TEST(PotentialSolutions, Fig1WithoutEs1NeedsF3FromOthers) {
  const Problem p(testing::fig1(false));
  EXPECT_EQ(shown(p, 0), (std::set<std::string>{
                             "MS1 PS2 | F2<F2:CS2 F3<F3:CS1",
                             "MS1 PS2 PS3 | F3<F3:CS1",
                         }));
  EXPECT_FALSE(p.self_sufficient(0));
}

TEST(PotentialSolutions, TransportRobotTypes) {
  const Problem p(testing::transport_simple());
  // Type I: localizes itself, or receives its position.
  EXPECT_EQ(shown(p, 0), (std::set<std::string>{"MS1 PS1 PS2 |", "MS1 PS2 | F1<F2:CS1"}));
  // Type II: only communication.
  EXPECT_EQ(shown(p, 1), (std::set<std::string>{"MS1 PS2 | F1<F2:CS1"}));
  EXPECT_EQ(shown(p, 2), shown(p, 1));
  // Type III: receives F1, or receives F2 and combines it with its own F3 in PS4.
  EXPECT_EQ(shown(p, 3), (std::set<std::string>{"MS1 PS2 | F1<F2:CS1", "MS1 PS2 PS3 PS4 | F2<F1:CS1"}));
  // Type IV: all three.
  EXPECT_EQ(shown(p, 4), (std::set<std::string>{"MS1 PS1 PS2 |", "MS1 PS2 | F1<F2:CS1", "MS1 PS2 PS3 PS4 | F2<F1:CS1"}));
  EXPECT_TRUE(p.self_sufficient(0));
  EXPECT_FALSE(p.self_sufficient(1));
  EXPECT_FALSE(p.self_sufficient(3));
  EXPECT_TRUE(p.self_sufficient(4));
  EXPECT_EQ(show(p, p.potential(4)[static_cast<std::size_t>(p.best_local(4))]), "MS1 PS1 PS2 |");
}

TEST(PotentialSolutions, MissingTaskSchemaMeansNoSolution) {
  auto b = testing::transport_builder();
  b.type("V", {"laser"}, {"PS1", "PS2"}).robot("r1", "V");
  const Problem p(b.build());
  EXPECT_TRUE(p.potential(0).empty());
  EXPECT_FALSE(p.self_sufficient(0));
}

TEST(Utility, Eq2UnderDefaultLevels) {
  const Problem p(testing::transport_simple());
  const Scenario& s = p.scenario();
  EXPECT_DOUBLE_EQ(p.c_max(), 3.0);
  auto u = [&](const char* schema) { return p.utility(4, s.find_schema(schema)); };
  // max(0, 0.5 P - 0.5 C / 3)
  EXPECT_DOUBLE_EQ(u("PS1"), 0.0);  // 0.45 - 0.5 < 0, floored
  EXPECT_DOUBLE_EQ(u("PS2"), 0.5);
  EXPECT_NEAR(u("PS3"), 0.35 - 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(u("PS4"), 0.35 - 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(u("PS5"), 0.35 - 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(u("CS1"), 0.45 - 1.0 / 6.0, 1e-12);
  EXPECT_DOUBLE_EQ(u("MS1"), 0.45);
  EXPECT_DOUBLE_EQ(p.local_utility(4, p.best_local(4)), 0.95);
}

TEST(Utility, CmaxIsLargestCostOnAnyRobotIncludingOverrides) {
  auto b = testing::transport_builder();
  b.robot("r1", "I").robot("r2", "II").override_schema("r1", "PS1", 6.0, 0.9);
  const Problem p(b.build());
  EXPECT_DOUBLE_EQ(p.c_max(), 6.0);
  // CS1 on r2: 0.45 - 0.5 * 1/6
  EXPECT_NEAR(p.utility(1, p.scenario().find_schema("CS1")), 0.45 - 0.5 / 6.0, 1e-12);
  // PS1 on r1: 0.45 - 0.5 = -0.05 -> 0
  EXPECT_DOUBLE_EQ(p.utility(0, p.scenario().find_schema("PS1")), 0.0);
}

TEST(Utility, ZeroCmaxDropsTheCostTerm) {
  ScenarioBuilder b("free");
  b.info("F1")
      .ps("PS1", {}, {{}}, {"F1"}, 0, 0.8)
      .ms("MS1", {}, {{"F1"}}, {}, 0, 0.6)
      .type("T", {}, {"PS1", "MS1"})
      .robot("r1", "T")
      .task({"MS1"});
  const Problem p(b.build());
  EXPECT_DOUBLE_EQ(p.c_max(), 0.0);
  EXPECT_DOUBLE_EQ(p.utility(0, 0), 0.4);
  EXPECT_DOUBLE_EQ(p.utility(0, 1), 0.3);
}

TEST(Services, DedicatedActivationsFollowRelationalRules) {
  const Problem p(testing::transport_simple());
  const Scenario& s = p.scenario();
  const int f1_from_f2 = p.find_item({s.find_information("F1"), s.find_information("F2"), s.find_schema("CS1")});
  const int f2_from_f1 = p.find_item({s.find_information("F2"), s.find_information("F1"), s.find_schema("CS1")});
  ASSERT_GE(f1_from_f2, 0);
  ASSERT_GE(f2_from_f1, 0);
  auto names = [&](const Service& sv) {
    std::set<std::string> sorted;
    for (SchemaId c : sv.dedicated) sorted.insert(s.schemas[static_cast<std::size_t>(c)].name);
    std::string out;
    for (const auto& n : sorted) out += (out.empty() ? "" : " ") + n;
    return out;
  };
  const double u35 = 0.35 - 1.0 / 3.0, ucs = 0.45 - 1.0 / 6.0;
  // IV (own solution PS1 PS2 MS1) gives F1 to a type II: F2 about the receiver is relational,
  // so PS3 and PS5 run afresh; its own F1 is reused.
  const auto& iv = p.service(4, p.best_local(4), f1_from_f2);
  ASSERT_TRUE(iv);
  EXPECT_EQ(names(*iv), "CS1 PS3 PS5");
  EXPECT_NEAR(iv->utility, 2 * u35 + ucs, 1e-12);
  // I gives F2 to a type III: its own F1 is sent as is, only CS1 is dedicated.
  const auto& i1 = p.service(0, p.best_local(0), f2_from_f1);
  ASSERT_TRUE(i1);
  EXPECT_EQ(names(*i1), "CS1");
  EXPECT_NEAR(i1->utility, ucs, 1e-12);
  // I cannot give F1 to anyone: it has no camera for F2 about the receiver.
  EXPECT_FALSE(p.service(0, p.best_local(0), f1_from_f2));
  // A III helped to its F1 (PS4) can pass F1 on (Fig. 3 right); a failed III cannot.
  int helped = -1;
  for (std::size_t k = 0; k < p.potential(3).size(); ++k)
    if (p.potential(3)[k].activate.size() == 4) helped = static_cast<int>(k);
  ASSERT_GE(helped, 0);
  ASSERT_TRUE(p.service(3, helped, f1_from_f2));
  EXPECT_EQ(names(*p.service(3, helped, f1_from_f2)), "CS1 PS3 PS5");
  EXPECT_FALSE(p.service(3, -1, f1_from_f2));
  EXPECT_FALSE(p.service(3, -1, f2_from_f1));
  // A failed type I still derives F1 locally and can send it.
  ASSERT_TRUE(p.service(0, -1, f2_from_f1));
  EXPECT_EQ(names(*p.service(0, -1, f2_from_f1)), "CS1 PS1");
  // A helped type II has its own F1 (received) and can pass it on as F2; it can never make
  // F2 about another robot, and a failed type II has nothing to give.
  EXPECT_FALSE(p.service(1, 0, f1_from_f2));
  ASSERT_TRUE(p.service(1, 0, f2_from_f1));
  EXPECT_EQ(names(*p.service(1, 0, f2_from_f1)), "CS1");
  EXPECT_FALSE(p.service(1, -1, f2_from_f1));
}

TEST(Classes, InterchangeableRobotsShareAClass) {
  auto b = testing::transport_builder();
  b.robot("a", "II").robot("b", "II").robot("c", "II").robot("d", "IV").override_schema("c", "CS1", 1.5, 0.9);
  const Problem p(b.build());
  EXPECT_EQ(p.robot_class(0), p.robot_class(1));
  EXPECT_NE(p.robot_class(0), p.robot_class(2));
  EXPECT_NE(p.robot_class(0), p.robot_class(3));
  EXPECT_EQ(p.class_count(), 3);
  EXPECT_EQ(p.class_representative(p.robot_class(1)), 0);  // lowest index of the class
  EXPECT_EQ(p.class_size(p.robot_class(0)), 2);
  EXPECT_EQ(p.class_size(p.robot_class(2)), 1);
  EXPECT_EQ(p.class_representative(p.robot_class(3)), 3);
}

}  // namespace
}  // namespace asymtre::core

namespace asymtre::core {
namespace {

// The depth-34 chain: one potential solution, found by memoised derivation (without it the
// recursion is Fibonacci: 12 s at depth 34).
TEST(PotentialSolutions, SharedSubDerivationsAreComputedOnce) {
  const Problem p(testing::schema_chain(34));
  ASSERT_EQ(p.potential(0).size(), 1u);
  EXPECT_EQ(p.potential(0)[0].activate.size(), 34u + 2u + 1u);
  EXPECT_TRUE(p.self_sufficient(0));
}

// Three producers for each of ten needed types: 3^10 = 59 049 derivations. The enumeration
// stops at its documented limit with an error naming the robot type and its schema count.
TEST(PotentialSolutions, CombinatorialTypesStopAtTheLimitWithANamedError) {
  ScenarioBuilder b("wide");
  std::vector<std::string> needed, schemas;
  for (int i = 0; i < 10; ++i) {
    const std::string x = "Y" + std::to_string(i);
    b.info(x);
    needed.push_back(x);
    for (int k = 0; k < 3; ++k) {
      const std::string name = "P" + std::to_string(i) + "_" + std::to_string(k);
      b.ps(name, {}, {{}}, {x}, 1 + k, 0.9);
      schemas.push_back(name);
    }
  }
  b.info("done");
  b.ms("M", {}, {needed}, {"done"}, 0, 0.9);
  schemas.push_back("M");
  b.type("Wide", {}, schemas).robot("w1", "Wide").task({"M"});
  try {
    const Problem p(b.build());
    FAIL() << "expected the enumeration limit";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "robot_types.Wide (robot w1): its 31 schemas give more than 4096 candidate derivations of the task "
              "(the enumeration limit, paper/MODEL.md)");
  }
}

}  // namespace
}  // namespace asymtre::core

#include "asymtre/core/generator.hpp"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "tests/core/scenario_equal.hpp"

namespace asymtre::core {
namespace {

const Scenario& base() {
  static const Scenario s = parse_scenario(transport_simple_json());
  return s;
}

TEST(Generator, ReplicateSizesIdsTypesAndDistinctPoints) {
  const Scenario s = replicate_team(base(), 4);
  ASSERT_EQ(s.team.size(), 20u);
  std::set<std::string> ids;
  std::set<std::pair<double, double>> starts, goals;
  for (std::size_t i = 0; i < s.team.size(); ++i) {
    EXPECT_EQ(s.team[i].id, "r" + std::to_string(i + 1));
    ids.insert(s.team[i].id);
    EXPECT_EQ(s.team[i].type, base().team[i % 5].type);
    starts.insert(*s.team[i].start);
    goals.insert(*s.team[i].goal);
  }
  EXPECT_EQ(ids.size(), 20u);
  EXPECT_EQ(starts.size(), 20u);
  EXPECT_EQ(goals.size(), 20u);
  EXPECT_EQ(s.schemas, base().schemas);
  EXPECT_EQ(s.parameters, base().parameters);
  EXPECT_EQ(replicate_team(base(), 1).team, base().team);
  EXPECT_TRUE(test_support::same_scenario(scenario_from_json(to_json(s)), s));
  EXPECT_THROW(replicate_team(base(), 0), std::invalid_argument);
}

TEST(Generator, RandomTeamSizesAndUniqueIds) {
  RandomTeamOptions o;
  o.n = 37;
  o.seed = 11;
  const Scenario s = random_team(base(), o);
  ASSERT_EQ(s.team.size(), 37u);
  std::set<std::string> ids;
  for (const Robot& r : s.team) {
    ids.insert(r.id);
    ASSERT_TRUE(r.start && r.goal);
    EXPECT_GE(r.start->first, 0.0);
    EXPECT_LT(r.start->first, 10.0);
    EXPECT_TRUE(r.overrides.empty());  // no jitter requested
  }
  EXPECT_EQ(ids.size(), 37u);
  EXPECT_EQ(s.find_robot("r37"), 36);
}

TEST(Generator, SameSeedSameScenarioDifferentSeedsDiffer) {
  RandomTeamOptions o;
  o.n = 20;
  o.seed = 5;
  o.cost_jitter = 0.1;
  o.probability_jitter = 0.1;
  EXPECT_TRUE(test_support::same_scenario(random_team(base(), o), random_team(base(), o)));
  RandomTeamOptions p = o;
  p.seed = 6;
  EXPECT_NE(random_team(base(), o).team, random_team(base(), p).team);
  // Per-robot streams: a smaller team is a prefix of a larger one.
  RandomTeamOptions q = o;
  q.n = 7;
  const Scenario small = random_team(base(), q), large = random_team(base(), o);
  for (std::size_t i = 0; i < small.team.size(); ++i) EXPECT_EQ(small.team[i], large.team[i]);
}

TEST(Generator, TypeWeights) {
  RandomTeamOptions o;
  o.n = 200;
  o.seed = 1;
  o.type_weights = {{"II", 1.0}, {"IV", 3.0}, {"I", 0.0}};
  const Scenario s = random_team(base(), o);
  int twos = 0, fours = 0;
  for (const Robot& r : s.team) {
    const std::string& t = s.robot_types[static_cast<std::size_t>(r.type)].name;
    ASSERT_TRUE(t == "II" || t == "IV") << t;
    (t == "II" ? twos : fours)++;
  }
  EXPECT_GT(fours, twos);
  // Default: every type appears in a large enough team.
  o.type_weights.clear();
  std::set<TypeId> seen;
  for (const Robot& r : random_team(base(), o).team) seen.insert(r.type);
  EXPECT_EQ(seen.size(), base().robot_types.size());
}

TEST(Generator, JitterBoundsRespected) {
  RandomTeamOptions o;
  o.n = 50;
  o.seed = 99;
  o.cost_jitter = 0.2;
  o.probability_jitter = 0.3;
  const Scenario s = random_team(base(), o);
  bool some_changed = false;
  for (RobotIdx r = 0; r < static_cast<RobotIdx>(s.team.size()); ++r) {
    const RobotType& t = s.robot_types[static_cast<std::size_t>(s.team[static_cast<std::size_t>(r)].type)];
    EXPECT_EQ(s.team[static_cast<std::size_t>(r)].overrides.size(), t.schemas.size());
    for (SchemaId sid : t.schemas) {
      const Schema& sc = s.schemas[static_cast<std::size_t>(sid)];
      const double c = s.cost(r, sid), p = s.probability(r, sid);
      EXPECT_GE(c, 0.0);
      EXPECT_GE(c, sc.cost.value * 0.8 - 1e-12);
      EXPECT_LE(c, sc.cost.value * 1.2 + 1e-12);
      EXPECT_GE(p, 0.0);
      EXPECT_LE(p, 1.0);
      EXPECT_GE(p, sc.probability.value * 0.7 - 1e-12);
      EXPECT_LE(p, std::min(1.0, sc.probability.value * 1.3) + 1e-12);
      some_changed = some_changed || c != sc.cost.value;
    }
  }
  EXPECT_TRUE(some_changed);
  EXPECT_TRUE(test_support::same_scenario(scenario_from_json(to_json(s)), s));
  EXPECT_TRUE(test_support::same_scenario(parse_scenario(to_json(s).dump()), s));
}

TEST(Generator, OptionsValidated) {
  auto throws = [](RandomTeamOptions o) {
    try {
      random_team(base(), o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  RandomTeamOptions o;
  o.n = 0;
  EXPECT_EQ(throws(o), "random_team: n must be >= 1, got 0");
  o = {};
  o.type_weights = {{"V", 1.0}};
  EXPECT_EQ(throws(o), "random_team: type_weights: unknown robot type \"V\"");
  o = {};
  o.type_weights = {{"I", -1.0}};
  EXPECT_NE(throws(o), "");
  o = {};
  o.type_weights = {{"I", 0.0}};
  EXPECT_EQ(throws(o), "random_team: type_weights: at least one weight must be > 0");
  o = {};
  o.cost_jitter = 1.5;
  EXPECT_EQ(throws(o), "random_team: cost_jitter must be in [0, 1], got 1.500000");
  o = {};
  o.probability_jitter = -0.1;
  EXPECT_NE(throws(o), "");
  o = {};
  o.world_size = 0.0;
  EXPECT_NE(throws(o), "");
}

}  // namespace
}  // namespace asymtre::core

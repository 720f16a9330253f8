#include "asymtre/distributed/robot_knowledge.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/scenario_io.hpp"

namespace asymtre::distributed {
namespace {

// The transport team with a world and a fault schedule that kills r2.
core::Problem team_with_world_and_faults() {
  nlohmann::json j =
      core::parse_json_text(core::read_text_file(std::string(ASYMTRE_SOURCE_DIR) + "/experiments/scenarios/transport_simple.json"));
  j["faults"] = {{"deaths", {{{"robot", "r2"}, {"at", 1.0}}}}};
  return core::Problem(core::scenario_from_json(j));
}

// A robot is programmed with its own robot, the library, the task and the parameters: not the
// trial's future deaths, nor the world the team moves in (DESIGN §4a).
TEST(RobotKnowledge, HoldsItsRobotTheLibraryAndTheParametersOnly) {
  const core::Problem p = team_with_world_and_faults();
  ASSERT_TRUE(p.scenario().world);
  ASSERT_TRUE(p.scenario().faults);
  for (core::RobotIdx r = 0; r < p.size(); ++r) {
    const RobotKnowledge k = knowledge_of(p, r);
    EXPECT_EQ(k.validate(), "");
    EXPECT_FALSE(k.library.faults) << r;
    EXPECT_FALSE(k.library.world) << r;
    ASSERT_EQ(k.library.team.size(), 1u);
    EXPECT_EQ(k.robot(), p.scenario().team[static_cast<std::size_t>(r)]);
    EXPECT_EQ(k.library.schemas, p.scenario().schemas);
    EXPECT_EQ(k.library.robot_types, p.scenario().robot_types);
    EXPECT_EQ(k.library.task, p.scenario().task);
    EXPECT_EQ(k.library.parameters, p.scenario().parameters);
    EXPECT_EQ(k.self, r);
    EXPECT_EQ(k.team_size, p.size());
  }
}

TEST(RobotKnowledge, KnowledgeHoldingTheFaultsOrTheWorldIsRefused) {
  const core::Problem p = team_with_world_and_faults();
  RobotKnowledge k = knowledge_of(p, 0);
  k.library.faults = p.scenario().faults;
  EXPECT_EQ(k.validate(), "library: must hold neither the trial's faults nor the world");
  k.library.faults.reset();
  k.library.world = p.scenario().world;
  EXPECT_EQ(k.validate(), "library: must hold neither the trial's faults nor the world");
}

}  // namespace
}  // namespace asymtre::distributed

#include "asymtre/compare/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/scenario_io.hpp"

namespace asymtre::compare {
namespace {

using nlohmann::json;

core::Scenario simple() { return core::parse_scenario(core::transport_simple_json()); }

// The transport team in a 10 x 10 map with the given obstacles; its start and goal points are
// drawn from the seed unless `keep_poses`.
core::Scenario with_map(const json& obstacles, bool keep_poses = false) {
  core::Scenario s = simple();
  if (!keep_poses)
    for (core::Robot& r : s.team) r.start = r.goal = std::nullopt;
  s.world = core::world_section(json{{"map", {{"bounds", {{0, 0}, {10, 10}}}, {"obstacles", obstacles}}}}, s);
  return s;
}

TEST(World, DefaultMapWhenTheScenarioHasNoWorld) {
  const World w = read_world(simple(), 1);
  EXPECT_EQ(w.map, "default");
  EXPECT_EQ(w.obstacles.size(), 8u);
  EXPECT_EQ(w.lo, Vec2(0, 0));
  EXPECT_EQ(w.hi, Vec2(20, 20));
  // The transport team's given points are kept.
  EXPECT_EQ(w.start[0], Vec2(1, 1));
  EXPECT_EQ(w.goal[3], Vec2(5, 9));
  EXPECT_FALSE(w.generated_start[0]);
}

TEST(World, ScenarioReadsTheWorldSectionAndWritesItBack) {
  std::string text = core::transport_simple_json();
  text.insert(text.rfind('}'), R"(, "world": {"map": "default", "speed": 0.7})");
  const core::Scenario s = core::parse_scenario(text);
  ASSERT_TRUE(s.world);
  EXPECT_EQ(s.world->speed, 0.7);
  EXPECT_EQ(s.world->obstacles.size(), 8u);  // the default map
  EXPECT_EQ(core::scenario_from_json(core::to_json(s)).world, s.world);
  EXPECT_EQ(read_world(s, 1).speed, 0.7);
  // An inline map written back reads as the same world.
  const core::Scenario inline_map =
      with_map(json::array({json{{"rectangle", {{4, 0}, {6, 8}}}}, json{{"polygon", {{1, 1}, {3, 1}, {2, 2}}}}}));
  EXPECT_EQ(core::scenario_from_json(core::to_json(inline_map)).world, inline_map.world);
  EXPECT_FALSE(core::scenario_from_json(core::to_json(inline_map)).world == s.world);
}

// A scenario built in code is checked when its world is read: its given poses too.
TEST(World, GivenPosesOfAScenarioBuiltInCodeAreChecked) {
  core::Scenario s = with_map(json::array({json{{"rectangle", {{4, 4}, {6, 6}}}}}));
  s.team[1].goal = std::pair{5.0, 5.0};
  try {
    (void)read_world(s, 1);
    FAIL() << "accepted";
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "team[1].goal: point (5, 5) is inside the obstacle world.map.obstacles[0]");
  }
}

TEST(World, GeometryClearanceAndLineOfSight) {
  const World w = read_world(with_map(json::array({json{{"rectangle", {{4, 0}, {6, 8}}}}})), 1);
  EXPECT_DOUBLE_EQ(w.clearance({1, 1}), 1.0);  // the map edge
  EXPECT_DOUBLE_EQ(w.clearance({3, 4}), 1.0);  // the wall's face
  EXPECT_DOUBLE_EQ(w.clearance({5, 9}), 1.0);  // above the wall: its top and the map edge
  EXPECT_DOUBLE_EQ(w.clearance({5, 4}), 0.0);  // inside
  EXPECT_EQ(w.obstacle_at({5, 4}), 0);
  EXPECT_EQ(w.obstacle_at({3, 4}), -1);
  EXPECT_FALSE(w.line_of_sight({3, 4}, {7, 4}));  // through the wall
  EXPECT_EQ(w.blocking_obstacle({3, 4}, {7, 4}), 0);
  EXPECT_TRUE(w.line_of_sight({3, 9}, {7, 9}));       // over it
  EXPECT_FALSE(w.line_of_sight({3, 8.5}, {7, 7.5}));  // dips below the wall's top (8) at x = 5
  EXPECT_TRUE(w.line_of_sight({3, 8.5}, {7, 8.5}));
  EXPECT_TRUE(w.free({3, 4}));
  EXPECT_FALSE(w.free({3.8, 4}));  // 0.2 m from the wall < radius 0.25
}

TEST(World, GridConnectivity) {
  // A wall across the whole map cuts it in two; a gap joins the halves.
  const World split = read_world(with_map(json::array({json{{"rectangle", {{4.5, -1}, {5.5, 11}}}}})), 1);
  const FreeSpaceGrid g(split);
  EXPECT_TRUE(g.connected({1, 1}, {1, 9}));
  EXPECT_FALSE(g.connected({1, 1}, {9, 1}));
  const World gap =
      read_world(with_map(json::array({json{{"rectangle", {{4.5, -1}, {5.5, 4}}}}, json{{"rectangle", {{4.5, 5}, {5.5, 11}}}}})), 1);
  EXPECT_TRUE(FreeSpaceGrid(gap).connected({1, 1}, {9, 1}));
  // The 1 m gap holds a robot (0.5 m) but not a convoy route (clearance 0.5 m each side).
  EXPECT_FALSE(FreeSpaceGrid(gap, gap.convoy_clearance()).connected({1, 1}, {9, 1}));
}

TEST(World, MissingPosesAreDrawnFreeReachableAndFromTheSeed) {
  core::Scenario s = simple();
  for (core::Robot& r : s.team) r.start = r.goal = std::nullopt;
  s.team[0].start = std::pair{1.0, 1.0};  // a given start is kept
  const World a = read_world(s, 7), b = read_world(s, 7), c = read_world(s, 8);
  const FreeSpaceGrid grid(a);
  for (std::size_t r = 0; r < s.team.size(); ++r) {
    EXPECT_TRUE(a.free(a.start[r]));
    EXPECT_TRUE(a.free(a.goal[r]));
    EXPECT_TRUE(grid.connected(a.start[r], a.goal[r]));
    EXPECT_EQ(a.start[r], b.start[r]);
    EXPECT_EQ(a.goal[r], b.goal[r]);
    EXPECT_TRUE(a.generated_goal[r]);
  }
  EXPECT_EQ(a.start[0], Vec2(1, 1));
  EXPECT_FALSE(a.generated_start[0]);
  EXPECT_NE(a.goal[0], c.goal[0]);
  EXPECT_NE(a.start[1], c.start[1]);
}

// Every rejected world section, with its message: tests/core/malformed (world_*.json).

TEST(World, PerRobotCameraRanges) {
  core::Scenario s = with_map(json::array());
  s.world = core::world_section(
      {{"map", {{"bounds", {{0, 0}, {10, 10}}}, {"obstacles", json::array()}}}, {"camera_range", 2.5}, {"camera_ranges", {{"r4", 1.5}}}},
      s);
  const World w = read_world(s, 1);
  EXPECT_EQ(w.camera_ranges, (std::vector<double>{2.5, 2.5, 2.5, 1.5, 2.5}));
}

}  // namespace
}  // namespace asymtre::compare

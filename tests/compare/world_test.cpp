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
  s.world = json{{"map", {{"bounds", {{0, 0}, {10, 10}}}, {"obstacles", obstacles}}}};
  return s;
}

std::string error_of(const core::Scenario& s) {
  try {
    (void)read_world(s, 1);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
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

TEST(World, ScenarioKeepsTheWorldSectionAndWritesItBack) {
  std::string text = core::transport_simple_json();
  text.insert(text.rfind('}'), R"(, "world": {"map": "default", "speed": 0.7})");
  const core::Scenario s = core::parse_scenario(text);
  ASSERT_TRUE(s.world.has_value());
  EXPECT_EQ((*s.world)["speed"], 0.7);
  EXPECT_EQ(core::scenario_from_json(core::to_json(s)).world, s.world);
  EXPECT_EQ(read_world(s, 1).speed, 0.7);
  // Core only checks that it is an object; unknown keys elsewhere are still rejected.
  std::string bad = core::transport_simple_json();
  bad.insert(bad.rfind('}'), R"(, "world": 3)");
  EXPECT_THROW(core::parse_scenario(bad), core::InputError);
  try {
    core::parse_scenario(bad);
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "world: expected an object, got number");
  }
}

TEST(World, GeometryClearanceAndLineOfSight) {
  const World w = read_world(with_map(json::array({json{{"rectangle", {{4, 0}, {6, 8}}}}})), 1);
  EXPECT_DOUBLE_EQ(w.clearance({1, 1}), 1.0);        // the map edge
  EXPECT_DOUBLE_EQ(w.clearance({3, 4}), 1.0);        // the wall's face
  EXPECT_DOUBLE_EQ(w.clearance({5, 9}), 1.0);        // above the wall: its top and the map edge
  EXPECT_DOUBLE_EQ(w.clearance({5, 4}), 0.0);        // inside
  EXPECT_EQ(w.obstacle_at({5, 4}), 0);
  EXPECT_EQ(w.obstacle_at({3, 4}), -1);
  EXPECT_FALSE(w.line_of_sight({3, 4}, {7, 4}));     // through the wall
  EXPECT_EQ(w.blocking_obstacle({3, 4}, {7, 4}), 0);
  EXPECT_TRUE(w.line_of_sight({3, 9}, {7, 9}));      // over it
  EXPECT_FALSE(w.line_of_sight({3, 8.5}, {7, 7.5})); // dips below the wall's top (8) at x = 5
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
  const World gap = read_world(with_map(json::array({json{{"rectangle", {{4.5, -1}, {5.5, 4}}}},
                                                      json{{"rectangle", {{4.5, 5}, {5.5, 11}}}}})),
                               1);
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

// Every rejected map, with its message.
TEST(World, MalformedWorldsAreRejectedWithTheirPaths) {
  const json wall = json::array({json{{"rectangle", {{4, 4}, {6, 6}}}}});
  auto with_map = [](const json& obstacles) { return compare::with_map(obstacles, true); };
  struct Case {
    core::Scenario scenario;
    std::string message;
  };
  std::vector<Case> cases;
  auto add = [&](core::Scenario s, std::string m) { cases.push_back({std::move(s), std::move(m)}); };
  {
    core::Scenario s = with_map(wall);
    s.team[1].goal = std::pair{5.0, 5.0};
    add(s, "team[1].goal: point (5, 5) is inside the obstacle world.map.obstacles[0]");
  }
  {
    core::Scenario s = with_map(wall);
    s.team[0].start = std::pair{-1.0, 2.0};
    add(s, "team[0].start: point (-1, 2) is out of the map bounds (0, 0)-(10, 10)");
  }
  {
    core::Scenario s = with_map(wall);
    s.team[0].start = std::pair{3.9, 5.0};
    add(s, "team[0].start: point (3.9, 5) is closer than the robot radius 0.25 m to an obstacle or the map edge (clearance 0.1 m)");
  }
  add(with_map(json::array({json{{"polygon", {{1, 1}, {3, 3}, {3, 1}, {1, 3}}}}})),
      "world.map.obstacles[0].polygon: self-intersecting: edges 0 ((1, 1)-(3, 3)) and 2 ((3, 1)-(1, 3)) cross");
  add(with_map(json::array({json{{"polygon", {{1, 1}, {3, 1}, {2, 1}}}}})),
      "world.map.obstacles[0].polygon: self-intersecting: edges 0 and 1 overlap");
  add(with_map(json::array({json{{"polygon", {{1, 1}, {3, 1}}}}})), "world.map.obstacles[0].polygon: a polygon needs at least 3 points, got 2");
  add(with_map(json::array({json{{"polygon", {{1, 1}, {1, 1}, {3, 1}, {2, 2}}}}})),
      "world.map.obstacles[0].polygon[1]: repeats the point before it (1, 1)");
  add(with_map(json::array({json{{"rectangle", {{1, std::numeric_limits<double>::quiet_NaN()}, {2, 2}}}}})),
      "world.map.obstacles[0].rectangle[0][1]: must be a finite number, got nan");
  add(with_map(json::array({json{{"rectangle", {{3, 3}, {2, 4}}}}})),
      "world.map.obstacles[0].rectangle: corner (3, 3) must be below and left of (2, 4)");
  add(with_map(json::array({json{{"rectangle", {{3, 3}, {4, 4}}}, {"polygon", {{1, 1}, {2, 1}, {1, 2}}}}})),
      "world.map.obstacles[0]: expected exactly one of \"rectangle\" or \"polygon\"");
  add(with_map(json::array({json{{"circle", 1}}})), "world.map.obstacles[0].circle: unknown key");
  {
    core::Scenario s = with_map(wall);
    (*s.world)["map"]["bounds"] = json{{0, 0}, {10}};
    add(s, "world.map.bounds[1]: expected [x, y], got an array of 1");
  }
  {
    core::Scenario s = with_map(wall);
    (*s.world)["map"] = "office";
    add(s, "world.map: unknown map \"office\" (known: \"default\"; or an object {bounds, obstacles})");
  }
  {
    core::Scenario s = with_map(wall);
    (*s.world)["robot_radius"] = 0;
    add(s, "world.robot_radius: must be in (0, 100], got 0");
  }
  {
    core::Scenario s = with_map(wall);
    (*s.world)["speed"] = "fast";
    add(s, "world.speed: expected a number, got string");
  }
  {
    core::Scenario s = with_map(wall);
    (*s.world)["follow_gap"] = 0.4;
    add(s, "world.follow_gap: must be at least the robot diameter 0.5 m, got 0.4");
  }
  {
    core::Scenario s = with_map(wall);
    (*s.world)["camera_ranges"] = json{{"r9", 2}};
    add(s, "world.camera_ranges.r9: unknown robot \"r9\"");
  }
  {
    core::Scenario s = with_map(wall);
    (*s.world)["noise"] = json{{"laser_position", -1}};
    add(s, "world.noise.laser_position: must be in [0, 10], got -1");
  }
  {
    core::Scenario s = with_map(wall);
    (*s.world)["help"] = "parallel";
    add(s, "world.help: expected \"simultaneous\" (a guide leads up to k robots at once) or \"sequential\" (one after another), got \"parallel\"");
  }
  {
    core::Scenario s = with_map(wall);
    (*s.world)["planning_time"] = 1;
    add(s, "world.planning_time: unknown key");
  }
  {
    core::Scenario s = with_map(wall);
    (*s.world)["map"]["obstacles"][0]["rectangle"][0][0] = 2e6;
    add(s, "world.map.obstacles[0].rectangle[0][0]: must be in [-1e6, 1e6], got 2000000.0");
  }
  for (const Case& c : cases) EXPECT_EQ(error_of(c.scenario), c.message);
}

TEST(World, PerRobotCameraRanges) {
  core::Scenario s = with_map(json::array());
  (*s.world)["camera_range"] = 2.5;
  (*s.world)["camera_ranges"] = json{{"r4", 1.5}};
  const World w = read_world(s, 1);
  EXPECT_EQ(w.camera_ranges, (std::vector<double>{2.5, 2.5, 2.5, 1.5, 2.5}));
}

}  // namespace
}  // namespace asymtre::compare

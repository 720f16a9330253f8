#include "asymtre/compare/execution.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <thread>
#include <utility>
#include <variant>

#include "asymtre/compare/method.hpp"
#include "asymtre/compare/trial_runner.hpp"
#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/trace.hpp"

namespace asymtre::compare {
namespace {

using nlohmann::json;

const std::string kTransport = std::string(ASYMTRE_SOURCE_DIR) + "/experiments/scenarios/transport_simple.json";

// A 10 x 10 world with these obstacles for the transport team (poses drawn from seed 1).
World world_of(const json& obstacles, const json& options = json::object()) {
  core::Scenario s = core::parse_scenario(core::transport_simple_json());
  for (core::Robot& r : s.team) r.start = r.goal = std::nullopt;
  json w = options;
  w["map"] = {{"bounds", {{0, 0}, {10, 10}}}, {"obstacles", obstacles}};
  s.world = core::world_section(w, s);
  return read_world(s, 1);
}

// A wall at x = 5 with a 1 m gap at y in (4, 5).
const json kGapWall = json::array({json{{"rectangle", {{4.5, -1}, {5.5, 4}}}}, json{{"rectangle", {{4.5, 5}, {5.5, 11}}}}});

TEST(PlanPath, FindsThePathThroughTheGapOfAKnownMap) {
  const World w = world_of(kGapWall);
  const FreeSpaceGrid grid(w);
  const PlannedPath p = plan_path(w, grid, {1, 1}, {9, 1}, 42);
  ASSERT_EQ(p.status, PlanStatus::kOk);
  EXPECT_EQ(p.points.front(), Vec2(1, 1));
  EXPECT_EQ(p.points.back(), Vec2(9, 1));
  EXPECT_TRUE(path_free(w, p.points));
  // It crosses x = 5 inside the gap, where a robot fits: y in [4.25, 4.75].
  int crossings = 0;
  for (std::size_t i = 1; i < p.points.size(); ++i) {
    const Vec2 a = p.points[i - 1], b = p.points[i];
    if ((a.x() - 5) * (b.x() - 5) > 0) continue;
    const double y = a.y() + (b.y() - a.y()) * (5 - a.x()) / (b.x() - a.x());
    EXPECT_GE(y, 4.25);
    EXPECT_LE(y, 4.75);
    ++crossings;
  }
  EXPECT_EQ(crossings, 1);
  // Shortcut: not longer than going through the gap's end points by a wide margin.
  EXPECT_GT(p.length, 2 * std::hypot(4.0, 3.25));
  EXPECT_LT(p.length, 12.0);
}

TEST(PlanPath, StraightLineWhenNothingIsInTheWay) {
  const World w = world_of(json::array());
  const PlannedPath p = plan_path(w, FreeSpaceGrid(w), {1, 1}, {4, 5}, 1);
  ASSERT_EQ(p.status, PlanStatus::kOk);
  EXPECT_EQ(p.points.size(), 2u);
  EXPECT_DOUBLE_EQ(p.length, 5.0);
}

TEST(PlanPath, NoPathWhenTheFreeSpaceIsSplit) {
  const World w = world_of(json::array({json{{"rectangle", {{4.5, -1}, {5.5, 11}}}}}));
  const PlannedPath p = plan_path(w, FreeSpaceGrid(w), {1, 1}, {9, 1}, 1);
  EXPECT_EQ(p.status, PlanStatus::kNoPath);
  EXPECT_TRUE(p.points.empty());
}

TEST(PlanPath, TimeoutWhenTheLimitCutsTheSearch) {
  World w = world_of(kGapWall);
  w.planning_seconds = 1e-9;
  const PlannedPath p = plan_path(w, FreeSpaceGrid(w), {1, 1}, {9, 1}, 1);
  EXPECT_EQ(p.status, PlanStatus::kTimeout);
}

TEST(PlanPath, SameSeedSamePathWhateverRanBeforeOrBeside) {
  const World w = world_of(kGapWall);
  const FreeSpaceGrid grid(w);
  const PlannedPath first = plan_path(w, grid, {1, 1}, {9, 9}, 5);
  ASSERT_EQ(first.status, PlanStatus::kOk);
  (void)plan_path(w, grid, {1, 9}, {9, 1}, 6);
  (void)plan_path(w, grid, {1, 2}, {9, 3}, 7);
  EXPECT_EQ(plan_path(w, grid, {1, 1}, {9, 9}, 5).points, first.points);
  std::vector<Vec2> a, b;
  std::thread t1([&] { a = plan_path(w, grid, {1, 1}, {9, 9}, 5).points; });
  std::thread t2([&] { b = plan_path(w, grid, {1, 1}, {9, 9}, 5).points; });
  t1.join();
  t2.join();
  EXPECT_EQ(a, first.points);
  EXPECT_EQ(b, first.points);
}

// --- convoy -----------------------------------------------------------------------------------------

// A block filling x >= 5, y <= 5; the path hugs its corner at 0.3 m.
const json kCorner = json::array({json{{"rectangle", {{5, -1}, {11, 5}}}}});
const std::vector<Vec2> kAroundTheCorner{{4.7, 1}, {4.7, 5.3}, {9, 5.3}};

TEST(Convoy, LineOfSightBlockedAtACornerIsFoundAtThePlannersResolution) {
  const World w = world_of(kCorner, {{"follow_gap", 2.0}, {"camera_range", 5.0}});
  ASSERT_TRUE(path_free(w, kAroundTheCorner));
  const ConvoyCheck c = check_convoy(w, kAroundTheCorner, 5.0, true);
  ASSERT_FALSE(c.ok);
  EXPECT_EQ(c.why, "line of sight blocked by world.map.obstacles[0]");
  // With the guide b m past the corner and the robot a = 2 - b m before it, the chord dips into
  // the block when b^2 - 2b + 0.6 < 0: first at b = 1 - sqrt(0.4), robot at s = 4.3 - (1 + sqrt(0.4)).
  const double first = 4.3 - (1 + std::sqrt(0.4));
  const double step = 8.6 / std::ceil(8.6 / 0.05);
  EXPECT_GE(c.at_length, first);
  EXPECT_LT(c.at_length, first + step);
  EXPECT_NEAR(c.at.x(), 4.7, 1e-12);
  EXPECT_NEAR(c.at.y(), 1 + c.at_length, 1e-12);
  EXPECT_EQ(c.samples, static_cast<int>(std::lround(c.at_length / step)) + 1);
  EXPECT_FALSE(w.line_of_sight(c.guide_at, c.at));
  // The sample before it still sees the guide.
  EXPECT_TRUE(w.line_of_sight({4.7, 1 + c.at_length - step}, {4.7 + (2 - (4.3 - (c.at_length - step))), 5.3}));
}

TEST(Convoy, ACloseGuideKeepsSightAroundTheSameCorner) {
  const World w = world_of(kCorner, {{"follow_gap", 0.6}});
  const ConvoyCheck c = check_convoy(w, kAroundTheCorner, 3.0, true);
  EXPECT_TRUE(c.ok);
  EXPECT_EQ(c.samples, static_cast<int>(std::ceil(8.6 / 0.05)) + 1);
  EXPECT_GT(c.mean_error, 0.0);
  EXPECT_GE(c.max_error, c.mean_error);
}

TEST(Convoy, DistanceBeyondTheCameraRange) {
  const World w = world_of(json::array());
  const ConvoyCheck c = check_convoy(w, {{1, 1}, {8, 1}}, 0.5, false);
  ASSERT_FALSE(c.ok);
  EXPECT_EQ(c.samples, 1);
  EXPECT_EQ(c.at, Vec2(1, 1));
  EXPECT_EQ(c.guide_at, Vec2(2, 1));
  EXPECT_EQ(c.why, "distance 1 m > camera range 0.5 m");
}

TEST(Convoy, TheSecondInLineLosesSightAtTheCornerWhereTheFirstKeepsIt) {
  // The same corner at 0.3 m: a chord of length L behind the guide dips into the block when
  // b^2 - L b + 0.3 L < 0 for some b, that is for L > 1.2 m. First in line (1 m): never.
  const World w = world_of(kCorner, {{"follow_gap", 1.0}, {"camera_range", 5.0}});
  const double total = 8.6;
  const ConvoyCheck first = check_follower(w, kAroundTheCorner, 0.0, total, 1.0, 5.0, true);
  EXPECT_TRUE(first.ok) << first.why;
  const ConvoyCheck second = check_follower(w, kAroundTheCorner, 0.0, total, 2.0, 5.0, true);
  ASSERT_FALSE(second.ok);
  EXPECT_EQ(second.why, "line of sight blocked by world.map.obstacles[0]");
  const double step = total / std::ceil(total / 0.05);
  const double at = 4.3 - (1 + std::sqrt(0.4));
  EXPECT_GE(second.at_length, at);
  EXPECT_LT(second.at_length, at + step);
  // Joining 1 m along the guide's path: the same point, 1 m earlier along its own path.
  const ConvoyCheck joined = check_follower(w, kAroundTheCorner, 1.0, total, 2.0, 5.0, true);
  ASSERT_FALSE(joined.ok);
  EXPECT_NEAR(joined.at.y(), second.at.y(), step + 1e-12);
  EXPECT_NEAR(joined.at_length, second.at_length - 1.0, step + 1e-12);
}

// --- SE(2) and the noise model -------------------------------------------------------------------

TEST(PoseError, ComposeAndInverse) {
  const Pose a(1, 2, 0.7), b(-0.5, 3, -1.2);
  const Pose id = compose(a, inverse(a));
  EXPECT_NEAR(id.norm(), 0.0, 1e-12);
  const Pose ab = compose(a, b);
  EXPECT_NEAR(ab.z(), -0.5, 1e-12);
  EXPECT_NEAR(ab.x(), 1 + std::cos(0.7) * -0.5 - std::sin(0.7) * 3, 1e-12);
}

TEST(PoseError, MatchesTheHandPropagatedCovariance) {
  const NoiseModel n;  // laser 0.05 m / 0.01 rad; camera 0.02 m + 0.02 m/m, 0.01 rad bearing, 0.03 rad heading
  const Pose guide(0, 0, 0), robot(2, 0, 0);
  // PS5 on the guide: var x = 0.05^2 + 0.06^2, var y = 0.05^2 + (2 * 0.01)^2 + (2 * 0.01)^2.
  EXPECT_NEAR(guided_position_error(guide, robot, true, n), std::sqrt(0.0094), 1e-12);
  // PS4 on the robot: its own heading comes from the guide's and the relative heading, so the
  // 0.03 rad relative-heading noise adds (2 * 0.03)^2 across the 2 m lever.
  EXPECT_NEAR(guided_position_error(guide, robot, false, n), std::sqrt(0.013), 1e-12);
}

// --- the whole team ------------------------------------------------------------------------------------

struct Case {
  core::Problem problem;
  core::TeamSolution solution;
};

Case transport(const std::function<void(json&)>& edit_world = {}) {
  json j = core::parse_json_text(core::read_text_file(kTransport));
  if (edit_world) edit_world(j["world"]);
  core::Problem p(core::scenario_from_json(j));
  const Method* exact = builtin_methods().find("exact");
  core::TeamSolution s = run_method(*exact, p, json::object(), Trial{}).solution;
  return {std::move(p), std::move(s)};
}

core::RobotIdx idx(const core::Problem& p, const char* id) { return p.scenario().find_robot(id); }

TEST(Execution, TheTransportCoalitionsAreExecutableInTheirMap) {
  const Case c = transport();
  const World w = read_world(c.problem.scenario(), 1);
  EXPECT_EQ(w.map, "inline");
  const Execution ex = check_execution(c.problem, c.solution, w, 1);
  ASSERT_TRUE(ex.executable) << ex.reason();
  ASSERT_EQ(ex.guidance.size(), 3u);
  const auto r1 = idx(c.problem, "r1"), r2 = idx(c.problem, "r2"), r3 = idx(c.problem, "r3"), r4 = idx(c.problem, "r4"),
             r5 = idx(c.problem, "r5");
  // r5 (type IV) guides the type II robots r2 then r3 (nearest first) with its camera; r1 (type I)
  // guides r4 (type III), whose own camera sees it.
  EXPECT_EQ(ex.robots[static_cast<std::size_t>(r5)].guides, (std::vector<core::RobotIdx>{r2, r3}));
  EXPECT_EQ(ex.robots[static_cast<std::size_t>(r1)].guides, (std::vector<core::RobotIdx>{r4}));
  EXPECT_EQ(ex.robots[static_cast<std::size_t>(r2)].localization, "guide's camera");
  EXPECT_EQ(ex.robots[static_cast<std::size_t>(r4)].localization, "own camera");
  EXPECT_EQ(ex.robots[static_cast<std::size_t>(r4)].guided_by, r1);
  double latest = 0.0;
  for (std::size_t r = 0; r < ex.robots.size(); ++r) {
    const RobotExecution& re = ex.robots[r];
    ASSERT_TRUE(re.arrival.has_value()) << r;
    latest = std::max(latest, *re.arrival);
    EXPECT_TRUE(path_free(w, re.path)) << r;
    EXPECT_EQ(re.path.front(), w.start[r]);
    EXPECT_EQ(re.path.back(), w.goal[r]);
    EXPECT_GE(re.path_length, (w.goal[r] - w.start[r]).norm() - 1e-12);
  }
  EXPECT_DOUBLE_EQ(*ex.makespan, latest);
  // The timed motion: one time per point, never decreasing, from the start at 0 to the goal at
  // the arrival.
  for (std::size_t r = 0; r < ex.robots.size(); ++r) {
    const RobotExecution& re = ex.robots[r];
    ASSERT_EQ(re.times.size(), re.path.size()) << r;
    EXPECT_EQ(re.times.front(), 0.0);
    EXPECT_TRUE(std::is_sorted(re.times.begin(), re.times.end())) << r;
    EXPECT_DOUBLE_EQ(re.times.back(), *re.arrival) << r;
    EXPECT_EQ(position_at(re, 0.0), w.start[r]);
    EXPECT_EQ(position_at(re, *re.arrival + 1.0), w.goal[r]);
    for (std::size_t i = 1; i < re.path.size(); ++i) {  // at speed, or waiting in place
      const double moved = (re.path[i] - re.path[i - 1]).norm();
      if (moved > 0.0) {
        EXPECT_NEAR(moved, (re.times[i] - re.times[i - 1]) * w.speed, 1e-9) << r << " " << i;
      }
    }
  }
  for (const Guidance& g : ex.guidance) {
    const RobotExecution& guide = ex.robots[static_cast<std::size_t>(g.guide)];
    const RobotExecution& led = ex.robots[static_cast<std::size_t>(g.robot)];
    // The guided robot waits at its start until its guide is follow_gap ahead, then keeps that gap.
    const double go = g.meet + g.lag / w.speed;
    EXPECT_EQ(position_at(led, go), w.start[static_cast<std::size_t>(g.robot)]);
    EXPECT_NEAR((position_at(guide, g.meet) - w.start[static_cast<std::size_t>(g.robot)]).norm(), 0.0, 1e-9);
    EXPECT_LE((position_at(guide, go + 1.0) - position_at(led, go + 1.0)).norm(), g.lag + 1e-9);
    EXPECT_NEAR((position_at(guide, g.end - g.lag / w.speed) - w.goal[static_cast<std::size_t>(g.robot)]).norm(), 0.0, 1e-9);
  }
  for (const Guidance& g : ex.guidance) {
    const RobotExecution& re = ex.robots[static_cast<std::size_t>(g.robot)];
    EXPECT_DOUBLE_EQ(*re.arrival, g.end);
    EXPECT_NEAR(g.end - g.meet, (re.path_length + g.lag) / w.speed, 1e-9);
    ASSERT_TRUE(re.max_error.has_value());
    EXPECT_GT(*re.mean_error, 0.0);
    EXPECT_GE(*re.max_error, *re.mean_error);
  }
  // Guides in robot order (r1, then r5); k = 2: r5 leads r2 and r3 in one convoy, r2 first in
  // line (1 m behind r5), r3 second (2 m).
  ASSERT_EQ(ex.guidance[1].robot, r2);
  ASSERT_EQ(ex.guidance[2].robot, r3);
  EXPECT_EQ(ex.guidance[0].lag, 1.0);
  EXPECT_EQ(ex.guidance[1].lag, 1.0);
  EXPECT_EQ(ex.guidance[2].lag, 2.0);
  EXPECT_LT(ex.guidance[2].meet, ex.guidance[1].end);
  // Sequential help: r3 waits for r5 to finish with r2, and everything takes longer.
  const Case seq = transport([](json& world) { world["help"] = "sequential"; });
  const Execution sx = check_execution(seq.problem, seq.solution, read_world(seq.problem.scenario(), 1), 1);
  ASSERT_TRUE(sx.executable) << sx.reason();
  ASSERT_EQ(sx.guidance[2].robot, r3);
  EXPECT_EQ(sx.guidance[2].lag, 1.0);
  EXPECT_GE(sx.guidance[2].meet, sx.guidance[1].end);
  EXPECT_GT(*sx.makespan, *ex.makespan);
}

// The transport team in an open 20 m x 20 m map with points on a grid, so every path is straight
// and every time exact (speed 0.5 m/s, follow_gap 1 m).
json open_map_scenario() {
  json j = core::parse_json_text(core::read_text_file(kTransport));
  const json points = {
      {"r1", {{1, 9}, {9, 9}}}, {"r2", {{3, 1}, {9, 3}}}, {"r3", {{5, 1}, {9, 1}}}, {"r4", {{3, 9}, {7, 9}}}, {"r5", {{1, 1}, {9, 5}}}};
  for (json& r : j["team"]) {
    r["start"] = points[r["id"].get<std::string>()][0];
    r["goal"] = points[r["id"].get<std::string>()][1];
  }
  j["world"] = {{"map", {{"bounds", {{-5, -5}, {15, 15}}}, {"obstacles", json::array()}}}};
  return j;
}
Case open_map(const std::string& help) {
  json j = open_map_scenario();
  j["world"]["help"] = help;
  core::Problem p(core::scenario_from_json(j));
  core::TeamSolution s = run_method(*builtin_methods().find("exact"), p, json::object(), Trial{}).solution;
  return {std::move(p), std::move(s)};
}

TEST(Execution, AGuideLeadsUpToKRobotsAtOnceWithExactTimes) {
  const Case c = open_map("simultaneous");
  ASSERT_EQ(c.problem.scenario().parameters.max_to_help, 2);
  const World w = read_world(c.problem.scenario(), 1);
  const Execution ex = check_execution(c.problem, c.solution, w, 1);
  ASSERT_TRUE(ex.executable) << ex.reason();
  auto robot = [&](const char* id) -> const RobotExecution& { return ex.robots[static_cast<std::size_t>(idx(c.problem, id))]; };
  // r5 picks up r2 (2 m) and r3 (2 m more), drops r3 at (9, 1) (nearest goal, 4 m on) and r2 at
  // (9, 3) (2 m on). r2 is 1 m behind r5, r3 2 m: each arrives lag / v after r5 passes its goal.
  ASSERT_EQ(ex.guidance.size(), 3u);
  const Guidance& g2 = ex.guidance[1];
  const Guidance& g3 = ex.guidance[2];
  EXPECT_EQ(g2.robot, idx(c.problem, "r2"));
  EXPECT_DOUBLE_EQ(g2.meet, 4.0);
  EXPECT_DOUBLE_EQ(g3.meet, 8.0);
  EXPECT_DOUBLE_EQ(g3.end, 8.0 / 0.5 + 2.0 / 0.5);   // 20 s
  EXPECT_DOUBLE_EQ(g2.end, 10.0 / 0.5 + 1.0 / 0.5);  // 22 s
  EXPECT_DOUBLE_EQ(*robot("r2").arrival, 22.0);
  EXPECT_DOUBLE_EQ(*robot("r3").arrival, 20.0);
  EXPECT_DOUBLE_EQ(robot("r2").path_length, 8.0);
  EXPECT_DOUBLE_EQ(robot("r3").path_length, 4.0);
  EXPECT_EQ(robot("r5").path, (std::vector<Vec2>{{1, 1}, {3, 1}, {5, 1}, {9, 1}, {9, 3}, {9, 3}, {9, 5}}));
  EXPECT_EQ(robot("r5").leg_kinds, (std::vector<std::string>{"approach", "convoy", "convoy", "convoy", "goal"}));
  EXPECT_DOUBLE_EQ(*robot("r5").arrival, 22.0 + 2.0 / 0.5);  // waits at (9, 3) for r2, then 2 m home
  // r1 leads r4 alone: meets it at 4 s, 4 m with r4 1 m behind, 2 m home.
  EXPECT_DOUBLE_EQ(*robot("r4").arrival, 4.0 + 5.0 / 0.5);
  EXPECT_DOUBLE_EQ(*robot("r1").arrival, 14.0 + 2.0 / 0.5);
  EXPECT_DOUBLE_EQ(*ex.makespan, 26.0);
  // At 12 s r5 is at (7, 1), r2 1 m behind it on its path; r3, 2 m behind, sets off.
  EXPECT_EQ(position_at(robot("r5"), 12.0), Vec2(7, 1));
  EXPECT_EQ(position_at(robot("r2"), 12.0), Vec2(6, 1));
  EXPECT_EQ(position_at(robot("r3"), 12.0), Vec2(5, 1));

  // Sequential: r2 is taken to its goal first (sqrt(40) m), then r5 drives sqrt(20) m back to r3.
  const Case s = open_map("sequential");
  const Execution sx = check_execution(s.problem, s.solution, read_world(s.problem.scenario(), 1), 1);
  ASSERT_TRUE(sx.executable) << sx.reason();
  const double end2 = 4.0 + (std::sqrt(40.0) + 1.0) / 0.5;
  EXPECT_NEAR(sx.guidance[1].end, end2, 1e-12);
  EXPECT_NEAR(sx.guidance[2].meet, end2 + std::sqrt(20.0) / 0.5, 1e-12);
  EXPECT_NEAR(sx.guidance[2].end, end2 + std::sqrt(20.0) / 0.5 + 5.0 / 0.5, 1e-12);
  EXPECT_EQ(sx.guidance[2].lag, 1.0);
  EXPECT_NEAR(*sx.makespan, end2 + std::sqrt(20.0) / 0.5 + 10.0 + 4.0 / 0.5, 1e-12);  // 45.59 s
}

TEST(Execution, AGuideWhoseLineLosesSightTakesItsRobotsOneAfterAnother) {
  // The transport team with every point drawn in the default map (seed 1): in one line, r2 (second,
  // 2 m behind r5) loses sight of r5 behind an obstacle; one at a time it does not.
  core::Scenario sc = core::parse_scenario(core::transport_simple_json());
  for (core::Robot& r : sc.team) r.start = r.goal = std::nullopt;
  const core::Problem p(sc);
  const core::TeamSolution sol = run_method(*builtin_methods().find("search"), p, json::object(), Trial{}).solution;
  const World w = read_world(p.scenario(), 1);
  const Execution ex = check_execution(p, sol, w, 1);
  ASSERT_TRUE(ex.executable) << ex.reason();
  for (const Guidance& g : ex.guidance) EXPECT_EQ(g.lag, 1.0) << g.robot;
  World seq = w;
  seq.help = "sequential";
  const Execution sx = check_execution(p, sol, seq, 1);
  ASSERT_TRUE(sx.executable);
  EXPECT_EQ(*ex.makespan, *sx.makespan);
  EXPECT_GT(ex.queries, sx.queries);  // the line was planned first
}

TEST(Execution, IdenticalForAFixedSeed) {
  const Case c = transport();
  const World w = read_world(c.problem.scenario(), 3);
  json a = check_execution(c.problem, c.solution, w, 3).to_json(c.problem.scenario(), w);
  (void)check_execution(c.problem, c.solution, w, 4);
  json b = check_execution(c.problem, c.solution, w, 3).to_json(c.problem.scenario(), w);
  a.erase("planning_seconds");
  b.erase("planning_seconds");
  EXPECT_EQ(a, b);
}

const ExecutionProblem* find_kind(const Execution& ex, const std::string& kind) {
  for (const ExecutionProblem& p : ex.problems)
    if (p.kind == kind) return &p;
  return nullptr;
}

TEST(Execution, NoPathIsReportedWithItsRobotAndPoints) {
  // r2's goal (9, 5) walled in: r5, with r2 and r3 in its line, cannot take r2 there from r3's start.
  const Case c = transport([](json& w) {
    w["map"]["obstacles"] = json::array({json{{"rectangle", {{8, 3.8}, {10.5, 4.2}}}}, json{{"rectangle", {{8, 5.8}, {10.5, 6.2}}}},
                                         json{{"rectangle", {{7.8, 3.8}, {8.2, 6.2}}}}});
  });
  const World w = read_world(c.problem.scenario(), 1);
  const Execution ex = check_execution(c.problem, c.solution, w, 1);
  EXPECT_FALSE(ex.executable);
  EXPECT_FALSE(ex.makespan.has_value());
  const ExecutionProblem* p = find_kind(ex, "no_path");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->robot, idx(c.problem, "r2"));
  EXPECT_EQ(p->partner, idx(c.problem, "r5"));
  EXPECT_EQ(p->message, "r2 (guided by r5): no path from (1, 9) to (9, 5) (not connected in the free space, grid cell 0.125 m)");
  EXPECT_FALSE(ex.robots[static_cast<std::size_t>(idx(c.problem, "r2"))].arrival.has_value());
  // The others still got their paths.
  EXPECT_TRUE(ex.robots[static_cast<std::size_t>(idx(c.problem, "r4"))].arrival.has_value());
}

TEST(Execution, PlanningTimeoutIsReported) {
  const Case c = transport([](json& w) { w["planning_seconds"] = 1e-9; });
  const World w = read_world(c.problem.scenario(), 1);
  const Execution ex = check_execution(c.problem, c.solution, w, 1);
  EXPECT_FALSE(ex.executable);
  const ExecutionProblem* p = find_kind(ex, "planning_timeout");
  ASSERT_NE(p, nullptr);
  EXPECT_NE(p->message.find("within the planning limit of 1e-09 s (world.planning_seconds)"), std::string::npos) << p->message;
}

TEST(Execution, ShortCameraOfTheObserverBreaksTheConvoy) {
  // r5's camera sees r2 and r3 (type II): too short. r1's camera is short too, but r4 (type III)
  // looks with its own, so that convoy holds.
  const Case c = transport([](json& w) { w["camera_ranges"] = {{"r5", 0.5}, {"r1", 0.5}}; });
  const World w = read_world(c.problem.scenario(), 1);
  const Execution ex = check_execution(c.problem, c.solution, w, 1);
  EXPECT_FALSE(ex.executable);
  int broken = 0;
  for (const ExecutionProblem& p : ex.problems) {
    ASSERT_EQ(p.kind, "camera_constraint");
    EXPECT_EQ(p.partner, idx(c.problem, "r5"));
    EXPECT_EQ(p.at, w.start[static_cast<std::size_t>(p.robot)]);
    // r5's line breaks, so it takes r2 and r3 one after another: each 1 m behind it.
    EXPECT_NE(p.message.find("distance 1 m > camera range 0.5 m (observer: r5)"), std::string::npos) << p.message;
    ++broken;
  }
  EXPECT_EQ(broken, 2);
  EXPECT_TRUE(ex.robots[static_cast<std::size_t>(idx(c.problem, "r4"))].arrival.has_value());
}

TEST(Execution, InvalidAndUnsupportedSolutionsSaySo) {
  Case c = transport();
  const World w = read_world(c.problem.scenario(), 1);
  // r5 failed: it still provides (a failed type IV derives afresh), but cannot drive.
  core::TeamSolution failed_guide = c.solution;
  failed_guide.robots[static_cast<std::size_t>(idx(c.problem, "r5"))] = std::nullopt;
  ASSERT_TRUE(core::evaluate(c.problem, failed_guide).valid);
  const Execution ex = check_execution(c.problem, failed_guide, w, 1);
  EXPECT_FALSE(ex.executable);
  ASSERT_NE(find_kind(ex, "unsupported"), nullptr);
  EXPECT_EQ(find_kind(ex, "unsupported")->message, "r5 has no solution of its own (no motor schema runs) and cannot drive to guide r2");
  EXPECT_EQ(ex.robots[static_cast<std::size_t>(idx(c.problem, "r5"))].role, "failed");
  // r4 (type III, guided by r1) can compute r2's position with its camera: valid, but relayed
  // guidance is not modelled.
  core::TeamSolution relay = c.solution;
  relay.robots[static_cast<std::size_t>(idx(c.problem, "r2"))]->receive[0].from = idx(c.problem, "r4");
  ASSERT_TRUE(core::evaluate(c.problem, relay).valid);
  const Execution rx = check_execution(c.problem, relay, w, 1);
  EXPECT_FALSE(rx.executable);
  ASSERT_NE(find_kind(rx, "unsupported"), nullptr);
  EXPECT_EQ(find_kind(rx, "unsupported")->message, "r4 is guided by r1 and guides others itself (relayed guidance is not modelled)");
  // r2 says it receives from r3 (type II, no camera), which cannot produce the item.
  core::TeamSolution wrong = c.solution;
  wrong.robots[static_cast<std::size_t>(idx(c.problem, "r2"))]->receive[0].from = idx(c.problem, "r3");
  ASSERT_FALSE(core::evaluate(c.problem, wrong).valid);
  const Execution bad = check_execution(c.problem, wrong, w, 1);
  EXPECT_FALSE(bad.executable);
  ASSERT_EQ(bad.problems.size(), 1u);
  EXPECT_EQ(bad.problems[0].kind, "invalid_solution");
}

// --- sequential help in a world ---------------------------------------------------------------------

// k = 1 in the open map; start order r1..r5 with 2 ms jitter, seed 1: r5 guides r4, r4 (its own
// camera on r5) relays to r2, r3 fails first and is served by r5 once r5 is free.
TEST(SequentialHelp, AHelperIsFreedWhenItsGuidanceEnds) {
  json j = open_map_scenario();
  j["parameters"]["max_to_help"] = 1;
  const core::Problem p(core::scenario_from_json(j));
  const Method& d = *builtin_methods().find("asymtre-d");
  const json params = {{"sequential_help", true}, {"execution", false}, {"jitter_us", 2000}, {"order", "r1,r2,r3,r4,r5"}};
  struct Ended {
    int from, to;
    double at;
  };
  auto run = [&](bool world) {
    std::vector<Ended> ended;
    Trial t;
    t.seed = 1;
    t.trace = [&ended](const distributed::TraceEvent& e) {
      if (e.event != distributed::TraceKind::kSend) return;
      if (const auto* m = std::get_if<distributed::wire::Message>(&e.message))
        if (const auto* h = std::get_if<distributed::wire::HelpEnded>(m))
          ended.push_back({h->from, h->to, distributed::to_seconds(e.time)});
    };
    json q = params;
    q["world_durations"] = world;
    const Result r = run_method(d, p, q, t);
    return std::make_pair(r, ended);
  };
  const auto [world_run, world_ended] = run(true);
  const auto [fixed_run, fixed_ended] = run(false);
  const auto& fig = world_run.summary.figures.robots;
  ASSERT_EQ(fig.size(), 5u);
  // Helpers are freed (approach + route + follow_gap) / speed after their receiver is solved.
  const double r5_r4 = (std::sqrt(68.0) + 4.0 + 1.0) / 0.5;  // from r5's start (1, 1) to r4's (3, 9)
  const double r4_r2 = (8.0 + std::sqrt(40.0) + 1.0) / 0.5;  // r4's start (3, 9) to r2's (3, 1)
  const double r5_r3 = (std::sqrt(68.0) + 4.0 + 1.0) / 0.5;  // from r4's goal (7, 9), where r5 is then
  ASSERT_EQ(world_ended.size(), 3u);
  auto solved_at = [&](int r) { return *fig[static_cast<std::size_t>(r)].solved_at; };
  EXPECT_EQ(world_ended[0].from, 4);
  EXPECT_EQ(world_ended[0].to, 3);
  EXPECT_NEAR(world_ended[0].at - solved_at(3), r5_r4, 0.05);
  EXPECT_EQ(world_ended[1].from, 3);
  EXPECT_EQ(world_ended[1].to, 1);
  EXPECT_NEAR(world_ended[1].at - solved_at(1), r4_r2, 0.05);
  EXPECT_EQ(world_ended[2].from, 4);
  EXPECT_EQ(world_ended[2].to, 2);
  EXPECT_NEAR(world_ended[2].at - solved_at(2), r5_r3, 0.05);
  // r3 is served once r5 is free: about 28.5 s with the world's durations, 33.8 s with 30 s each.
  const json& seq = world_run.summary.details["sequential"];
  ASSERT_EQ(seq["solved_later"].size(), 1u);
  EXPECT_EQ(seq["solved_later"][0]["robot"], 2);
  EXPECT_GT(solved_at(2), world_ended[0].at);
  EXPECT_LT(solved_at(2), world_ended[0].at + 3.0);
  EXPECT_EQ(seq["help_durations"]["source"], "world");
  EXPECT_EQ(seq["help_durations"]["planned"], 3);
  EXPECT_NEAR(seq["help_durations"]["mean_seconds"].get<double>(), (r5_r4 + r4_r2 + r5_r3) / 3.0, 1e-9);
  // The first wave is the configuration before the first release.
  EXPECT_LT(seq["waves"][0]["time"].get<double>(), world_ended[0].at);
  EXPECT_EQ(seq["waves"][0]["solved"], 4);
  ASSERT_EQ(fixed_ended.size(), 3u);
  EXPECT_NEAR(fixed_ended[0].at - *fixed_run.summary.figures.robots[3].solved_at, 30.0, 0.05);
  EXPECT_EQ(fixed_run.summary.details["sequential"]["help_durations"], (json{{"source", "fixed"}, {"seconds", 30.0}}));
  EXPECT_GT(*fixed_run.summary.figures.robots[2].solved_at, 30.0);
  EXPECT_LT(solved_at(2), *fixed_run.summary.figures.robots[2].solved_at);

  // The trial rows say which durations were used.
  ExperimentSpec spec;
  spec.methods = {{"seq", "asymtre-d", params}};
  spec.seeds = {1};
  spec.order = "identity";
  spec.base = p.scenario();
  const TrialRow world_row = run_trial(spec, 0);
  EXPECT_EQ(world_row.method_figures.help_durations, "world");
  ASSERT_TRUE(world_row.method_figures.help_seconds.has_value());
  EXPECT_NEAR(*world_row.method_figures.help_seconds, (r5_r4 + r4_r2 + r5_r3) / 3.0, 1e-9);
  EXPECT_EQ(world_row.to_json()["help_durations"], "world");
  spec.base = core::parse_scenario(core::transport_simple_json());
  const TrialRow fixed_row = run_trial(spec, 0);
  EXPECT_EQ(fixed_row.method_figures.help_durations, "fixed");
  EXPECT_EQ(fixed_row.method_figures.help_seconds, 30.0);
  EXPECT_TRUE(fixed_row.to_json()["executable"].is_null());
}

// --- the harness ----------------------------------------------------------------------------------

TEST(Execution, TheTrialRunnerChecksEveryMethodsSolutionWhenTheScenarioHasAWorld) {
  ExperimentSpec spec;
  spec.methods = {{"asymtre-d", "asymtre-d", json::object()}, {"central", "central", json::object()}, {"exact", "exact", json::object()}};
  spec.seeds = {1, 2};
  for (const bool world : {true, false}) {
    spec.base = world ? core::load_scenario(kTransport) : core::parse_scenario(core::transport_simple_json());
    for (std::size_t i = 0; i < spec.trials(); ++i) {
      const TrialRow row = run_trial(spec, i);
      if (!world) {
        EXPECT_FALSE(row.executable.has_value());
        EXPECT_TRUE(row.to_json()["executable"].is_null());
        continue;
      }
      ASSERT_TRUE(row.executable.has_value()) << row.method;
      EXPECT_TRUE(*row.executable) << row.method << ": " << row.execution_reason;
      ASSERT_TRUE(row.makespan.has_value());
      EXPECT_GT(*row.makespan, 0.0);
      EXPECT_EQ(row.to_json()["makespan"], *row.makespan);
      EXPECT_EQ(row.to_json()["executable"], 1);
    }
  }
  // "execute" checks teams without a world too (in the default map).
  spec.execute = true;
  spec.methods.resize(1);
  spec.seeds = {1};
  const TrialRow d = run_trial(spec, 0);
  ASSERT_TRUE(d.executable.has_value());
  EXPECT_TRUE(*d.executable) << d.execution_reason;
}

}  // namespace
}  // namespace asymtre::compare

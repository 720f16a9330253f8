// Can a team solution be executed in a world? Every self-sufficient robot drives start
// -> goal; every guided robot is led to its goal by its guide while the camera constraint holds
// (distance within the observer's camera range, line of sight free of obstacles); a guide serves
// its robots one after another, then drives to its own goal. Paths are planned with OMPL
// (RRT-Connect in R^2, paper/MODEL.md "Executing a solution"). Along each guided path the expected
// position error of the guided robot is propagated through the PS4/PS5 pose compositions in SE(2).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "asymtre/compare/world.hpp"
#include "asymtre/core/problem.hpp"
#include "asymtre/core/solution.hpp"

namespace asymtre::compare {

inline constexpr std::uint64_t kPlanStream = 0x706c616e;  // "plan": one stream per planning query

// --- path planning ------------------------------------------------------------------------------

enum class PlanStatus { kOk, kNoPath, kTimeout };
const char* to_string(PlanStatus status);

struct PlannedPath {
  PlanStatus status = PlanStatus::kOk;
  std::vector<Vec2> points;  // from .. to, simplified; empty unless Ok
  double length = 0.0;
  double seconds = 0.0;  // wall clock of the query
};

// One query from -> to with the grid's clearance: NoPath when the grid does not connect them (a
// sampling planner cannot prove that), else RRT-Connect seeded with `seed` under
// world.planning_seconds, then shortcut deterministically. Thread-safe; the result depends only
// on the arguments (unless the time limit cuts the search: Timeout).
PlannedPath plan_path(const World& world, const FreeSpaceGrid& grid, const Vec2& from, const Vec2& to, std::uint64_t seed);

// Every path in the checks is free at world.resolution: each segment is sampled at that step,
// every sample with `clearance` (default: the robot radius).
bool path_free(const World& world, const std::vector<Vec2>& path, double clearance = -1.0);

// --- SE(2) pose composition and the noise model (PS4, PS5) --------------------------------------

using Pose = Eigen::Vector3d;  // x, y, heading
using PoseCov = Eigen::Matrix3d;

Pose compose(const Pose& a, const Pose& b, Eigen::Matrix3d* ja = nullptr, Eigen::Matrix3d* jb = nullptr);
Pose inverse(const Pose& a, Eigen::Matrix3d* j = nullptr);

// Covariance of a camera's relative pose measurement of a robot at `relative` (in the observer's
// frame): range, bearing and relative heading noise of `noise`.
PoseCov camera_covariance(const Pose& relative, const NoiseModel& noise);
PoseCov laser_covariance(const NoiseModel& noise);

// Expected position error (sqrt of the trace of the position covariance, m) of a guided robot at
// pose `robot`, its guide at `guide` (localized by laser). `guide_observes`: PS5 on the guide
// (a type II robot: the guide's camera sees it, and it receives its global position); else PS4
// on the robot (type III: its own camera sees the guide, whose global pose it receives).
double guided_position_error(const Pose& guide, const Pose& robot, bool guide_observes, const NoiseModel& noise);

// --- convoy ----------------------------------------------------------------------------------------

struct ConvoyCheck {
  bool ok = true;
  int samples = 0;  // positions checked (every world.resolution of the guided path)
  // First position where the guide is not seen:
  double at_length = 0.0;        // arc length along the path
  Vec2 at = Vec2::Zero();        // the guided robot's position there
  Vec2 guide_at = Vec2::Zero();  // the guide there
  std::string why;               // "line of sight blocked by world.map.obstacles[3]" / "distance ... > camera range ..."
  double mean_error = 0.0, max_error = 0.0, final_error = 0.0;  // expected position error, m
};

// The guided robot moves along `path`; its guide leads by follow_gap of path (at the goal it
// waits). Checked every world.resolution of path: distance <= camera_range and line of sight.
ConvoyCheck check_convoy(const World& world, const std::vector<Vec2>& path, double camera_range, bool guide_observes);
// One robot of a line behind its guide: the guide drives `path` (arc lengths from its first
// point); the robot goes from arc `from` to arc `to` of it, `lag` m of path behind the guide (the
// guide waits at the end of `path`). at_length is measured from `from`.
ConvoyCheck check_follower(const World& world, const std::vector<Vec2>& path, double from, double to, double lag, double camera_range,
                           bool guide_observes);

// --- the whole team ---------------------------------------------------------------------------------

struct ExecutionProblem {
  std::string kind;                         // no_path | planning_timeout | camera_constraint | unsupported | invalid_solution
  core::RobotIdx robot = core::kNoRobot;    // who cannot move / who loses its guide
  core::RobotIdx partner = core::kNoRobot;  // the guide (or the robot a guide drives to)
  std::optional<Vec2> at;
  std::optional<double> time;
  std::string message;
};

struct Guidance {
  core::RobotIdx guide = core::kNoRobot, robot = core::kNoRobot;
  bool guide_observes = true;  // the guide's camera sees the robot (else the robot's camera sees the guide)
  double camera_range = 0.0;
  double meet = 0.0, end = 0.0;  // s: the guide reaches the robot's start; the robot reaches its goal
  double lag = 0.0;              // m of the guide's path the robot keeps behind it (i * follow_gap, i its place in the line)
};

struct RobotExecution {
  std::string role = "self";  // self | guide | guided | failed (no solution: does not move)
  std::string localization;   // own sensors | guide's camera | own camera | none
  core::RobotIdx guided_by = core::kNoRobot;
  std::vector<core::RobotIdx> guides;  // in the order served
  Vec2 start = Vec2::Zero(), goal = Vec2::Zero();
  std::vector<Vec2> path;              // everything it drives, in order
  std::vector<double> times;           // s, when it is at each point of `path` (a repeated point: it waits there)
  std::vector<int> legs;               // index in `path` where each leg starts
  std::vector<std::string> leg_kinds;  // per leg: approach (to a robot it guides) | convoy | goal
  double path_length = 0.0;
  std::optional<double> arrival;                             // s; none when it cannot reach its goal
  std::optional<double> mean_error, max_error, final_error;  // guided robots: expected position error
};

// Where the robot is at time t (s) on its planned motion: its start before it moves, its last
// point after (where it arrives, or where its plan stops).
Vec2 position_at(const RobotExecution& robot, double t);

struct Execution {
  bool executable = true;
  std::optional<double> makespan;  // latest arrival; none unless executable
  double planning_seconds = 0.0;   // wall clock of every planning query (not deterministic)
  int queries = 0;
  std::vector<RobotExecution> robots;
  std::vector<Guidance> guidance;
  std::vector<ExecutionProblem> problems;
  std::string reason() const;  // "" when executable, else the first problem's message
  // {executable, makespan, reason, planning_seconds, queries, map, problems, guidance, robots}.
  nlohmann::json to_json(const core::Scenario& scenario, const World& world, bool with_paths = true) const;
};

// Checks `solution` (judged valid by core; otherwise the result says invalid_solution) in
// `world`. Query q of robot r is seeded by derive_seed(seed, {kPlanStream, r, q}), so the
// result is the same for a seed whatever runs before or beside it.
Execution check_execution(const core::Problem& problem, const core::TeamSolution& solution, const World& world, std::uint64_t seed);

// --- sequential help in a world ----------------------------------------------------------------

inline constexpr std::uint64_t kHelpStream = 0x68656c70;  // "help": the planning of GuidanceTimes

// How long a guide needs to help one robot, planned as the execution check plans a one-robot
// convoy: from where the guide is to the robot's start, then the robot's route at the convoy
// clearance (else the robot radius), (approach + route + follow_gap) / speed. ASyMTRe-D's
// sequential help frees a helper after this instead of a fixed execution_time. Memoised; one per
// trial (not thread-safe); must not be moved (its grids point into its world).
class GuidanceTimes {
 public:
  GuidanceTimes(World world, std::uint64_t seed);
  GuidanceTimes(const GuidanceTimes&) = delete;
  GuidanceTimes& operator=(const GuidanceTimes&) = delete;
  // `previous`: the robot the guide helped last (it is at that robot's goal), or kNoRobot (at its
  // start). nullopt when a leg has no path (or none within the planning limit).
  std::optional<double> seconds(core::RobotIdx guide, core::RobotIdx previous, core::RobotIdx robot);
  int asked() const { return asked_; }          // calls
  int planned() const { return planned_; }      // distinct (guide, previous, robot) planned
  int unplanned() const { return unplanned_; }  // of those, without a path
  // Mean seconds over the calls answered (nullopt: none answered).
  std::optional<double> mean_seconds() const { return answered_ > 0 ? std::optional<double>(answered_seconds_ / answered_) : std::nullopt; }
  // {source: "world", asked, planned, unplanned, mean_seconds (over the calls answered)}.
  nlohmann::json to_json() const;

 private:
  World world_;
  std::uint64_t seed_;
  FreeSpaceGrid grid_, convoy_grid_;
  std::map<std::tuple<core::RobotIdx, core::RobotIdx, core::RobotIdx>, std::optional<double>> cache_;
  int asked_ = 0, planned_ = 0, unplanned_ = 0, answered_ = 0;
  double answered_seconds_ = 0.0;
};

}  // namespace asymtre::compare

// The description of a scenario's 2-D world (its optional "world" section): a map (bounds,
// polygon and rectangle obstacles), disc robots, motion, camera and noise options. Read and
// checked when the scenario is loaded (scenario_io), so `validate` refuses what the execution
// check (compare/world.hpp, compare/execution.hpp) would refuse; the robots' missing start and
// goal positions are drawn there, per seed. Geometry with Eigen.
#pragma once

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "asymtre/core/ids.hpp"
#include "asymtre/core/world_section.hpp"

namespace asymtre::core {

using Vec2 = Eigen::Vector2d;

struct Obstacle {
  std::string path;          // JSON path it was read from, for messages ("world.map.obstacles[2]")
  std::vector<Vec2> points;  // simple polygon (a rectangle has 4 points), either orientation
  Vec2 lo, hi;               // bounding box
  friend bool operator==(const Obstacle&, const Obstacle&) = default;
};

// Standard deviations of the sensing noise model (paper/MODEL.md "Executing a solution").
struct NoiseModel {
  double laser_position = 0.05;      // m, per axis: laser localization (PS1)
  double laser_heading = 0.01;       // rad
  double camera_range = 0.02;        // m, at zero distance ...
  double camera_range_per_m = 0.02;  // ... plus this many m per m of distance
  double camera_bearing = 0.01;      // rad
  double camera_heading = 0.03;      // rad: relative heading from the camera (PS3)
  friend bool operator==(const NoiseModel&, const NoiseModel&) = default;
};

struct WorldSpec {
  std::string map = "default";  // "default" (the embedded map) or "inline"
  Vec2 lo{0.0, 0.0}, hi{20.0, 20.0};
  std::vector<Obstacle> obstacles;
  double robot_radius = 0.25;                  // m: robots are discs
  double speed = 0.5;                          // m/s, every robot
  double camera_range = 3.0;                   // m: default camera range
  std::map<RobotIdx, double> camera_range_of;  // "camera_ranges": robots with a range of their own
  double follow_gap = 1.0;                     // m of path the guide keeps ahead of the guided robot
  double resolution = 0.05;                    // m: collision and convoy checks along a path
  double planning_seconds = 1.0;               // wall-clock limit of one planning query
  std::string camera_sensor = "camera";        // the sensor whose schemas make a guidance relation
  // "simultaneous": a guide leads up to k (parameters.max_to_help) robots at once in one convoy;
  // "sequential": one after another.
  std::string help = "simultaneous";
  NoiseModel noise;

  // Distance from p to the nearest obstacle boundary or map edge; <= 0 inside an obstacle or
  // outside the bounds.
  double clearance(const Vec2& p) const;
  // p can hold a robot: clearance >= robot_radius (or >= `margin`).
  bool free(const Vec2& p) const { return clearance(p) >= robot_radius; }
  bool free(const Vec2& p, double margin) const { return clearance(p) >= margin; }
  // Clearance of the routes guided robots are led along: half the follow gap (at least the
  // radius), so that the guide, follow_gap ahead on the route, is always in line of sight (every
  // point of a chord of length <= follow_gap is within follow_gap / 2 of one of its ends).
  double convoy_clearance() const { return std::max(robot_radius, follow_gap / 2.0); }
  // Index of the first obstacle containing p, or -1.
  int obstacle_at(const Vec2& p) const;
  // No obstacle crosses the segment a-b (a camera looks along it). -1 when clear, else the index
  // of the first obstacle that blocks it.
  int blocking_obstacle(const Vec2& a, const Vec2& b) const;
  bool line_of_sight(const Vec2& a, const Vec2& b) const { return blocking_obstacle(a, b) < 0; }
  // Camera range of robot r (its own, or camera_range).
  double camera_range_for(RobotIdx r) const;
  // Why p cannot hold a robot ("point (1, 2) is inside the obstacle world.map.obstacles[0]"), ""
  // when it can.
  std::string why_not_free(const Vec2& p) const;

  friend bool operator==(const WorldSpec&, const WorldSpec&) = default;
};

// The embedded default map (20 m x 20 m, eight obstacles; the transport team's points are free in
// it) as its JSON "map" value.
const nlohmann::json& default_map_json();
// The world of a scenario without a "world" section: the default map, default options.
const WorldSpec& default_world();

// Reads the "world" section of `scenario` (its team is read; camera_ranges names robots by id)
// and checks it, the robots' given start and goal positions included. Throws InputError
// "PATH: problem" (world.map.obstacles[1].polygon: ..., team[2].goal: ...).
WorldSpec read_world_spec(const nlohmann::json& j, const Scenario& scenario);
// The same as a Scenario member (scenario.world = world_section(j, scenario)).
WorldSection world_section(const nlohmann::json& j, const Scenario& scenario);
// The robots' given start and goal positions can hold a robot in `world`; InputError
// "team[2].goal: point (1, 2) is inside the obstacle world.map.obstacles[0]" else.
void check_positions(const WorldSpec& world, const Scenario& scenario);
// The section as read_world_spec reads it back (robots named by id).
nlohmann::json to_json(const WorldSpec& world, const Scenario& scenario);

}  // namespace asymtre::core

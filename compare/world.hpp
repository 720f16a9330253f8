// The 2-D world of the execution check (issue 12): a map (bounds, polygon and rectangle
// obstacles), disc robots with start and goal positions, motion, camera and noise options, read
// from a scenario's optional "world" section. Geometry with Eigen.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "asymtre/core/model.hpp"

namespace asymtre::compare {

using Vec2 = Eigen::Vector2d;

struct Obstacle {
  std::string path;          // JSON path it was read from, for messages ("world.map.obstacles[2]")
  std::vector<Vec2> points;  // simple polygon (a rectangle has 4 points), either orientation
  Vec2 lo, hi;               // bounding box
};

// Standard deviations of the sensing noise model (paper/MODEL.md "Executing a solution").
struct NoiseModel {
  double laser_position = 0.05;   // m, per axis: laser localization (PS1)
  double laser_heading = 0.01;    // rad
  double camera_range = 0.02;     // m, at zero distance ...
  double camera_range_per_m = 0.02;  // ... plus this many m per m of distance
  double camera_bearing = 0.01;   // rad
  double camera_heading = 0.03;   // rad: relative heading from the camera (PS3)
};

struct World {
  std::string map = "default";     // "default" (the embedded map) or "inline"
  Vec2 lo{0.0, 0.0}, hi{20.0, 20.0};
  std::vector<Obstacle> obstacles;
  double robot_radius = 0.25;      // m: robots are discs
  double speed = 0.5;              // m/s, every robot
  double camera_range = 3.0;       // m: default camera range
  std::vector<double> camera_ranges;  // per robot (the default unless "camera_ranges" names it)
  double follow_gap = 1.0;         // m of path the guide keeps ahead of the guided robot
  double resolution = 0.05;        // m: collision and convoy checks along a path
  double planning_seconds = 1.0;   // wall-clock limit of one planning query
  std::string camera_sensor = "camera";  // the sensor whose schemas make a guidance relation
  // "simultaneous": a guide leads up to k (parameters.max_to_help) robots at once in one convoy;
  // "sequential": one after another.
  std::string help = "simultaneous";
  NoiseModel noise;
  std::vector<Vec2> start, goal;   // per robot, given or generated
  std::vector<bool> generated_start, generated_goal;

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
};

inline constexpr std::uint64_t kWorldStream = 0x776f726c64;  // "world": generated poses

// The embedded default map (20 m x 20 m, eight obstacles; the transport team's points are free in
// it) as its JSON "map" value.
const nlohmann::json& default_map_json();

// Reads scenario.world (or, when it has none, the default map with default options) and the
// robots' start and goal positions: given ones are checked, missing ones are drawn collision-free
// from derive_seed(seed, {kWorldStream, robot, 0 = start / 1 = goal}), each goal reachable from
// its start. Throws core::InputError "PATH: problem" (world.map.obstacles[1].polygon: ...,
// team[2].goal: ...).
World read_world(const core::Scenario& scenario, std::uint64_t seed);

// Free-space connectivity on a grid of cells (side max(2 * resolution, extent / 500, radius / 2))
// whose centres have `clearance` (default: the robot radius), 8-connected without cutting
// corners: what "no path" means (a sampling planner cannot prove it).
class FreeSpaceGrid {
 public:
  explicit FreeSpaceGrid(const World& world, double clearance = -1.0);
  double clearance() const { return clearance_; }
  // Component label of the free cell nearest p (within one cell), or -1.
  int component(const Vec2& p) const;
  bool connected(const Vec2& a, const Vec2& b) const {
    const int ca = component(a);
    return ca >= 0 && ca == component(b);
  }
  double cell() const { return cell_; }

 private:
  const World* world_;
  double clearance_ = 0.0;
  double cell_ = 0.0;
  int nx_ = 0, ny_ = 0;
  std::vector<int> label_;  // -1: blocked
};

}  // namespace asymtre::compare

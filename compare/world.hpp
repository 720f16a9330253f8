// The 2-D world of the execution check: the scenario's world description (core/world_spec.hpp,
// read when the scenario is loaded) with the robots' start and goal positions of one trial.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "asymtre/core/model.hpp"
#include "asymtre/core/world_spec.hpp"

namespace asymtre::compare {

using core::NoiseModel;
using core::Obstacle;
using Vec2 = core::Vec2;

// The world of one trial: the scenario's world description (core::WorldSpec, or the default
// world) with every robot's start and goal position, given or drawn for the trial's seed.
struct World : core::WorldSpec {
  std::vector<double> camera_ranges;  // per robot (camera_range_for)
  std::vector<Vec2> start, goal;      // per robot, given or generated
  std::vector<bool> generated_start, generated_goal;
};

inline constexpr std::uint64_t kWorldStream = 0x776f726c64;  // "world": generated poses

// The world of scenario.world (or, when it has none, the default world) for `seed`: the given
// start and goal positions are checked (core::check_positions), missing ones are drawn
// collision-free from derive_seed(seed, {kWorldStream, robot, 0 = start / 1 = goal}), each goal
// reachable from its start. Throws core::InputError "team[2].goal: ..." when no free point is
// found (the only refusal that depends on the seed).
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

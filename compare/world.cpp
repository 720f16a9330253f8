#include "asymtre/compare/world.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "asymtre/core/random.hpp"
#include "asymtre/core/scenario_io.hpp"

namespace asymtre::compare {

World read_world(const core::Scenario& scenario, std::uint64_t seed) {
  World w;
  static_cast<core::WorldSpec&>(w) = scenario.world ? *scenario.world : core::default_world();
  // A scenario built in code (a generator, a test) was not checked by a load.
  core::check_positions(w, scenario);
  const std::size_t n = scenario.team.size();
  w.camera_ranges.resize(n);
  for (std::size_t r = 0; r < n; ++r) w.camera_ranges[r] = w.camera_range_for(static_cast<core::RobotIdx>(r));

  // The grid is built only when a point has to be drawn.
  std::optional<FreeSpaceGrid> grid_store;
  auto grid_of = [&]() -> const FreeSpaceGrid& {
    if (!grid_store) grid_store.emplace(w);
    return *grid_store;
  };
  w.start.assign(n, Vec2::Zero());
  w.goal.assign(n, Vec2::Zero());
  w.generated_start.assign(n, false);
  w.generated_goal.assign(n, false);
  // A missing point is drawn uniformly until it is free (and, for a goal, reachable).
  auto draw = [&](std::size_t r, int which, const Vec2* from) {
    core::Rng rng(core::derive_seed(seed, {kWorldStream, r, static_cast<std::uint64_t>(which)}));
    for (int attempt = 0; attempt < 10000; ++attempt) {
      const Vec2 q{rng.uniform(w.lo.x(), w.hi.x()), rng.uniform(w.lo.y(), w.hi.y())};
      if (w.free(q) && grid_of().component(q) >= 0 && (from == nullptr || grid_of().connected(*from, q))) return q;
    }
    throw core::InputError("team[" + std::to_string(r) + "]" + (which == 0 ? ".start" : ".goal") +
                           ": no free point found in 10000 draws (the map has too little free space)");
  };
  for (std::size_t r = 0; r < n; ++r) {
    const core::Robot& robot = scenario.team[r];
    if (robot.start) {
      w.start[r] = {robot.start->first, robot.start->second};
    } else {
      w.start[r] = draw(r, 0, nullptr);
      w.generated_start[r] = true;
    }
    if (robot.goal) {
      w.goal[r] = {robot.goal->first, robot.goal->second};
    } else {
      w.goal[r] = draw(r, 1, &w.start[r]);
      w.generated_goal[r] = true;
    }
  }
  return w;
}

FreeSpaceGrid::FreeSpaceGrid(const World& world, double clearance)
    : world_(&world), clearance_(clearance < 0.0 ? world.robot_radius : clearance) {
  const Vec2 extent = world.hi - world.lo;
  cell_ = std::max({world.resolution * 2.0, extent.maxCoeff() / 500.0, world.robot_radius / 2.0});
  nx_ = std::max(1, static_cast<int>(std::ceil(extent.x() / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(extent.y() / cell_)));
  const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  std::vector<char> free(cells, 0);
  auto centre = [&](int x, int y) { return Vec2{world.lo.x() + (x + 0.5) * cell_, world.lo.y() + (y + 0.5) * cell_}; };
  for (int y = 0; y < ny_; ++y)
    for (int x = 0; x < nx_; ++x)
      free[static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(x)] =
          world.free(centre(x, y), clearance_);
  label_.assign(cells, -1);
  int next = 0;
  std::deque<int> queue;
  for (std::size_t c0 = 0; c0 < cells; ++c0) {
    if (!free[c0] || label_[c0] >= 0) continue;
    label_[c0] = next;
    queue.push_back(static_cast<int>(c0));
    while (!queue.empty()) {
      const int c = queue.front();
      queue.pop_front();
      const int cx = c % nx_, cy = c / nx_;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = cx + dx, y = cy + dy;
          if ((dx == 0 && dy == 0) || x < 0 || y < 0 || x >= nx_ || y >= ny_) continue;
          const auto k = static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(x);
          if (!free[k] || label_[k] >= 0) continue;
          // A diagonal step needs both side cells free, so the grid never cuts a corner.
          if (dx != 0 && dy != 0 &&
              (!free[static_cast<std::size_t>(cy) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(x)] ||
               !free[static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(cx)]))
            continue;
          label_[k] = next;
          queue.push_back(static_cast<int>(k));
        }
    }
    ++next;
  }
}

int FreeSpaceGrid::component(const Vec2& p) const {
  const World& w = *world_;
  const int cx = static_cast<int>(std::floor((p.x() - w.lo.x()) / cell_));
  const int cy = static_cast<int>(std::floor((p.y() - w.lo.y()) / cell_));
  // The free cell nearest p among its cell and the 8 around it (p itself is free).
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int x = cx + dx, y = cy + dy;
      if (x < 0 || y < 0 || x >= nx_ || y >= ny_) continue;
      const int l = label_[static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(x)];
      if (l < 0) continue;
      const Vec2 c{w.lo.x() + (x + 0.5) * cell_, w.lo.y() + (y + 0.5) * cell_};
      const double d = (c - p).norm();
      if (d < best_d) {
        best_d = d;
        best = l;
      }
    }
  return best;
}

}  // namespace asymtre::compare

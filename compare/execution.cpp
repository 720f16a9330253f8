#include "asymtre/compare/execution.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <Eigen/Dense>

#include "asymtre/core/random.hpp"
#include "asymtre/core/validator.hpp"

namespace asymtre::compare {

namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using json = nlohmann::json;

// v rounded to 1 / unit (kept as is when that would show a non-zero number as 0).
std::string num(double v, double unit = 100.0) {
  double r = std::round(v * unit) / unit;
  if (r == 0.0 && v != 0.0) r = v;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", r);
  return buf;
}
std::string pt(const Vec2& p) { return "(" + num(p.x()) + ", " + num(p.y()) + ")"; }

Vec2 position(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  return {v->values[0], v->values[1]};
}

// OMPL's samplers draw from per-object generators seeded from one process-wide sequence
// (ompl::RNG::setSeed works only before the first draw). Ours is seeded per query instead, so a
// query's result does not depend on what ran before it or on other threads.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint_fast32_t seed) : ob::RealVectorStateSampler(space) { rng_.setLocalSeed(seed); }
};

class DiscValidity : public ob::StateValidityChecker {
 public:
  DiscValidity(const ob::SpaceInformationPtr& si, const World& world, double margin)
      : ob::StateValidityChecker(si), world_(world), margin_(margin) {
    specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::EXACT;
  }
  bool isValid(const ob::State* s) const override { return world_.free(position(s), margin_); }
  double clearance(const ob::State* s) const override { return world_.clearance(position(s)) - margin_; }

 private:
  const World& world_;
  double margin_;
};

bool segment_free(const World& world, const Vec2& a, const Vec2& b, double margin) {
  const double len = (b - a).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(len / world.resolution)));
  for (int k = 0; k <= steps; ++k)
    if (!world.free(a + (b - a) * (static_cast<double>(k) / steps), margin)) return false;
  return true;
}

double length_of(const std::vector<Vec2>& path) {
  double l = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) l += (path[i] - path[i - 1]).norm();
  return l;
}

// Greedy shortcut: from each kept point, jump to the farthest later point in free straight line.
std::vector<Vec2> greedy(const World& world, const std::vector<Vec2>& pts, double margin) {
  std::vector<Vec2> out{pts.front()};
  std::size_t i = 0;
  while (i + 1 < pts.size()) {
    std::size_t j = pts.size() - 1;
    while (j > i + 1 && !segment_free(world, pts[i], pts[j], margin)) --j;
    out.push_back(pts[j]);
    i = j;
  }
  return out;
}

// Points every `step` m along the path (its vertices kept), so shortcuts can leave a segment
// part-way.
std::vector<Vec2> densify(const std::vector<Vec2>& pts, double step) {
  std::vector<Vec2> out{pts.front()};
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const int k = std::max(1, static_cast<int>(std::ceil((pts[i] - pts[i - 1]).norm() / step)));
    for (int j = 1; j <= k; ++j) out.push_back(pts[i - 1] + (pts[i] - pts[i - 1]) * (static_cast<double>(j) / k));
  }
  return out;
}

// Deterministic simplification (OMPL's PathSimplifier draws from a generator we cannot seed):
// greedy shortcuts forward over the densified path, then backward over the result densified again.
std::vector<Vec2> shortcut(const World& world, const std::vector<Vec2>& pts, double margin) {
  const double step = std::max(world.resolution * 5.0, world.robot_radius);
  std::vector<Vec2> fwd = greedy(world, densify(pts, step), margin);
  std::vector<Vec2> back = densify(fwd, step);
  std::reverse(back.begin(), back.end());
  back = greedy(world, back, margin);
  std::reverse(back.begin(), back.end());
  return back;
}

void quiet_ompl() {
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_NONE); });
}

// Position and heading at arc length s of a polyline with cumulative lengths `cum`.
Pose pose_at(const std::vector<Vec2>& path, const std::vector<double>& cum, double s) {
  if (path.size() == 1) return {path[0].x(), path[0].y(), 0.0};
  s = std::clamp(s, 0.0, cum.back());
  std::size_t k = static_cast<std::size_t>(std::upper_bound(cum.begin(), cum.end(), s) - cum.begin());
  k = std::clamp<std::size_t>(k, 1, path.size() - 1);
  // Skip zero-length segments for the heading.
  const Vec2 d = path[k] - path[k - 1];
  const double seg = cum[k] - cum[k - 1];
  const double t = seg > 0.0 ? (s - cum[k - 1]) / seg : 0.0;
  const Vec2 p = path[k - 1] + t * d;
  return {p.x(), p.y(), std::atan2(d.y(), d.x())};
}

}  // namespace

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kNoPath:
      return "no_path";
    case PlanStatus::kTimeout:
      return "planning_timeout";
  }
  return "?";
}

bool path_free(const World& world, const std::vector<Vec2>& path, double clearance) {
  const double margin = clearance < 0.0 ? world.robot_radius : clearance;
  if (path.empty()) return false;
  if (path.size() == 1) return world.free(path[0], margin);
  for (std::size_t i = 1; i < path.size(); ++i)
    if (!segment_free(world, path[i - 1], path[i], margin)) return false;
  return true;
}

PlannedPath plan_path(const World& world, const FreeSpaceGrid& grid, const Vec2& from, const Vec2& to, std::uint64_t seed) {
  const auto t0 = std::chrono::steady_clock::now();
  PlannedPath out;
  auto done = [&](PlanStatus status) {
    out.status = status;
    if (status != PlanStatus::kOk) out.points.clear();
    out.length = length_of(out.points);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  const double margin = grid.clearance();
  if (!world.free(from, margin) || !world.free(to, margin) || !grid.connected(from, to)) return done(PlanStatus::kNoPath);
  if (segment_free(world, from, to, margin)) {
    out.points = {from, to};
    return done(PlanStatus::kOk);
  }
  quiet_ompl();
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, world.lo.x());
  bounds.setLow(1, world.lo.y());
  bounds.setHigh(0, world.hi.x());
  bounds.setHigh(1, world.hi.y());
  space->setBounds(bounds);
  const auto local_seed = static_cast<std::uint_fast32_t>((seed ^ (seed >> 32)) & 0xffffffffu);
  space->setStateSamplerAllocator(
      [local_seed](const ob::StateSpace* s) -> ob::StateSamplerPtr { return std::make_shared<SeededSampler>(s, local_seed); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<DiscValidity>(si, world, margin));
  si->setStateValidityCheckingResolution(world.resolution / space->getMaximumExtent());
  si->setup();
  ob::ScopedState<ob::RealVectorStateSpace> start(space), goal(space);
  start[0] = from.x();
  start[1] = from.y();
  goal[0] = to.x();
  goal[1] = to.y();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal);
  auto planner = std::make_shared<og::RRTConnect>(si);
  // Linear nearest neighbours: GNAT picks pivots from an unseeded generator.
  planner->setNearestNeighbors<ompl::NearestNeighborsLinear>();
  planner->setProblemDefinition(pdef);
  planner->setup();
  const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(world.planning_seconds));
  if (status != ob::PlannerStatus::EXACT_SOLUTION || !pdef->hasExactSolution()) return done(PlanStatus::kTimeout);
  auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
  std::vector<Vec2> pts;
  for (const ob::State* s : path->getStates()) pts.push_back(position(s));
  pts.front() = from;
  pts.back() = to;
  out.points = shortcut(world, pts, margin);
  return done(PlanStatus::kOk);
}

// --- SE(2) ----------------------------------------------------------------------------------------

Pose compose(const Pose& a, const Pose& b, Eigen::Matrix3d* ja, Eigen::Matrix3d* jb) {
  const double c = std::cos(a.z()), s = std::sin(a.z());
  if (ja != nullptr) *ja << 1, 0, -s * b.x() - c * b.y(), 0, 1, c * b.x() - s * b.y(), 0, 0, 1;
  if (jb != nullptr) *jb << c, -s, 0, s, c, 0, 0, 0, 1;
  return {a.x() + c * b.x() - s * b.y(), a.y() + s * b.x() + c * b.y(), a.z() + b.z()};
}

Pose inverse(const Pose& a, Eigen::Matrix3d* j) {
  const double c = std::cos(a.z()), s = std::sin(a.z());
  if (j != nullptr) *j << -c, -s, s * a.x() - c * a.y(), s, -c, c * a.x() + s * a.y(), 0, 0, -1;
  return {-c * a.x() - s * a.y(), s * a.x() - c * a.y(), -a.z()};
}

PoseCov camera_covariance(const Pose& relative, const NoiseModel& noise) {
  const double d = std::hypot(relative.x(), relative.y());
  const double b = std::atan2(relative.y(), relative.x());
  const double sd = noise.camera_range + noise.camera_range_per_m * d;
  Eigen::Matrix3d j;
  j << std::cos(b), -d * std::sin(b), 0, std::sin(b), d * std::cos(b), 0, 0, 0, 1;
  const Eigen::Vector3d var(sd * sd, noise.camera_bearing * noise.camera_bearing, noise.camera_heading * noise.camera_heading);
  return j * var.asDiagonal() * j.transpose();
}

PoseCov laser_covariance(const NoiseModel& noise) {
  const double p = noise.laser_position * noise.laser_position;
  return Eigen::Vector3d(p, p, noise.laser_heading * noise.laser_heading).asDiagonal();
}

double guided_position_error(const Pose& guide, const Pose& robot, bool guide_observes, const NoiseModel& noise) {
  const PoseCov guide_cov = laser_covariance(noise);
  Eigen::Matrix3d j1, j2;
  PoseCov cov;
  if (guide_observes) {
    // PS5 on the guide: robot = guide (+) z, z the robot seen in the guide's frame.
    const Pose z = compose(inverse(guide), robot);
    compose(guide, z, &j1, &j2);
    cov = j1 * guide_cov * j1.transpose() + j2 * camera_covariance(z, noise) * j2.transpose();
  } else {
    // PS4 on the robot: robot = guide (+) z^-1, z the guide seen in the robot's frame.
    const Pose z = compose(inverse(robot), guide);
    Eigen::Matrix3d ji;
    const Pose zi = inverse(z, &ji);
    compose(guide, zi, &j1, &j2);
    const Eigen::Matrix3d jz = j2 * ji;
    cov = j1 * guide_cov * j1.transpose() + jz * camera_covariance(z, noise) * jz.transpose();
  }
  return std::sqrt(std::max(0.0, cov(0, 0) + cov(1, 1)));
}

// --- convoy ----------------------------------------------------------------------------------------

ConvoyCheck check_convoy(const World& world, const std::vector<Vec2>& path, double camera_range, bool guide_observes) {
  return check_follower(world, path, 0.0, length_of(path), world.follow_gap, camera_range, guide_observes);
}

ConvoyCheck check_follower(const World& world, const std::vector<Vec2>& path, double from, double to, double lag, double camera_range,
                           bool guide_observes) {
  ConvoyCheck out;
  if (path.empty()) return out;
  std::vector<double> cum{0.0};
  for (std::size_t i = 1; i < path.size(); ++i) cum.push_back(cum.back() + (path[i] - path[i - 1]).norm());
  const double total = to - from;
  const int steps = std::max(1, static_cast<int>(std::ceil(total / world.resolution)));
  double sum = 0.0;
  for (int k = 0; k <= steps; ++k) {
    const double s = total * static_cast<double>(k) / steps;
    const Pose robot = pose_at(path, cum, from + s);
    const Vec2 rp = robot.head<2>();
    ++out.samples;
    const Pose guide = pose_at(path, cum, from + s + lag);
    const Vec2 gp = guide.head<2>();
    const double d = (gp - rp).norm();
    const int blocked = world.blocking_obstacle(gp, rp);
    if (d > camera_range || blocked >= 0) {
      out.ok = false;
      out.at_length = s;
      out.at = rp;
      out.guide_at = gp;
      out.why = blocked >= 0 ? "line of sight blocked by " + world.obstacles[static_cast<std::size_t>(blocked)].path
                             : "distance " + num(d) + " m > camera range " + num(camera_range) + " m";
      break;
    }
    const double e = guided_position_error(guide, robot, guide_observes, world.noise);
    sum += e;
    out.max_error = std::max(out.max_error, e);
    out.final_error = e;
  }
  out.mean_error = sum / out.samples;
  return out;
}

// --- team ---------------------------------------------------------------------------------------------

Vec2 position_at(const RobotExecution& re, double t) {
  if (re.path.empty()) return re.start;
  if (re.times.size() != re.path.size() || t <= re.times.front()) return re.path.front();
  if (t >= re.times.back()) return re.path.back();
  const auto k = static_cast<std::size_t>(std::upper_bound(re.times.begin(), re.times.end(), t) - re.times.begin());
  const double dt = re.times[k] - re.times[k - 1];
  const double f = dt > 0.0 ? (t - re.times[k - 1]) / dt : 1.0;
  return re.path[k - 1] + f * (re.path[k] - re.path[k - 1]);
}

std::string Execution::reason() const { return problems.empty() ? "" : problems.front().message; }

Execution check_execution(const core::Problem& problem, const core::TeamSolution& solution, const World& world, std::uint64_t seed) {
  const core::Scenario& sc = problem.scenario();
  const int n = problem.size();
  const auto un = static_cast<std::size_t>(n);
  Execution ex;
  ex.robots.resize(un);
  for (std::size_t r = 0; r < un; ++r) {
    ex.robots[r].start = world.start[r];
    ex.robots[r].goal = world.goal[r];
    ex.robots[r].path = {world.start[r]};
    ex.robots[r].times = {0.0};
  }
  auto add_problem = [&](ExecutionProblem p) {
    ex.executable = false;
    ex.problems.push_back(std::move(p));
  };
  const core::Evaluation eval = core::evaluate(problem, solution);
  if (!eval.valid || solution.robots.size() != un || world.start.size() != un) {
    add_problem({"invalid_solution", core::kNoRobot, core::kNoRobot, std::nullopt, std::nullopt,
                 "the solution is not valid (core's validator rejects it); nothing to execute"});
    return ex;
  }
  auto id = [&](core::RobotIdx r) { return sc.team[static_cast<std::size_t>(r)].id; };

  // Who guides whom: a receipt of relational information where a camera schema is involved, on
  // the provider's side (its dedicated schemas) or on the receiver's (its own activations).
  const core::SensorId camera = sc.find_sensor(world.camera_sensor);
  auto uses_camera = [&](core::SchemaId s) {
    const auto& sensors = sc.schemas[static_cast<std::size_t>(s)].sensors;
    return camera >= 0 && std::find(sensors.begin(), sensors.end(), camera) != sensors.end();
  };
  std::vector<std::set<core::RobotIdx>> guides_of(un);
  std::vector<bool> guide_observes(un, true);
  for (std::size_t r = 0; r < un; ++r) {
    const auto& a = solution.robots[r];
    if (!a) {
      ex.robots[r].role = "failed";
      ex.robots[r].localization = "none";
      continue;
    }
    const bool own_camera = std::any_of(a->activate.begin(), a->activate.end(), uses_camera);
    for (const core::Receipt& rc : a->receive) {
      const auto& info = sc.information;
      if (!info[static_cast<std::size_t>(rc.item.info)].relational && !info[static_cast<std::size_t>(rc.item.sent)].relational) continue;
      const auto p = static_cast<std::size_t>(rc.from);
      const int own = solution.robots[p] ? core::find_potential(problem, rc.from, *solution.robots[p]) : -1;
      const int item = problem.find_item(rc.item);
      bool provider_camera = false;
      if (item >= 0) {
        const auto& service = problem.service(rc.from, own, item);
        provider_camera = service && std::any_of(service->dedicated.begin(), service->dedicated.end(), uses_camera);
      }
      if (!provider_camera && !own_camera) continue;  // information only, no geometry
      guides_of[r].insert(rc.from);
      guide_observes[r] = provider_camera;
    }
  }
  std::vector<std::vector<core::RobotIdx>> guided(un);
  for (std::size_t r = 0; r < un; ++r) {
    if (guides_of[r].size() > 1) {
      add_problem({"unsupported", static_cast<core::RobotIdx>(r), *guides_of[r].begin(), world.start[r], 0.0,
                   id(static_cast<core::RobotIdx>(r)) + " needs " + std::to_string(guides_of[r].size()) +
                       " guides at once (one convoy per robot is modelled)"});
      continue;
    }
    if (guides_of[r].empty()) continue;
    const core::RobotIdx g = *guides_of[r].begin();
    guided[static_cast<std::size_t>(g)].push_back(static_cast<core::RobotIdx>(r));
    ex.robots[r].role = "guided";
    ex.robots[r].guided_by = g;
    ex.robots[r].localization = guide_observes[r] ? "guide's camera" : "own camera";
  }

  const FreeSpaceGrid grid(world);
  auto plan_on = [&](const FreeSpaceGrid& g, core::RobotIdx who, int query, const Vec2& from, const Vec2& to) {
    PlannedPath p = plan_path(world, g, from, to,
                              core::derive_seed(seed, {kPlanStream, static_cast<std::uint64_t>(who), static_cast<std::uint64_t>(query)}));
    ex.planning_seconds += p.seconds;
    ++ex.queries;
    return p;
  };
  auto plan = [&](core::RobotIdx who, int query, const Vec2& from, const Vec2& to) { return plan_on(grid, who, query, from, to); };
  // A convoy leg keeps half the longest lag in the line as clearance where the map allows it (the
  // line of sight then holds, as for one robot at follow_gap), else the robot radius (and the
  // convoy check finds where the guide is lost).
  std::map<double, FreeSpaceGrid> convoy_grids;
  auto plan_convoy = [&](core::RobotIdx who, int query, double lag, const Vec2& from, const Vec2& to) {
    const double clearance = std::max(world.robot_radius, lag / 2.0);
    auto it = convoy_grids.find(clearance);
    if (it == convoy_grids.end()) it = convoy_grids.emplace(clearance, FreeSpaceGrid(world, clearance)).first;
    PlannedPath p = plan_on(it->second, who, query, from, to);
    return p.status == PlanStatus::kOk || clearance <= world.robot_radius ? p : plan_on(grid, who, query, from, to);
  };
  const int capacity = world.help == "sequential" ? 1 : std::max(1, sc.parameters.max_to_help);
  auto plan_problem = [&](const PlannedPath& p, core::RobotIdx who, core::RobotIdx partner, const Vec2& from, const Vec2& to, double t,
                          const std::string& what) {
    std::string m = what + ": ";
    if (p.status == PlanStatus::kNoPath)
      m +=
          "no path from " + pt(from) + " to " + pt(to) + " (not connected in the free space, grid cell " + num(grid.cell(), 1000.0) + " m)";
    else
      m += "no path from " + pt(from) + " to " + pt(to) + " found within the planning limit of " + num(world.planning_seconds, 1000.0) +
           " s (world.planning_seconds)";
    add_problem({to_string(p.status), who, partner, from, t, m});
  };
  const double v = world.speed;
  // The robot stays where it is until t.
  auto wait_until = [](RobotExecution& re, double t) {
    if (t <= re.times.back()) return;
    re.path.push_back(re.path.back());
    re.times.push_back(t);
  };
  // A leg driven at speed from time t0.
  auto append = [&](RobotExecution& re, const std::vector<Vec2>& pts, const char* kind, double t0) {
    wait_until(re, t0);
    re.legs.push_back(static_cast<int>(re.path.size()) - 1);
    re.leg_kinds.emplace_back(kind);
    double s = 0.0;
    for (std::size_t i = 1; i < pts.size(); ++i) {
      s += (pts[i] - pts[i - 1]).norm();
      re.path.push_back(pts[i]);
      re.times.push_back(t0 + s / v);
    }
    re.path_length += s;
  };

  for (std::size_t r = 0; r < un; ++r) {
    RobotExecution& re = ex.robots[r];
    const auto ri = static_cast<core::RobotIdx>(r);
    if (re.role == "failed" && guided[r].empty()) continue;
    if (re.role == "guided") continue;  // driven by its guide's loop
    if (re.localization.empty()) re.localization = "own sensors";
    if (!guided[r].empty()) {
      if (solution.robots[r]) re.role = "guide";
      if (!solution.robots[r]) {
        add_problem({"unsupported", guided[r].front(), ri, world.start[r], 0.0,
                     id(ri) + " has no solution of its own (no motor schema runs) and cannot drive to guide " + id(guided[r].front())});
        continue;
      }
    }
    // Batches of up to `capacity` robots, picked nearest first; a batch is one convoy: the guide
    // picks its robots up in turn (each falls in at the back of the line, slot i at i * follow_gap
    // behind the guide on its path), then drops them at their goals, nearest goal first, and
    // waits at the last one until every robot of the batch has arrived.
    // At most k at once: when a robot of a line would lose sight of its guide, this guide's robots
    // are taken one after another instead (the same legs and seeds as sequential help).
    Vec2 pos = world.start[r];
    double t = 0.0;
    auto serve = [&](int cap) {
      pos = world.start[r];
      t = 0.0;
      std::vector<core::RobotIdx> todo = guided[r];
      int query = 1;
      while (!todo.empty()) {
        std::vector<core::RobotIdx> batch;
        Vec2 from = pos;
        while (static_cast<int>(batch.size()) < cap && !todo.empty()) {
          auto next = std::min_element(todo.begin(), todo.end(), [&](core::RobotIdx a, core::RobotIdx b) {
            const double da = (world.start[static_cast<std::size_t>(a)] - from).norm();
            const double db = (world.start[static_cast<std::size_t>(b)] - from).norm();
            return da < db || (da == db && a < b);
          });
          const core::RobotIdx g = *next;
          todo.erase(next);
          const auto gi = static_cast<std::size_t>(g);
          re.guides.push_back(g);
          if (!ex.robots[gi].guides.empty() || !guided[gi].empty()) {
            add_problem({"unsupported", g, ri, world.start[gi], t,
                         id(g) + " is guided by " + id(ri) + " and guides others itself (relayed guidance is not modelled)"});
            continue;
          }
          batch.push_back(g);
          from = world.start[gi];
        }
        if (batch.empty()) continue;
        // The guide's path in this batch, with arc lengths; it drives without stopping until the
        // last drop, so it is at arc a at t + a / v.
        std::vector<Vec2> tour{pos};
        std::vector<double> cum{0.0};
        struct Follower {
          core::RobotIdx robot;
          double lag;                       // m of the guide's path behind it
          std::size_t join = 0;             // index in `tour` of its start
          std::optional<std::size_t> drop;  // index in `tour` of its goal, once delivered
        };
        std::vector<Follower> line;
        double lag_max = 0.0;  // the longest lag in the line now
        auto drive = [&](const std::vector<Vec2>& pts) {
          for (std::size_t i = 1; i < pts.size(); ++i) {
            cum.push_back(cum.back() + (pts[i] - pts[i - 1]).norm());
            tour.push_back(pts[i]);
          }
        };
        for (const core::RobotIdx g : batch) {
          const auto gi = static_cast<std::size_t>(g);
          const bool towing = !line.empty();
          const PlannedPath leg =
              towing ? plan_convoy(ri, query++, lag_max, tour.back(), world.start[gi]) : plan(ri, query++, tour.back(), world.start[gi]);
          if (leg.status != PlanStatus::kOk) {
            plan_problem(leg, ri, g, tour.back(), world.start[gi], t + cum.back() / v, id(ri) + " cannot reach " + id(g));
            continue;
          }
          append(re, leg.points, towing ? "convoy" : "approach", t + cum.back() / v);
          drive(leg.points);
          const double lag = world.follow_gap * static_cast<double>(line.size() + 1);
          line.push_back({g, lag, tour.size() - 1, std::nullopt});
          lag_max = std::max(lag_max, lag);
        }
        std::vector<std::size_t> aboard;
        for (std::size_t f = 0; f < line.size(); ++f) aboard.push_back(f);
        while (!aboard.empty()) {
          auto next = std::min_element(aboard.begin(), aboard.end(), [&](std::size_t a, std::size_t b) {
            const double da = (world.goal[static_cast<std::size_t>(line[a].robot)] - tour.back()).norm();
            const double db = (world.goal[static_cast<std::size_t>(line[b].robot)] - tour.back()).norm();
            return da < db || (da == db && line[a].robot < line[b].robot);
          });
          Follower& f = line[*next];
          aboard.erase(next);
          const auto gi = static_cast<std::size_t>(f.robot);
          const PlannedPath leg = plan_convoy(f.robot, 0, lag_max, tour.back(), world.goal[gi]);
          if (leg.status != PlanStatus::kOk) {
            plan_problem(leg, f.robot, ri, tour.back(), world.goal[gi], t + cum.back() / v, id(f.robot) + " (guided by " + id(ri) + ")");
          } else {
            append(re, leg.points, "convoy", t + cum.back() / v);
            drive(leg.points);
            f.drop = tour.size() - 1;
          }
          lag_max = 0.0;
          for (std::size_t k : aboard) lag_max = std::max(lag_max, line[k].lag);
        }
        // Each delivered robot replays the guide's motion `lag / v` later, from its start to its goal.
        double batch_end = t + cum.back() / v;
        for (const Follower& f : line) {
          if (!f.drop) continue;
          const auto gi = static_cast<std::size_t>(f.robot);
          RobotExecution& ge = ex.robots[gi];
          const double delay = f.lag / v;
          const double meet = t + cum[f.join] / v;
          const std::vector<Vec2> own(tour.begin() + static_cast<std::ptrdiff_t>(f.join),
                                      tour.begin() + static_cast<std::ptrdiff_t>(*f.drop) + 1);
          append(ge, own, "convoy", meet + delay);
          const double end = t + cum[*f.drop] / v + delay;
          batch_end = std::max(batch_end, end);
          const double range = world.camera_ranges[guide_observes[gi] ? r : gi];
          const ConvoyCheck cc = check_follower(world, tour, cum[f.join], cum[*f.drop], f.lag, range, guide_observes[gi]);
          ex.guidance.push_back({ri, f.robot, guide_observes[gi], range, meet, end, f.lag});
          if (!cc.ok) {
            const double when = meet + delay + cc.at_length / v;
            add_problem({"camera_constraint", f.robot, ri, cc.at, when,
                         id(f.robot) + " loses sight of its guide " + id(ri) + " at " + pt(cc.at) + ", " + num(cc.at_length) +
                             " m along its path, t = " + num(when) + " s: " + cc.why +
                             " (observer: " + (guide_observes[gi] ? id(ri) : id(f.robot)) + ")"});
            continue;
          }
          ge.arrival = end;
          ge.mean_error = cc.mean_error;
          ge.max_error = cc.max_error;
          ge.final_error = cc.final_error;
        }
        wait_until(re, batch_end);  // at the last drop until its robots have arrived
        pos = tour.back();
        t = batch_end;
      }
    };
    const Execution before = ex;
    const std::size_t known = ex.problems.size();
    serve(capacity);
    const bool lost = std::any_of(ex.problems.begin() + static_cast<std::ptrdiff_t>(known), ex.problems.end(),
                                  [](const ExecutionProblem& p) { return p.kind == "camera_constraint"; });
    if (capacity > 1 && lost) {
      const int queries = ex.queries;
      const double seconds = ex.planning_seconds;
      ex = before;
      ex.queries = queries;
      ex.planning_seconds = seconds;
      serve(1);
    }
    // (`re` still names ex.robots[r]: assigning a vector of the same size keeps its storage.)
    const PlannedPath home = plan(ri, 0, pos, world.goal[r]);
    if (home.status != PlanStatus::kOk) {
      plan_problem(home, ri, core::kNoRobot, pos, world.goal[r], t, id(ri));
      continue;
    }
    append(re, home.points, "goal", t);
    re.arrival = t + home.length / v;
  }
  if (ex.executable) {
    double m = 0.0;
    for (const RobotExecution& re : ex.robots)
      if (re.arrival) m = std::max(m, *re.arrival);
    ex.makespan = m;
  }
  return ex;
}

GuidanceTimes::GuidanceTimes(World world, std::uint64_t seed)
    : world_(std::move(world)), seed_(seed), grid_(world_), convoy_grid_(world_, world_.convoy_clearance()) {}

std::optional<double> GuidanceTimes::seconds(core::RobotIdx guide, core::RobotIdx previous, core::RobotIdx robot) {
  ++asked_;
  const auto n = static_cast<core::RobotIdx>(world_.start.size());
  if (guide < 0 || guide >= n || robot < 0 || robot >= n || previous >= n) return std::nullopt;
  if (previous < 0) previous = core::kNoRobot;
  const auto key = std::make_tuple(guide, previous, robot);
  auto it = cache_.find(key);
  if (it == cache_.end()) {
    ++planned_;
    const Vec2 at =
        previous == core::kNoRobot ? world_.start[static_cast<std::size_t>(guide)] : world_.goal[static_cast<std::size_t>(previous)];
    const auto r = static_cast<std::size_t>(robot);
    auto stream = [&](std::uint64_t leg) {
      return core::derive_seed(seed_, {kHelpStream, static_cast<std::uint64_t>(guide), static_cast<std::uint64_t>(previous + 1),
                                       static_cast<std::uint64_t>(robot), leg});
    };
    std::optional<double> out;
    const PlannedPath approach = plan_path(world_, grid_, at, world_.start[r], stream(0));
    if (approach.status == PlanStatus::kOk) {
      PlannedPath route = plan_path(world_, convoy_grid_, world_.start[r], world_.goal[r], stream(1));
      if (route.status != PlanStatus::kOk) route = plan_path(world_, grid_, world_.start[r], world_.goal[r], stream(1));
      if (route.status == PlanStatus::kOk) out = (approach.length + route.length + world_.follow_gap) / world_.speed;
    }
    if (!out) ++unplanned_;
    it = cache_.emplace(key, out).first;
  }
  if (it->second) {
    ++answered_;
    answered_seconds_ += *it->second;
  }
  return it->second;
}

json GuidanceTimes::to_json() const {
  return {{"source", "world"},
          {"asked", asked_},
          {"planned", planned_},
          {"unplanned", unplanned_},
          {"mean_seconds", mean_seconds() ? json(*mean_seconds()) : json(nullptr)}};
}

json Execution::to_json(const core::Scenario& scenario, const World& world, bool with_paths) const {
  auto id = [&](core::RobotIdx r) -> json {
    if (r < 0 || static_cast<std::size_t>(r) >= scenario.team.size()) return nullptr;
    return scenario.team[static_cast<std::size_t>(r)].id;
  };
  auto xy = [](const Vec2& p) { return json::array({p.x(), p.y()}); };
  auto opt = [](const std::optional<double>& d) { return d ? json(*d) : json(nullptr); };
  json probs = json::array();
  for (const ExecutionProblem& p : problems) {
    json e = {{"kind", p.kind}, {"robot", id(p.robot)}, {"partner", id(p.partner)}};
    e["at"] = p.at ? xy(*p.at) : json(nullptr);
    e["time"] = opt(p.time);
    e["message"] = p.message;
    probs.push_back(std::move(e));
  }
  json guid = json::array();
  for (const Guidance& g : guidance)
    guid.push_back({{"guide", id(g.guide)},
                    {"robot", id(g.robot)},
                    {"observer", g.guide_observes ? "guide" : "robot"},
                    {"camera_range", g.camera_range},
                    {"meet", g.meet},
                    {"end", g.end},
                    {"lag", g.lag}});
  json robot_list = json::array();
  for (std::size_t r = 0; r < robots.size(); ++r) {
    const RobotExecution& re = robots[r];
    json guides = json::array();
    for (core::RobotIdx g : re.guides) guides.push_back(id(g));
    json e = {{"id", id(static_cast<core::RobotIdx>(r))},
              {"role", re.role},
              {"localization", re.localization},
              {"guided_by", id(re.guided_by)},
              {"guides", std::move(guides)},
              {"start", xy(re.start)},
              {"goal", xy(re.goal)},
              {"generated_start", r < world.generated_start.size() && world.generated_start[r]},
              {"generated_goal", r < world.generated_goal.size() && world.generated_goal[r]},
              {"arrival", opt(re.arrival)},
              {"path_length", re.path_length}};
    if (re.mean_error) e["position_error"] = {{"mean", *re.mean_error}, {"max", *re.max_error}, {"final", *re.final_error}};
    else e["position_error"] = nullptr;
    if (with_paths) {
      json pts = json::array();
      for (const Vec2& p : re.path) pts.push_back(xy(p));
      e["path"] = std::move(pts);
      e["times"] = re.times;
      e["legs"] = re.legs;
      e["leg_kinds"] = re.leg_kinds;
    }
    robot_list.push_back(std::move(e));
  }
  return {{"executable", executable},
          {"makespan", opt(makespan)},
          {"reason", reason()},
          {"planning_seconds", planning_seconds},
          {"queries", queries},
          {"map", world.map},
          {"problems", std::move(probs)},
          {"guidance", std::move(guid)},
          {"robots", std::move(robot_list)}};
}

}  // namespace asymtre::compare

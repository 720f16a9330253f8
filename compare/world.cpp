#include "asymtre/compare/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <initializer_list>
#include <limits>
#include <string_view>

#include "asymtre/core/random.hpp"
#include "asymtre/core/scenario_io.hpp"

namespace asymtre::compare {

namespace {

using json = nlohmann::json;

// --- paths and typed access (the messages of core/scenario_io.cpp) ---------------------------

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
  throw core::InputError(path + ": " + problem);
}

std::string child(const std::string& path, const std::string& key) { return path + "." + key; }
std::string at(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

std::string shown(const json& j) {
  if (j.is_number_float() && !std::isfinite(j.get<double>())) {
    const double v = j.get<double>();
    return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  }
  std::string s = j.dump(-1, ' ', false, json::error_handler_t::replace);
  return s.size() > 60 ? s.substr(0, 60) + "…" : s;
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return buf;
}

const json& object_at(const json& j, const std::string& path) {
  if (!j.is_object()) fail(path, std::string("expected an object, got ") + j.type_name());
  return j;
}

const json& array_at(const json& j, const std::string& path) {
  if (!j.is_array()) fail(path, std::string("expected an array, got ") + j.type_name());
  return j;
}

void check_keys(const json& obj, const std::string& path, std::initializer_list<std::string_view> allowed) {
  for (auto it = obj.begin(); it != obj.end(); ++it)
    if (std::find(allowed.begin(), allowed.end(), std::string_view(it.key())) == allowed.end())
      fail(child(path, it.key().size() > 60 ? it.key().substr(0, 60) + "…" : it.key()), "unknown key");
}

const json* find_key(const json& obj, const char* key) {
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

// Coordinates and lengths are at most 1e6 m in magnitude: far beyond any map, and small enough
// that squared distances cannot overflow.
constexpr double kMaxCoordinate = 1e6;

double number(const json& j, const std::string& path) {
  if (!j.is_number()) fail(path, std::string("expected a number, got ") + j.type_name());
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(path, "must be a finite number, got " + shown(j));
  if (std::fabs(v) > kMaxCoordinate) fail(path, "must be in [-1e6, 1e6], got " + shown(j));
  return v;
}

// A number in (lo, hi] (open_lo) or [lo, hi].
double number_in(const json& j, const std::string& path, double lo, double hi, bool open_lo) {
  const double v = number(j, path);
  if (v > hi || v < lo || (open_lo && v == lo))
    fail(path, std::string("must be in ") + (open_lo ? "(" : "[") + number_text(lo) + ", " + number_text(hi) +
                   "], got " + shown(j));
  return v;
}

Vec2 point(const json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 2)
    fail(path, "expected [x, y], got " + (j.is_array() ? "an array of " + std::to_string(j.size()) : std::string(j.type_name())));
  return {number(j[0], at(path, 0)), number(j[1], at(path, 1))};
}

std::string pt(const Vec2& p) { return "(" + number_text(p.x()) + ", " + number_text(p.y()) + ")"; }

// --- geometry --------------------------------------------------------------------------------

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Squared distance from p to segment a-b; scalar code: it is the inner loop of every check.
double segment_distance2(double px, double py, const Vec2& a, const Vec2& b) {
  const double abx = b.x() - a.x(), aby = b.y() - a.y();
  const double len2 = abx * abx + aby * aby;
  double t = len2 > 0.0 ? ((px - a.x()) * abx + (py - a.y()) * aby) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double dx = a.x() + t * abx - px, dy = a.y() + t * aby - py;
  return dx * dx + dy * dy;
}

int orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double v = cross(b - a, c - a);
  return v > 0.0 ? 1 : (v < 0.0 ? -1 : 0);
}

bool on_segment(const Vec2& a, const Vec2& b, const Vec2& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= p.y() &&
         p.y() <= std::max(a.y(), b.y());
}

// Closed segments a-b and c-d share a point.
bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const int o1 = orientation(a, b, c), o2 = orientation(a, b, d), o3 = orientation(c, d, a), o4 = orientation(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) || (o3 == 0 && on_segment(c, d, a)) ||
         (o4 == 0 && on_segment(c, d, b));
}

bool inside_polygon(double px, double py, const std::vector<Vec2>& poly) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const double ax = poly[i].x(), ay = poly[i].y(), bx = poly[j].x(), by = poly[j].y();
    if ((ay > py) != (by > py) && px < (bx - ax) * (py - ay) / (by - ay) + ax) in = !in;
  }
  return in;
}
bool inside_polygon(const Vec2& p, const std::vector<Vec2>& poly) { return inside_polygon(p.x(), p.y(), poly); }

void set_box(Obstacle& o) {
  o.lo = o.hi = o.points.front();
  for (const Vec2& p : o.points) {
    o.lo = o.lo.cwiseMin(p);
    o.hi = o.hi.cwiseMax(p);
  }
}

// --- reading ---------------------------------------------------------------------------------

Obstacle read_obstacle(const json& j, const std::string& path) {
  object_at(j, path);
  check_keys(j, path, {"rectangle", "polygon"});
  const json* r = find_key(j, "rectangle");
  const json* p = find_key(j, "polygon");
  if ((r == nullptr) == (p == nullptr)) fail(path, "expected exactly one of \"rectangle\" or \"polygon\"");
  Obstacle o;
  o.path = path;
  if (r != nullptr) {
    const std::string rp = child(path, "rectangle");
    if (!r->is_array() || r->size() != 2) fail(rp, "expected [[x0, y0], [x1, y1]]");
    const Vec2 a = point((*r)[0], at(rp, 0)), b = point((*r)[1], at(rp, 1));
    if (!(a.x() < b.x()) || !(a.y() < b.y())) fail(rp, "corner " + pt(a) + " must be below and left of " + pt(b));
    o.points = {a, {b.x(), a.y()}, b, {a.x(), b.y()}};
  } else {
    const std::string pp = child(path, "polygon");
    array_at(*p, pp);
    if (p->size() < 3) fail(pp, "a polygon needs at least 3 points, got " + std::to_string(p->size()));
    if (p->size() > 10000) fail(pp, "at most 10000 points, got " + std::to_string(p->size()));
    for (std::size_t i = 0; i < p->size(); ++i) o.points.push_back(point((*p)[i], at(pp, i)));
    const std::size_t n = o.points.size();
    double area2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2& a = o.points[i];
      const Vec2& b = o.points[(i + 1) % n];
      if (a == b) fail(at(pp, (i + 1) % n), "repeats the point before it " + pt(a));
      area2 += cross(a, b);
    }
    // Simple polygon: no two non-adjacent edges meet (O(n^2), n is small for maps).
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = i + 1; k < n; ++k) {
        const bool adjacent = k == i + 1 || (i == 0 && k == n - 1);
        const Vec2 &a = o.points[i], &b = o.points[(i + 1) % n], &c = o.points[k], &d = o.points[(k + 1) % n];
        if (adjacent) {
          // Adjacent edges share one vertex; they must not fold back onto each other.
          const Vec2& shared = (k == i + 1) ? b : a;
          const Vec2& u = (k == i + 1) ? a : b;
          const Vec2& v = (k == i + 1) ? d : c;
          if (orientation(shared, u, v) == 0 && (u - shared).dot(v - shared) > 0.0)
            fail(pp, "self-intersecting: edges " + std::to_string(i) + " and " + std::to_string(k) + " overlap");
          continue;
        }
        if (segments_intersect(a, b, c, d))
          fail(pp, "self-intersecting: edges " + std::to_string(i) + " (" + pt(a) + "-" + pt(b) + ") and " +
                       std::to_string(k) + " (" + pt(c) + "-" + pt(d) + ") cross");
      }
    if (std::fabs(area2) < 1e-12) fail(pp, "has zero area");
  }
  set_box(o);
  return o;
}

void read_map(const json& j, const std::string& path, World& w) {
  object_at(j, path);
  check_keys(j, path, {"bounds", "obstacles"});
  const json* b = find_key(j, "bounds");
  if (b == nullptr) fail(child(path, "bounds"), "required key missing");
  const std::string bp = child(path, "bounds");
  if (!b->is_array() || b->size() != 2) fail(bp, "expected [[x0, y0], [x1, y1]]");
  w.lo = point((*b)[0], at(bp, 0));
  w.hi = point((*b)[1], at(bp, 1));
  if (!(w.lo.x() < w.hi.x()) || !(w.lo.y() < w.hi.y())) fail(bp, "corner " + pt(w.lo) + " must be below and left of " + pt(w.hi));
  if ((w.hi - w.lo).maxCoeff() > 1e4) fail(bp, "a map is at most 10000 m wide");
  w.obstacles.clear();
  if (const json* o = find_key(j, "obstacles")) {
    const std::string op = child(path, "obstacles");
    array_at(*o, op);
    if (o->size() > 10000) fail(op, "at most 10000 obstacles, got " + std::to_string(o->size()));
    for (std::size_t i = 0; i < o->size(); ++i) w.obstacles.push_back(read_obstacle((*o)[i], at(op, i)));
  }
}

void read_noise(const json& j, const std::string& path, NoiseModel& n) {
  object_at(j, path);
  check_keys(j, path, {"laser_position", "laser_heading", "camera_range", "camera_range_per_m", "camera_bearing", "camera_heading"});
  auto get = [&](const char* key, double& v) {
    if (const json* x = find_key(j, key)) v = number_in(*x, child(path, key), 0.0, 10.0, false);
  };
  get("laser_position", n.laser_position);
  get("laser_heading", n.laser_heading);
  get("camera_range", n.camera_range);
  get("camera_range_per_m", n.camera_range_per_m);
  get("camera_bearing", n.camera_bearing);
  get("camera_heading", n.camera_heading);
}

// Where a point cannot hold a robot, said with the obstacle's path.
std::string why_not_free(const World& w, const Vec2& p) {
  if (p.x() < w.lo.x() || p.y() < w.lo.y() || p.x() > w.hi.x() || p.y() > w.hi.y())
    return "point " + pt(p) + " is out of the map bounds " + pt(w.lo) + "-" + pt(w.hi);
  if (const int o = w.obstacle_at(p); o >= 0)
    return "point " + pt(p) + " is inside the obstacle " + w.obstacles[static_cast<std::size_t>(o)].path;
  return "point " + pt(p) + " is closer than the robot radius " + number_text(w.robot_radius) +
         " m to an obstacle or the map edge (clearance " + number_text(std::round(w.clearance(p) * 1000) / 1000) + " m)";
}

}  // namespace

const nlohmann::json& default_map_json() {
  static const json map = json::parse(R"json({
    "bounds": [[0, 0], [20, 20]],
    "obstacles": [
      {"rectangle": [[6.5, 2], [8, 6]]},
      {"rectangle": [[2, 6], [4, 8]]},
      {"rectangle": [[10.5, 3], [12, 12]]},
      {"rectangle": [[4, 11], [9, 13]]},
      {"rectangle": [[13, 14], [18, 15.5]]},
      {"polygon": [[14, 4], [17, 5], [15, 8]]},
      {"polygon": [[1.5, 15], [4, 14], [3, 18]]},
      {"rectangle": [[7.5, 16], [9, 19]]}
    ]
  })json");
  return map;
}

double World::clearance(const Vec2& p) const {
  const double px = p.x(), py = p.y();
  const double edge = std::min({px - lo.x(), py - lo.y(), hi.x() - px, hi.y() - py});
  if (edge <= 0.0) return edge;
  double d2 = edge * edge;
  for (const Obstacle& o : obstacles) {
    // Boxes farther than the nearest so far cannot be nearer.
    const double bx = std::max({o.lo.x() - px, px - o.hi.x(), 0.0}), by = std::max({o.lo.y() - py, py - o.hi.y(), 0.0});
    if (bx * bx + by * by >= d2) continue;
    if (bx == 0.0 && by == 0.0 && inside_polygon(px, py, o.points)) return 0.0;
    const std::size_t n = o.points.size();
    for (std::size_t i = 0; i < n; ++i) d2 = std::min(d2, segment_distance2(px, py, o.points[i], o.points[i + 1 == n ? 0 : i + 1]));
  }
  return std::sqrt(d2);
}

int World::obstacle_at(const Vec2& p) const {
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    if ((p.array() >= o.lo.array()).all() && (p.array() <= o.hi.array()).all() && inside_polygon(p, o.points))
      return static_cast<int>(i);
  }
  return -1;
}

int World::blocking_obstacle(const Vec2& a, const Vec2& b) const {
  const Vec2 slo = a.cwiseMin(b), shi = a.cwiseMax(b);
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    if ((shi.array() < o.lo.array()).any() || (slo.array() > o.hi.array()).any()) continue;
    // A segment inside an obstacle touches no edge: test an end point too.
    if (inside_polygon(a, o.points)) return static_cast<int>(i);
    for (std::size_t k = 0; k < o.points.size(); ++k)
      if (segments_intersect(a, b, o.points[k], o.points[(k + 1) % o.points.size()])) return static_cast<int>(i);
  }
  return -1;
}

World read_world(const core::Scenario& scenario, std::uint64_t seed) {
  World w;
  const json empty = json::object();
  const json& j = scenario.world ? object_at(*scenario.world, "world") : empty;
  const std::string p = "world";
  check_keys(j, p, {"map", "robot_radius", "speed", "camera_range", "camera_ranges", "follow_gap", "resolution",
                    "planning_seconds", "camera_sensor", "help", "noise"});
  const json* m = find_key(j, "map");
  if (m == nullptr || (m->is_string() && m->get<std::string>() == "default")) {
    read_map(default_map_json(), "(default map)", w);
    w.map = "default";
  } else if (m->is_string()) {
    fail(child(p, "map"), "unknown map " + shown(*m) + " (known: \"default\"; or an object {bounds, obstacles})");
  } else {
    read_map(*m, child(p, "map"), w);
    w.map = "inline";
  }
  if (const json* v = find_key(j, "robot_radius")) w.robot_radius = number_in(*v, child(p, "robot_radius"), 0.0, 100.0, true);
  if (const json* v = find_key(j, "speed")) w.speed = number_in(*v, child(p, "speed"), 0.0, 100.0, true);
  if (const json* v = find_key(j, "camera_range")) w.camera_range = number_in(*v, child(p, "camera_range"), 0.0, 1e4, true);
  if (const json* v = find_key(j, "follow_gap")) w.follow_gap = number_in(*v, child(p, "follow_gap"), 0.0, 1e4, true);
  if (const json* v = find_key(j, "resolution")) w.resolution = number_in(*v, child(p, "resolution"), 1e-3, 10.0, false);
  if (const json* v = find_key(j, "planning_seconds"))
    w.planning_seconds = number_in(*v, child(p, "planning_seconds"), 0.0, 60.0, true);
  if (const json* v = find_key(j, "camera_sensor")) {
    if (!v->is_string() || v->get<std::string>().empty()) fail(child(p, "camera_sensor"), "expected a sensor name");
    w.camera_sensor = v->get<std::string>();
  }
  if (const json* v = find_key(j, "help")) {
    if (!v->is_string() || (v->get<std::string>() != "simultaneous" && v->get<std::string>() != "sequential"))
      fail(child(p, "help"), "expected \"simultaneous\" (a guide leads up to k robots at once) or \"sequential\" (one after another), got " +
                                 shown(*v));
    w.help = v->get<std::string>();
  }
  if (const json* v = find_key(j, "noise")) read_noise(*v, child(p, "noise"), w.noise);
  const std::size_t n = scenario.team.size();
  w.camera_ranges.assign(n, w.camera_range);
  if (const json* v = find_key(j, "camera_ranges")) {
    const std::string cp = child(p, "camera_ranges");
    object_at(*v, cp);
    for (auto it = v->begin(); it != v->end(); ++it) {
      const core::RobotIdx r = scenario.find_robot(it.key());
      if (r < 0) fail(child(cp, it.key()), "unknown robot " + json(it.key()).dump(-1, ' ', false, json::error_handler_t::replace));
      w.camera_ranges[static_cast<std::size_t>(r)] = number_in(it.value(), child(cp, it.key()), 0.0, 1e4, true);
    }
  }
  if (w.follow_gap < 2.0 * w.robot_radius)
    fail(child(p, "follow_gap"), "must be at least the robot diameter " + number_text(2.0 * w.robot_radius) + " m, got " +
                                     number_text(w.follow_gap));
  if ((w.hi - w.lo).minCoeff() < 2.0 * w.robot_radius) fail(child(p, "robot_radius"), "robots do not fit in the map");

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
    fail(at("team", r) + (which == 0 ? ".start" : ".goal"), "no free point found in 10000 draws (the map has too little free space)");
  };
  for (std::size_t r = 0; r < n; ++r) {
    const core::Robot& robot = scenario.team[r];
    const std::string rp = at("team", r);
    if (robot.start) {
      w.start[r] = {robot.start->first, robot.start->second};
      if (!w.free(w.start[r])) fail(rp + ".start", why_not_free(w, w.start[r]));
    } else {
      w.start[r] = draw(r, 0, nullptr);
      w.generated_start[r] = true;
    }
    if (robot.goal) {
      w.goal[r] = {robot.goal->first, robot.goal->second};
      if (!w.free(w.goal[r])) fail(rp + ".goal", why_not_free(w, w.goal[r]));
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
    for (int x = 0; x < nx_; ++x) free[static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(x)] = world.free(centre(x, y), clearance_);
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

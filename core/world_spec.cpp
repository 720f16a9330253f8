#include "asymtre/core/world_spec.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "asymtre/core/json_read.hpp"
#include "asymtre/core/model.hpp"
#include "asymtre/core/scenario_io.hpp"

namespace asymtre::core {

namespace {

using namespace json_read;

// Values in messages are cut after 60 characters (a map can be large).
std::string cut(const json& j) { return shown(j, 60); }

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return buf;
}

// Coordinates and lengths are at most 1e6 m in magnitude: far beyond any map, and small enough
// that squared distances cannot overflow.
constexpr double kMaxCoordinate = 1e6;

double number(const json& j, const std::string& path) {
  if (!j.is_number()) fail(path, std::string("expected a number, got ") + j.type_name());
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(path, "must be a finite number, got " + cut(j));
  if (std::fabs(v) > kMaxCoordinate) fail(path, "must be in [-1e6, 1e6], got " + cut(j));
  return v;
}

// A number in (lo, hi] (open_lo) or [lo, hi].
double number_in(const json& j, const std::string& path, double lo, double hi, bool open_lo) {
  const double v = number(j, path);
  if (v > hi || v < lo || (open_lo && v == lo))
    fail(path, std::string("must be in ") + (open_lo ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + "], got " + cut(j));
  return v;
}

Vec2 point(const json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 2)
    fail(path, "expected [x, y], got " + (j.is_array() ? "an array of " + std::to_string(j.size()) : std::string(j.type_name())));
  return {number(j[0], at_index(path, 0)), number(j[1], at_index(path, 1))};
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
  expect_object(j, path);
  check_keys(j, path, {"rectangle", "polygon"});
  const json* r = find_key(j, "rectangle");
  const json* p = find_key(j, "polygon");
  if ((r == nullptr) == (p == nullptr)) fail(path, "expected exactly one of \"rectangle\" or \"polygon\"");
  Obstacle o;
  o.path = path;
  if (r != nullptr) {
    const std::string rp = child(path, "rectangle");
    if (!r->is_array() || r->size() != 2) fail(rp, "expected [[x0, y0], [x1, y1]]");
    const Vec2 a = point((*r)[0], at_index(rp, 0)), b = point((*r)[1], at_index(rp, 1));
    if (!(a.x() < b.x()) || !(a.y() < b.y())) fail(rp, "corner " + pt(a) + " must be below and left of " + pt(b));
    o.points = {a, {b.x(), a.y()}, b, {a.x(), b.y()}};
  } else {
    const std::string pp = child(path, "polygon");
    expect_array(*p, pp);
    if (p->size() < 3) fail(pp, "a polygon needs at least 3 points, got " + std::to_string(p->size()));
    if (p->size() > 10000) fail(pp, "at most 10000 points, got " + std::to_string(p->size()));
    for (std::size_t i = 0; i < p->size(); ++i) o.points.push_back(point((*p)[i], at_index(pp, i)));
    const std::size_t n = o.points.size();
    double area2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2& a = o.points[i];
      const Vec2& b = o.points[(i + 1) % n];
      if (a == b) fail(at_index(pp, (i + 1) % n), "repeats the point before it " + pt(a));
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
          fail(pp, "self-intersecting: edges " + std::to_string(i) + " (" + pt(a) + "-" + pt(b) + ") and " + std::to_string(k) + " (" +
                       pt(c) + "-" + pt(d) + ") cross");
      }
    if (std::fabs(area2) < 1e-12) fail(pp, "has zero area");
  }
  set_box(o);
  return o;
}

void read_map(const json& j, const std::string& path, WorldSpec& w) {
  expect_object(j, path);
  check_keys(j, path, {"bounds", "obstacles"});
  const json* b = find_key(j, "bounds");
  if (b == nullptr) fail(child(path, "bounds"), "required key missing");
  const std::string bp = child(path, "bounds");
  if (!b->is_array() || b->size() != 2) fail(bp, "expected [[x0, y0], [x1, y1]]");
  w.lo = point((*b)[0], at_index(bp, 0));
  w.hi = point((*b)[1], at_index(bp, 1));
  if (!(w.lo.x() < w.hi.x()) || !(w.lo.y() < w.hi.y())) fail(bp, "corner " + pt(w.lo) + " must be below and left of " + pt(w.hi));
  if ((w.hi - w.lo).maxCoeff() > 1e4) fail(bp, "a map is at most 10000 m wide");
  w.obstacles.clear();
  if (const json* o = find_key(j, "obstacles")) {
    const std::string op = child(path, "obstacles");
    expect_array(*o, op);
    if (o->size() > 10000) fail(op, "at most 10000 obstacles, got " + std::to_string(o->size()));
    for (std::size_t i = 0; i < o->size(); ++i) w.obstacles.push_back(read_obstacle((*o)[i], at_index(op, i)));
  }
}

void read_noise(const json& j, const std::string& path, NoiseModel& n) {
  expect_object(j, path);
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

double WorldSpec::clearance(const Vec2& p) const {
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

int WorldSpec::obstacle_at(const Vec2& p) const {
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    if ((p.array() >= o.lo.array()).all() && (p.array() <= o.hi.array()).all() && inside_polygon(p, o.points)) return static_cast<int>(i);
  }
  return -1;
}

int WorldSpec::blocking_obstacle(const Vec2& a, const Vec2& b) const {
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

const WorldSpec& default_world() {
  static const WorldSpec world = [] {
    WorldSpec w;
    read_map(default_map_json(), "(default map)", w);
    return w;
  }();
  return world;
}

double WorldSpec::camera_range_for(RobotIdx r) const {
  const auto it = camera_range_of.find(r);
  return it == camera_range_of.end() ? camera_range : it->second;
}

std::string WorldSpec::why_not_free(const Vec2& p) const {
  if (free(p)) return "";
  if (p.x() < lo.x() || p.y() < lo.y() || p.x() > hi.x() || p.y() > hi.y())
    return "point " + pt(p) + " is out of the map bounds " + pt(lo) + "-" + pt(hi);
  if (const int o = obstacle_at(p); o >= 0)
    return "point " + pt(p) + " is inside the obstacle " + obstacles[static_cast<std::size_t>(o)].path;
  return "point " + pt(p) + " is closer than the robot radius " + number_text(robot_radius) +
         " m to an obstacle or the map edge (clearance " + number_text(std::round(clearance(p) * 1000) / 1000) + " m)";
}

bool operator==(const WorldSection& a, const WorldSection& b) {
  if (!a || !b) return !a && !b;
  return *a == *b;
}

WorldSpec read_world_spec(const json& j, const Scenario& scenario) {
  const std::string p = "world";
  expect_object(j, p);
  check_keys(j, p,
             {"map", "robot_radius", "speed", "camera_range", "camera_ranges", "follow_gap", "resolution", "planning_seconds",
              "camera_sensor", "help", "noise"});
  WorldSpec w;
  const json* m = find_key(j, "map");
  if (m == nullptr || (m->is_string() && m->get<std::string>() == "default")) {
    w = default_world();
  } else if (m->is_string()) {
    fail(child(p, "map"), "unknown map " + cut(*m) + " (known: \"default\"; or an object {bounds, obstacles})");
  } else {
    read_map(*m, child(p, "map"), w);
    w.map = "inline";
  }
  if (const json* v = find_key(j, "robot_radius")) w.robot_radius = number_in(*v, child(p, "robot_radius"), 0.0, 100.0, true);
  if (const json* v = find_key(j, "speed")) w.speed = number_in(*v, child(p, "speed"), 0.0, 100.0, true);
  if (const json* v = find_key(j, "camera_range")) w.camera_range = number_in(*v, child(p, "camera_range"), 0.0, 1e4, true);
  if (const json* v = find_key(j, "follow_gap")) w.follow_gap = number_in(*v, child(p, "follow_gap"), 0.0, 1e4, true);
  if (const json* v = find_key(j, "resolution")) w.resolution = number_in(*v, child(p, "resolution"), 1e-3, 10.0, false);
  if (const json* v = find_key(j, "planning_seconds")) w.planning_seconds = number_in(*v, child(p, "planning_seconds"), 0.0, 60.0, true);
  if (const json* v = find_key(j, "camera_sensor")) {
    if (!v->is_string() || v->get<std::string>().empty()) fail(child(p, "camera_sensor"), "expected a sensor name");
    w.camera_sensor = v->get<std::string>();
  }
  if (const json* v = find_key(j, "help")) {
    if (!v->is_string() || (v->get<std::string>() != "simultaneous" && v->get<std::string>() != "sequential"))
      fail(child(p, "help"),
           "expected \"simultaneous\" (a guide leads up to k robots at once) or \"sequential\" (one after another), got " + cut(*v));
    w.help = v->get<std::string>();
  }
  if (const json* v = find_key(j, "noise")) read_noise(*v, child(p, "noise"), w.noise);
  if (const json* v = find_key(j, "camera_ranges")) {
    const std::string cp = child(p, "camera_ranges");
    expect_object(*v, cp);
    for (auto it = v->begin(); it != v->end(); ++it) {
      const RobotIdx r = scenario.find_robot(it.key());
      if (r < 0) fail(child(cp, it.key()), "unknown robot " + quote(it.key()));
      w.camera_range_of[r] = number_in(it.value(), child(cp, it.key()), 0.0, 1e4, true);
    }
  }
  // Derived constraints: a guide must keep a gap a robot fits in, and a robot must fit the map.
  if (w.follow_gap < 2.0 * w.robot_radius)
    fail(child(p, "follow_gap"),
         "must be at least the robot diameter " + number_text(2.0 * w.robot_radius) + " m, got " + number_text(w.follow_gap));
  if ((w.hi - w.lo).minCoeff() < 2.0 * w.robot_radius) fail(child(p, "robot_radius"), "robots do not fit in the map");
  check_positions(w, scenario);
  return w;
}

WorldSection world_section(const json& j, const Scenario& scenario) {
  return WorldSection(std::make_shared<const WorldSpec>(read_world_spec(j, scenario)));
}

void check_positions(const WorldSpec& w, const Scenario& scenario) {
  for (std::size_t r = 0; r < scenario.team.size(); ++r) {
    const Robot& robot = scenario.team[r];
    const std::string rp = at_index("team", r);
    if (robot.start)
      if (const std::string why = w.why_not_free({robot.start->first, robot.start->second}); !why.empty()) fail(rp + ".start", why);
    if (robot.goal)
      if (const std::string why = w.why_not_free({robot.goal->first, robot.goal->second}); !why.empty()) fail(rp + ".goal", why);
  }
}

json to_json(const WorldSpec& w, const Scenario& scenario) {
  auto xy = [](const Vec2& v) { return json::array({v.x(), v.y()}); };
  json j = json::object();
  if (w.map == "default") {
    j["map"] = "default";
  } else {
    json obstacles = json::array();
    for (const Obstacle& o : w.obstacles) {
      json poly = json::array();
      for (const Vec2& q : o.points) poly.push_back(xy(q));
      obstacles.push_back({{"polygon", std::move(poly)}});
    }
    j["map"] = {{"bounds", {xy(w.lo), xy(w.hi)}}, {"obstacles", std::move(obstacles)}};
  }
  j["robot_radius"] = w.robot_radius;
  j["speed"] = w.speed;
  j["camera_range"] = w.camera_range;
  if (!w.camera_range_of.empty()) {
    json ranges = json::object();
    for (const auto& [r, range] : w.camera_range_of)
      if (r >= 0 && static_cast<std::size_t>(r) < scenario.team.size()) ranges[scenario.team[static_cast<std::size_t>(r)].id] = range;
    j["camera_ranges"] = std::move(ranges);
  }
  j["follow_gap"] = w.follow_gap;
  j["resolution"] = w.resolution;
  j["planning_seconds"] = w.planning_seconds;
  j["camera_sensor"] = w.camera_sensor;
  j["help"] = w.help;
  const NoiseModel& n = w.noise;
  j["noise"] = {{"laser_position", n.laser_position},         {"laser_heading", n.laser_heading},   {"camera_range", n.camera_range},
                {"camera_range_per_m", n.camera_range_per_m}, {"camera_bearing", n.camera_bearing}, {"camera_heading", n.camera_heading}};
  return j;
}

}  // namespace asymtre::core

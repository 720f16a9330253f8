#include "asymtre/experiments/render_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

#include "asymtre/core/scenario_io.hpp"
#include "asymtre/core/validator.hpp"
#include "asymtre/experiments/durable_write.hpp"
#include "asymtre/experiments/scenario_arg.hpp"

namespace asymtre::experiments {

namespace {

using json = nlohmann::json;
using compare::Vec2;

// --- one drawing, two writers -------------------------------------------------------------------

struct Stroke {
  std::string color = "#000000";
  double width = 1.0;  // px
  bool dashed = false;
  double opacity = 1.0;
};

enum class Kind { kPolygon, kLine, kCircle, kSquare, kArrow, kText, kCross };

struct Item {
  Kind kind = Kind::kLine;
  std::vector<Vec2> pts;
  std::string fill;  // "" = none
  Stroke stroke;
  double size = 0.0;  // circle/square: radius / half side, text: font size, cross: half size; all px
  std::string text;
};

struct LegendEntry {
  std::string color;
  Stroke stroke;
  std::string text;
};

struct Drawing {
  Vec2 lo, hi;
  std::string title, subtitle;
  std::vector<Item> items;
  std::vector<LegendEntry> legend;
};

const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22"};
constexpr const char* kBreak = "#d62728";
constexpr const char* kFailed = "#7f7f7f";

// A colour seen through `opacity` on white, so no renderer needs transparency.
std::string on_white(const std::string& hex, double opacity) {
  if (opacity >= 1.0 || hex.size() != 7) return hex;
  std::string out = "#";
  for (int i = 0; i < 3; ++i) {
    const int c = std::stoi(hex.substr(1 + 2 * static_cast<std::size_t>(i), 2), nullptr, 16);
    const int m = static_cast<int>(std::lround(c * opacity + 255.0 * (1.0 - opacity)));
    char buf[3];
    std::snprintf(buf, sizeof buf, "%02x", std::clamp(m, 0, 255));
    out += buf;
  }
  return out;
}

std::string fmt(double v, int decimals = 2) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// Along-path point at the middle of a polyline's length.
Vec2 midpoint(const std::vector<Vec2>& path) {
  double total = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) total += (path[i] - path[i - 1]).norm();
  double left = total / 2.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double seg = (path[i] - path[i - 1]).norm();
    if (seg >= left && seg > 0.0) return path[i - 1] + (path[i] - path[i - 1]) * (left / seg);
    left -= seg;
  }
  return path.front();
}

// Coalitions with more than one robot get colours in order; singletons share the first unused.
struct Colours {
  std::map<int, std::string> of_coalition;
  std::vector<std::string> of_robot;
};
Colours coalition_colours(const core::TeamSolution& solution, const core::Evaluation& eval, std::size_t n) {
  Colours c;
  c.of_robot.assign(n, kFailed);
  for (std::size_t r = 0; r < n; ++r) {
    if (!solution.robots[r] || r >= eval.coalition.size()) continue;
    const int k = eval.coalition[r];
    auto it = c.of_coalition.find(k);
    if (it == c.of_coalition.end()) it = c.of_coalition.emplace(k, kPalette[c.of_coalition.size() % std::size(kPalette)]).first;
    c.of_robot[r] = it->second;
  }
  return c;
}

// The team at one moment: where each robot is on its planned motion, the convoys under way
// (a line guide - guided robot, red where the camera constraint does not hold at that moment),
// robots dead by then (they stop where they died; a robot whose guide died during its convoy
// stops too), what each one is doing.
Drawing build_moment(const core::Problem& problem, const core::TeamSolution& solution, const compare::World& world,
                     const compare::Execution& ex, const std::string& title, int width, const Moment& m) {
  const double px = (world.hi - world.lo).maxCoeff() / width;
  const core::Scenario& sc = problem.scenario();
  const core::Evaluation eval = core::evaluate(problem, solution);
  const std::size_t n = sc.team.size();
  const Colours col = coalition_colours(solution, eval, n);
  auto id = [&](std::size_t r) { return sc.team[r].id; };
  const double t = m.t;
  Drawing d;
  d.lo = world.lo;
  d.hi = world.hi;
  d.title = title;

  // The guidance each guided robot is in, and when its motion stops (its death, or its guide's
  // death during the convoy).
  std::vector<const compare::Guidance*> led(n, nullptr);
  for (const compare::Guidance& g : ex.guidance) led[static_cast<std::size_t>(g.robot)] = &g;
  auto dead = [&](std::size_t r) { return r < m.dead_since.size() && m.dead_since[r].has_value(); };
  std::vector<double> stop(n, std::numeric_limits<double>::infinity());
  std::vector<std::string> stopped_by(n);
  for (std::size_t r = 0; r < n; ++r) {
    if (dead(r)) stop[r] = *m.dead_since[r];
    if (const compare::Guidance* g = led[r]) {
      const auto gi = static_cast<std::size_t>(g->guide);
      if (dead(gi) && *m.dead_since[gi] < g->end && *m.dead_since[gi] < stop[r]) {
        stop[r] = std::max(*m.dead_since[gi], 0.0);
        stopped_by[r] = id(gi);
      }
    }
  }
  std::vector<Vec2> pos(n);
  for (std::size_t r = 0; r < n; ++r) pos[r] = compare::position_at(ex.robots[r], std::min(t, stop[r]));

  d.items.push_back({Kind::kPolygon,
                     {world.lo, {world.hi.x(), world.lo.y()}, world.hi, {world.lo.x(), world.hi.y()}},
                     "#fcfcfc",
                     Stroke{"#000000", 1.5, false, 1.0},
                     0.0,
                     ""});
  for (const compare::Obstacle& o : world.obstacles)
    d.items.push_back({Kind::kPolygon, o.points, "#a0a0a0", Stroke{"#5a5a5a", 1.0, false, 1.0}, 0.0, ""});
  // The whole plan pale and thin, the part driven by t solid.
  for (std::size_t r = 0; r < n; ++r) {
    const compare::RobotExecution& re = ex.robots[r];
    if (re.path.size() < 2) continue;
    d.items.push_back({Kind::kLine, re.path, "", Stroke{col.of_robot[r], 1.5, true, 0.4}, 0.0, ""});
    std::vector<Vec2> done;
    const double until = std::min(t, stop[r]);
    for (std::size_t i = 0; i < re.path.size() && re.times[i] <= until; ++i) done.push_back(re.path[i]);
    done.push_back(pos[r]);
    if (done.size() > 1) d.items.push_back({Kind::kLine, done, "", Stroke{col.of_robot[r], 3.0, false, 1.0}, 0.0, ""});
  }
  for (std::size_t r = 0; r < n; ++r)
    d.items.push_back({Kind::kSquare, {ex.robots[r].goal}, "#ffffff", Stroke{col.of_robot[r], 2.0, false, 1.0}, 6.0, ""});

  // Convoys under way at t.
  std::vector<std::vector<std::string>> leads(n);
  std::vector<std::string> status(n);
  int broken = 0;
  for (const compare::Guidance& g : ex.guidance) {
    const auto gi = static_cast<std::size_t>(g.guide), ri = static_cast<std::size_t>(g.robot);
    if (t < g.meet || t >= g.end || dead(gi) || dead(ri)) continue;
    leads[gi].push_back(id(ri));
    const Vec2 a = pos[gi], b = pos[ri];
    const bool holds = (a - b).norm() <= g.camera_range && world.line_of_sight(a, b);
    broken += holds ? 0 : 1;
    d.items.push_back({Kind::kLine, {a, b}, "", Stroke{holds ? col.of_robot[gi] : kBreak, holds ? 2.5 : 3.0, !holds, 1.0}, 0.0, ""});
    status[ri] = "led by " + id(gi) + " (" + (g.guide_observes ? id(gi) : id(ri)) + "'s camera; convoy " + fmt(g.meet, 1) + "-" +
                 fmt(g.end, 1) + " s)" + (holds ? "" : ": camera constraint broken now");
  }
  std::vector<std::string> dead_ids;
  for (std::size_t r = 0; r < n; ++r) {
    const compare::RobotExecution& re = ex.robots[r];
    if (!solution.robots[r]) status[r] = "no solution: does not move";
    if (dead(r)) {
      status[r] = "dead since " + fmt(*m.dead_since[r], 1) + " s";
      dead_ids.push_back(id(r));
    } else if (!stopped_by[r].empty() && t >= stop[r]) {
      status[r] = stop[r] < led[r]->meet ? "waits: its guide " + stopped_by[r] + " died at " + fmt(stop[r], 1) + " s, before they met"
                                         : "stopped at " + fmt(stop[r], 1) + " s: its guide " + stopped_by[r] + " died during the convoy";
    } else if (!status[r].empty()) {
    } else if (re.arrival && t >= *re.arrival) {
      status[r] = "at its goal (" + fmt(*re.arrival, 1) + " s)";
    } else if (!leads[r].empty()) {
      status[r] = "leads ";
      for (std::size_t i = 0; i < leads[r].size(); ++i) status[r] += (i ? ", " : "") + leads[r][i];
    } else if (led[r]) {
      status[r] = t < led[r]->meet
                      ? "waits for its guide " + id(static_cast<std::size_t>(led[r]->guide)) + " (meets at " + fmt(led[r]->meet, 1) + " s)"
                      : "led by " + id(static_cast<std::size_t>(led[r]->guide));
    } else if (re.times.size() > 1 && t < re.times.back()) {
      // The leg it is on.
      std::string kind = "goal";
      for (std::size_t k = 0; k < re.legs.size(); ++k)
        if (re.times[static_cast<std::size_t>(re.legs[k])] <= t) kind = re.leg_kinds[k];
      status[r] = kind == "approach" ? "drives to the robot it guides next" : "drives to its goal";
    } else {
      status[r] = re.arrival ? "at its goal" : "stays (its plan stops here)";
    }
  }
  for (std::size_t r = 0; r < n; ++r) {
    const bool gone = dead(r) || !solution.robots[r];
    d.items.push_back({Kind::kCircle, {pos[r]}, gone ? kFailed : col.of_robot[r], Stroke{"#000000", 1.0, false, 1.0}, 8.0, ""});
    if (dead(r)) d.items.push_back({Kind::kCross, {pos[r]}, "", Stroke{kBreak, 3.0, false, 1.0}, 9.0, ""});
    d.items.push_back(
        {Kind::kText, {pos[r] + Vec2(10 * px, 8 * px)}, "", Stroke{"#000000", 1.0, false, 1.0}, 14.0, id(r) + (dead(r) ? " (dead)" : "")});
  }

  d.subtitle = "t = " + fmt(t, 1) + " s";
  std::string convoys;
  for (std::size_t r = 0; r < n; ++r) {
    if (leads[r].empty()) continue;
    convoys += (convoys.empty() ? "" : "; ") + id(r) + " leads ";
    for (std::size_t i = 0; i < leads[r].size(); ++i) convoys += (i ? ", " : "") + leads[r][i];
  }
  d.subtitle += convoys.empty() ? ": no convoy under way" : ": " + convoys;
  if (!dead_ids.empty()) {
    d.subtitle += "; dead:";
    for (const std::string& r : dead_ids) d.subtitle += " " + r;
  }
  if (broken > 0) d.subtitle += "; camera constraint broken now";
  d.subtitle += ex.executable ? " (plan: makespan " + fmt(*ex.makespan, 1) + " s)" : " (plan NOT executable: " + ex.reason() + ")";

  std::map<int, std::vector<std::string>> members;
  for (std::size_t r = 0; r < n; ++r)
    if (solution.robots[r] && r < eval.coalition.size()) members[eval.coalition[r]].push_back(id(r));
  int k = 0;
  for (const auto& [c, ids] : members) {
    std::string txt = "coalition " + std::to_string(++k) + ": ";
    for (std::size_t i = 0; i < ids.size(); ++i) txt += (i ? ", " : "") + ids[i];
    d.legend.push_back({col.of_coalition.at(c), Stroke{col.of_coalition.at(c), 3.0, false, 1.0}, txt});
  }
  d.legend.push_back({"#444444", Stroke{"#444444", 3.0, false, 1.0}, "solid: driven by t; dashed: the rest of the plan"});
  d.legend.push_back({"#444444", Stroke{"#444444", 2.5, false, 1.0}, "line between robots: a convoy under way"});
  d.legend.push_back({kBreak, Stroke{kBreak, 3.0, true, 1.0}, "red: camera constraint broken at t; x: dead"});
  for (std::size_t r = 0; r < n; ++r)
    d.legend.push_back({col.of_robot[r], Stroke{col.of_robot[r], 0.0, false, 1.0}, id(r) + ": " + status[r]});
  return d;
}

Drawing build(const core::Problem& problem, const core::TeamSolution& solution, const compare::World& world, const compare::Execution& ex,
              const std::string& title, int width) {
  const double px = (world.hi - world.lo).maxCoeff() / width;  // metres per pixel
  const core::Scenario& sc = problem.scenario();
  const core::Evaluation eval = core::evaluate(problem, solution);
  Drawing d;
  d.lo = world.lo;
  d.hi = world.hi;
  d.title = title;
  d.subtitle = ex.executable ? "executable, makespan " + fmt(*ex.makespan, 1) + " s" : "NOT executable: " + ex.reason();
  auto id = [&](core::RobotIdx r) { return sc.team[static_cast<std::size_t>(r)].id; };
  const std::size_t n = sc.team.size();
  // Coalitions with more than one robot get colours in order; singletons share the first unused.
  std::map<int, std::string> colour_of_coalition;
  std::vector<std::string> colour(n, kFailed);
  for (std::size_t r = 0; r < n; ++r) {
    if (!solution.robots[r] || r >= eval.coalition.size()) continue;
    const int c = eval.coalition[r];
    auto it = colour_of_coalition.find(c);
    if (it == colour_of_coalition.end())
      it = colour_of_coalition.emplace(c, kPalette[colour_of_coalition.size() % std::size(kPalette)]).first;
    colour[r] = it->second;
  }

  Item frame{Kind::kPolygon,
             {world.lo, {world.hi.x(), world.lo.y()}, world.hi, {world.lo.x(), world.hi.y()}},
             "#fcfcfc",
             Stroke{"#000000", 1.5, false, 1.0},
             0.0,
             ""};
  d.items.push_back(frame);
  for (const compare::Obstacle& o : world.obstacles)
    d.items.push_back({Kind::kPolygon, o.points, "#a0a0a0", Stroke{"#5a5a5a", 1.0, false, 1.0}, 0.0, ""});

  // Guided paths first, as wide pale bands under the guide's line.
  for (std::size_t r = 0; r < n; ++r) {
    const compare::RobotExecution& re = ex.robots[r];
    if (re.role == "guided" && re.path.size() > 1)
      d.items.push_back({Kind::kLine, re.path, "", Stroke{colour[r], 11.0, false, 0.28}, 0.0, ""});
  }
  for (std::size_t r = 0; r < n; ++r) {
    const compare::RobotExecution& re = ex.robots[r];
    for (std::size_t k = 0; k < re.legs.size(); ++k) {
      const auto from = static_cast<std::size_t>(re.legs[k]);
      const std::size_t to = k + 1 < re.legs.size() ? static_cast<std::size_t>(re.legs[k + 1]) : re.path.size() - 1;
      std::vector<Vec2> leg(re.path.begin() + static_cast<std::ptrdiff_t>(from), re.path.begin() + static_cast<std::ptrdiff_t>(to) + 1);
      const std::string& kind = re.leg_kinds[k];
      if (re.role == "guided") {
        d.items.push_back({Kind::kLine, leg, "", Stroke{colour[r], 1.2, true, 1.0}, 0.0, ""});
        continue;
      }
      Stroke s{colour[r], kind == "convoy" ? 3.0 : 2.2, kind == "approach", 1.0};
      d.items.push_back({Kind::kLine, leg, "", s, 0.0, ""});
    }
  }
  // Who guides whom: an arrow from the guide's start to the robot it meets.
  for (const compare::Guidance& g : ex.guidance) {
    const Vec2 a = world.start[static_cast<std::size_t>(g.guide)];
    const Vec2 b = world.start[static_cast<std::size_t>(g.robot)];
    const Vec2 dir = (b - a).norm() > 1e-9 ? Vec2((b - a).normalized()) : Vec2(1.0, 0.0);
    const double gap = world.robot_radius * 1.6;
    if ((b - a).norm() > 3 * gap)
      d.items.push_back(
          {Kind::kArrow, {a + dir * gap, b - dir * gap}, "", Stroke{colour[static_cast<std::size_t>(g.guide)], 2.0, false, 1.0}, 0.0, ""});
  }
  // "r5 -> r2" at the middle of each guided route, with the times of the convoy.
  for (const compare::Guidance& g : ex.guidance) {
    const compare::RobotExecution& re = ex.robots[static_cast<std::size_t>(g.robot)];
    if (re.path.size() < 2) continue;
    d.items.push_back({Kind::kText,
                       {midpoint(re.path) + Vec2(8 * px, 4 * px)},
                       "",
                       Stroke{colour[static_cast<std::size_t>(g.guide)], 1.0, false, 1.0},
                       12.0,
                       id(g.guide) + " -> " + id(g.robot) + " (" + fmt(g.meet, 0) + "-" + fmt(g.end, 0) + " s)"});
  }
  for (std::size_t r = 0; r < n; ++r) {
    const compare::RobotExecution& re = ex.robots[r];
    d.items.push_back({Kind::kSquare, {re.goal}, "#ffffff", Stroke{colour[r], 2.0, false, 1.0}, 6.0, ""});
    d.items.push_back({Kind::kText,
                       {re.goal + Vec2(9 * px, -14 * px)},
                       "",
                       Stroke{colour[r], 1.0, false, 1.0},
                       11.0,
                       id(static_cast<core::RobotIdx>(r)) + " goal"});
    d.items.push_back({Kind::kCircle, {re.start}, colour[r], Stroke{"#000000", 1.0, false, 1.0}, 8.0, ""});
    d.items.push_back({Kind::kText,
                       {re.start + Vec2(10 * px, 8 * px)},
                       "",
                       Stroke{"#000000", 1.0, false, 1.0},
                       14.0,
                       id(static_cast<core::RobotIdx>(r))});
  }
  for (const compare::ExecutionProblem& p : ex.problems) {
    if (!p.at) continue;
    const bool camera = p.kind == "camera_constraint";
    d.items.push_back({Kind::kCross, {*p.at}, "", Stroke{kBreak, 3.0, false, 1.0}, 9.0, ""});
    d.items.push_back({Kind::kText,
                       {*p.at + Vec2(12 * px, -18 * px)},
                       "",
                       Stroke{kBreak, 1.0, false, 1.0},
                       12.0,
                       camera ? "camera constraint broken" : p.kind});
  }

  // Legend: coalitions, then what the line styles mean, then who guides whom.
  std::map<int, std::vector<std::string>> members;
  for (std::size_t r = 0; r < n; ++r)
    if (solution.robots[r] && r < eval.coalition.size()) members[eval.coalition[r]].push_back(id(static_cast<core::RobotIdx>(r)));
  int k = 0;
  for (const auto& [c, ids] : members) {
    std::string t = "coalition " + std::to_string(++k) + ": ";
    for (std::size_t i = 0; i < ids.size(); ++i) t += (i ? ", " : "") + ids[i];
    d.legend.push_back({colour_of_coalition[c], Stroke{colour_of_coalition[c], 3.0, false, 1.0}, t});
  }
  for (std::size_t r = 0; r < n; ++r)
    if (!solution.robots[r])
      d.legend.push_back({kFailed, Stroke{kFailed, 3.0, false, 1.0}, id(static_cast<core::RobotIdx>(r)) + ": no solution"});
  d.legend.push_back({"#444444", Stroke{"#444444", 3.0, false, 1.0}, "solid: drives (thick: leads a convoy)"});
  d.legend.push_back({"#444444", Stroke{"#444444", 2.2, true, 1.0}, "dashed: guide drives to the robot it guides"});
  d.legend.push_back({"#444444", Stroke{"#444444", 11.0, false, 0.28}, "pale band: guided robot's path"});
  d.legend.push_back({"#444444", Stroke{"#444444", 2.0, false, 1.0}, "arrow: guide -> guided robot (label: convoy times)"});
  d.legend.push_back({kBreak, Stroke{kBreak, 3.0, false, 1.0}, "x: camera constraint broken"});
  for (std::size_t r = 0; r < n; ++r) {
    const compare::RobotExecution& re = ex.robots[r];
    if (re.guides.empty()) continue;
    std::string t = id(static_cast<core::RobotIdx>(r)) + " guides ";
    for (std::size_t i = 0; i < re.guides.size(); ++i) t += (i ? ", " : "") + id(re.guides[i]);
    d.legend.push_back({colour[r], Stroke{colour[r], 0.0, false, 1.0}, t});
  }
  for (const compare::Guidance& g : ex.guidance) {
    const auto gr = static_cast<std::size_t>(g.robot);
    std::string t = "  " + id(g.robot) + ": seen by " + (g.guide_observes ? id(g.guide) : id(g.robot)) + "'s camera";
    if (ex.robots[gr].max_error) t += ", error <= " + fmt(*ex.robots[gr].max_error * 100.0, 1) + " cm";
    d.legend.push_back({colour[gr], Stroke{colour[gr], 0.0, false, 1.0}, t});
  }
  return d;
}

// Lines of at most about `width` characters, broken at spaces.
std::vector<std::string> wrap(const std::string& text, std::size_t width) {
  std::vector<std::string> lines{""};
  std::istringstream words(text);
  std::string w;
  while (words >> w) {
    if (!lines.back().empty() && lines.back().size() + 1 + w.size() > width) lines.emplace_back();
    lines.back() += (lines.back().empty() ? "" : " ") + w;
  }
  return lines;
}

std::string xml(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string svg_of(const Drawing& d, int width) {
  const std::vector<std::string> sub = wrap(d.subtitle, static_cast<std::size_t>(std::max(40, width / 8)));
  const double margin = 20.0, top = 40.0 + 18.0 * static_cast<double>(sub.size()), legend_w = 330.0;
  const Vec2 ext = d.hi - d.lo;
  const double scale = width / ext.maxCoeff();
  const double map_w = ext.x() * scale, map_h = ext.y() * scale;
  const double legend_h = 30.0 + 20.0 * static_cast<double>(d.legend.size());
  const double W = margin * 2 + map_w + legend_w, H = std::max(top + map_h + margin, top + legend_h + margin);
  auto X = [&](double x) { return fmt(margin + (x - d.lo.x()) * scale, 1); };
  auto Y = [&](double y) { return fmt(top + (d.hi.y() - y) * scale, 1); };
  auto stroke = [](const Stroke& s) {
    std::string o = " stroke=\"" + on_white(s.color, s.opacity) + "\" stroke-width=\"" + fmt(s.width, 1) +
                    "\" stroke-linecap=\"round\" stroke-linejoin=\"round\"";
    if (s.dashed) o += " stroke-dasharray=\"8 5\"";
    return o;
  };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << fmt(W, 0) << "\" height=\"" << fmt(H, 0) << "\" viewBox=\"0 0 " << fmt(W, 0)
    << " " << fmt(H, 0) << "\" font-family=\"DejaVu Sans, Arial, sans-serif\">\n";
  o << "<rect x=\"0\" y=\"0\" width=\"" << fmt(W, 0) << "\" height=\"" << fmt(H, 0) << "\" fill=\"#ffffff\"/>\n";
  o << "<text x=\"" << margin << "\" y=\"24\" font-size=\"18\" font-weight=\"bold\">" << xml(d.title) << "</text>\n";
  for (std::size_t i = 0; i < sub.size(); ++i)
    o << "<text x=\"" << margin << "\" y=\"" << fmt(44.0 + 18.0 * static_cast<double>(i), 0) << "\" font-size=\"14\" fill=\""
      << (d.subtitle.rfind("NOT", 0) == 0 ? kBreak : "#222222") << "\">" << xml(sub[i]) << "</text>\n";
  for (const Item& it : d.items) {
    switch (it.kind) {
      case Kind::kPolygon: {
        o << "<polygon points=\"";
        for (const Vec2& p : it.pts) o << X(p.x()) << "," << Y(p.y()) << " ";
        o << "\" fill=\"" << (it.fill.empty() ? "none" : it.fill) << "\"" << stroke(it.stroke) << "/>\n";
        break;
      }
      case Kind::kLine: {
        o << "<polyline points=\"";
        for (const Vec2& p : it.pts) o << X(p.x()) << "," << Y(p.y()) << " ";
        o << "\" fill=\"none\"" << stroke(it.stroke) << "/>\n";
        break;
      }
      case Kind::kArrow: {
        // The head as a triangle of its own (markers are not drawn by every renderer).
        const double ax = std::stod(X(it.pts[0].x())), ay = std::stod(Y(it.pts[0].y()));
        const double bx = std::stod(X(it.pts[1].x())), by = std::stod(Y(it.pts[1].y()));
        const double len = std::max(1e-9, std::hypot(bx - ax, by - ay)), ux = (bx - ax) / len, uy = (by - ay) / len;
        const double hl = 13.0, hw = 5.5;
        o << "<line x1=\"" << fmt(ax, 1) << "\" y1=\"" << fmt(ay, 1) << "\" x2=\"" << fmt(bx - ux * hl, 1) << "\" y2=\""
          << fmt(by - uy * hl, 1) << "\"" << stroke(it.stroke) << "/>\n";
        o << "<polygon points=\"" << fmt(bx, 1) << "," << fmt(by, 1) << " " << fmt(bx - ux * hl - uy * hw, 1) << ","
          << fmt(by - uy * hl + ux * hw, 1) << " " << fmt(bx - ux * hl + uy * hw, 1) << "," << fmt(by - uy * hl - ux * hw, 1)
          << "\" fill=\"" << it.stroke.color << "\"/>\n";
        break;
      }
      case Kind::kCircle:
        o << "<circle cx=\"" << X(it.pts[0].x()) << "\" cy=\"" << Y(it.pts[0].y()) << "\" r=\"" << fmt(it.size, 1) << "\" fill=\""
          << it.fill << "\"" << stroke(it.stroke) << "/>\n";
        break;
      case Kind::kSquare: {
        const double h = it.size;
        o << "<rect x=\"" << fmt(std::stod(X(it.pts[0].x())) - h, 1) << "\" y=\"" << fmt(std::stod(Y(it.pts[0].y())) - h, 1)
          << "\" width=\"" << fmt(2 * h, 1) << "\" height=\"" << fmt(2 * h, 1) << "\" fill=\"" << it.fill << "\"" << stroke(it.stroke)
          << "/>\n";
        break;
      }
      case Kind::kText:
        // A white halo under the text (drawn first: paint-order is not understood everywhere).
        for (int halo = 1; halo >= 0; --halo)
          o << "<text x=\"" << X(it.pts[0].x()) << "\" y=\"" << Y(it.pts[0].y()) << "\" font-size=\"" << fmt(it.size, 0) << "\" fill=\""
            << (halo ? "#ffffff" : it.stroke.color) << "\""
            << (halo ? " stroke=\"#ffffff\" stroke-width=\"3\" stroke-linejoin=\"round\"" : "") << ">" << xml(it.text) << "</text>\n";
        break;
      case Kind::kCross: {
        const double cx = std::stod(X(it.pts[0].x())), cy = std::stod(Y(it.pts[0].y())), h = it.size;
        o << "<path d=\"M " << fmt(cx - h, 1) << " " << fmt(cy - h, 1) << " L " << fmt(cx + h, 1) << " " << fmt(cy + h, 1) << " M "
          << fmt(cx - h, 1) << " " << fmt(cy + h, 1) << " L " << fmt(cx + h, 1) << " " << fmt(cy - h, 1) << "\" fill=\"none\""
          << stroke(it.stroke) << "/>\n";
        break;
      }
    }
  }
  const double lx = margin * 2 + map_w;
  double ly = top + 10.0;
  o << "<text x=\"" << fmt(lx, 1) << "\" y=\"" << fmt(ly, 1) << "\" font-size=\"14\" font-weight=\"bold\">Legend</text>\n";
  for (const LegendEntry& e : d.legend) {
    ly += 20.0;
    if (e.stroke.width > 0.0)
      o << "<line x1=\"" << fmt(lx, 1) << "\" y1=\"" << fmt(ly - 4, 1) << "\" x2=\"" << fmt(lx + 30, 1) << "\" y2=\"" << fmt(ly - 4, 1)
        << "\"" << stroke(e.stroke) << "/>\n";
    o << "<text x=\"" << fmt(lx + 38, 1) << "\" y=\"" << fmt(ly, 1) << "\" font-size=\"12\" fill=\""
      << (e.stroke.width > 0.0 ? "#222222" : e.color) << "\">" << xml(e.text) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

// A gnuplot string literal: double-quoted with backslashes and quotes escaped, and every label
// set `noenhanced` so ids are shown as written.
std::string gq(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (c == '\n') {
      o += "\\n";
      continue;
    }
    o += c;
  }
  return o + "\"";
}

std::string gcolour(const Stroke& s) { return gq(on_white(s.color, s.opacity)); }

std::string gnuplot_of(const Drawing& d, int width, const std::string& png) {
  const Vec2 ext = d.hi - d.lo;
  const double scale = width / ext.maxCoeff();
  const std::vector<std::string> sub = wrap(d.subtitle, static_cast<std::size_t>(std::max(40, width / 8)));
  const double top = 52.0 + 16.0 * static_cast<double>(sub.size());
  const int W = static_cast<int>(width + 480), H = static_cast<int>(ext.y() * scale + top + 40);
  // Line widths: gnuplot's lw 1 is about 1 px on pngcairo at this size.
  std::ostringstream o;
  o << "set terminal pngcairo size " << W << "," << H << " font \"DejaVu Sans,10\" noenhanced\n";
  o << "set output " << gq(png) << "\n";
  std::string title = d.title;
  for (const std::string& line : sub) title += "\n" + line;
  o << "set title " << gq(title) << " font \",13\"" << (d.subtitle.rfind("NOT", 0) == 0 ? " tc rgb \"#d62728\"" : "") << "\n";
  o << "set size ratio -1\nset xrange [" << d.lo.x() << ":" << d.hi.x() << "]\nset yrange [" << d.lo.y() << ":" << d.hi.y() << "]\n";
  o << "set lmargin at screen " << fmt(50.0 / W, 4) << "\nset rmargin at screen " << fmt((50.0 + width) / W, 4) << "\n";
  o << "set tmargin at screen " << fmt(1.0 - top / H, 4) << "\nset bmargin at screen " << fmt(40.0 / H, 4) << "\n";
  o << "set key at screen " << fmt((80.0 + width) / W, 4) << "," << fmt(1.0 - top / H, 4)
    << " left top Left reverse samplen 3 spacing 1.3 font \",10\"\nset border lw 1.5\nset grid lc rgb \"#eeeeee\"\n";
  int obj = 0;
  std::vector<std::string> plots;
  int block = 0;
  auto data = [&](const std::vector<Vec2>& pts) {
    const std::string name = "$D" + std::to_string(++block);
    o << name << " << EOD\n";
    for (const Vec2& p : pts) o << fmt(p.x(), 4) << " " << fmt(p.y(), 4) << "\n";
    o << "EOD\n";
    return name;
  };
  auto line_style = [](const Stroke& s) {
    return "lc rgb " + gcolour(s) + " lw " + fmt(std::max(0.5, s.width), 1) + (s.dashed ? " dt (6,4)" : " dt solid");
  };
  for (const Item& it : d.items) {
    switch (it.kind) {
      case Kind::kPolygon: {
        if (it.fill == "#fcfcfc") break;  // the frame: gnuplot's border
        o << "set object " << ++obj << " polygon from ";
        for (std::size_t i = 0; i <= it.pts.size(); ++i)
          o << (i ? " to " : "") << fmt(it.pts[i % it.pts.size()].x(), 4) << "," << fmt(it.pts[i % it.pts.size()].y(), 4);
        o << " fc rgb " << gq(it.fill) << " fillstyle solid 1.0 border lc rgb " << gq(it.stroke.color) << " back\n";
        break;
      }
      case Kind::kLine:
        plots.push_back(data(it.pts) + " with lines " + line_style(it.stroke) + " notitle");
        break;
      case Kind::kArrow:
        o << "set arrow from " << fmt(it.pts[0].x(), 4) << "," << fmt(it.pts[0].y(), 4) << " to " << fmt(it.pts[1].x(), 4) << ","
          << fmt(it.pts[1].y(), 4) << " lc rgb " << gq(it.stroke.color) << " lw 2 head filled size screen 0.012,25 front\n";
        break;
      case Kind::kCircle:
        o << "set object " << ++obj << " circle at " << fmt(it.pts[0].x(), 4) << "," << fmt(it.pts[0].y(), 4) << " size "
          << fmt(it.size / scale, 4) << " fc rgb " << gq(it.fill) << " fillstyle solid 1.0 border lc rgb \"#000000\" front\n";
        break;
      case Kind::kSquare: {
        const double h = it.size / scale;
        o << "set object " << ++obj << " rect center " << fmt(it.pts[0].x(), 4) << "," << fmt(it.pts[0].y(), 4) << " size " << fmt(2 * h, 4)
          << "," << fmt(2 * h, 4) << " fc rgb \"#ffffff\" fillstyle solid 1.0 border lc rgb " << gq(it.stroke.color) << " lw 2 front\n";
        break;
      }
      case Kind::kText:
        o << "set label " << gq(it.text) << " at " << fmt(it.pts[0].x(), 4) << "," << fmt(it.pts[0].y(), 4) << " font \","
          << fmt(it.size * 0.8, 0) << "\" tc rgb " << gq(it.stroke.color) << " front\n";
        break;
      case Kind::kCross:  // a label's point: drawn in front of the robot markers
        o << "set label \"\" at " << fmt(it.pts[0].x(), 4) << "," << fmt(it.pts[0].y(), 4) << " point pt 2 ps 3 lw 3 lc rgb "
          << gq(it.stroke.color) << " front\n";
        break;
    }
  }
  for (const LegendEntry& e : d.legend) {
    if (e.stroke.width > 0.0) plots.push_back("NaN with lines " + line_style(e.stroke) + " title " + gq(e.text));
    else plots.push_back("NaN with lines lc rgb \"#ffffff\" lw 0 title " + gq(e.text));
  }
  o << "plot ";
  for (std::size_t i = 0; i < plots.size(); ++i) o << (i ? ", \\\n     " : "") << plots[i];
  o << "\n";
  return o.str();
}

// A solution file or a `solve` result (its "solution"; its "seed" when --seed is not given).
core::TeamSolution load_solution_and_seed(const core::Scenario& scenario, const std::string& path, std::uint64_t& seed, bool seed_given) {
  try {
    json j = core::parse_json_text(read_input_arg(path, "solution"));
    if (j.is_object() && j.contains("solution") && !j.contains("robots")) {
      if (!seed_given && j.contains("seed") && j["seed"].is_number_unsigned()) seed = j["seed"].get<std::uint64_t>();
      const json inner = std::move(j["solution"]);
      return core::solution_from_json(scenario, inner);
    }
    return core::solution_from_json(scenario, j);
  } catch (const core::InputError& e) {
    throw core::InputError(name_source(path == "-" ? "<stdin>" : path, e.what()));
  }
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && std::equal(tail.rbegin(), tail.rend(), s.rbegin(),
                                               [](char a, char b) { return std::tolower(static_cast<unsigned char>(a)) == b; });
}

void write_file(const std::string& path, const std::string& text) { write_file_durably(path, text, "--out"); }

}  // namespace

Moment read_moment(const std::string& trace_path, const core::Scenario& scenario, double t) {
  std::ifstream in(trace_path, std::ios::binary);
  if (!in) throw core::InputError(trace_path + ": cannot open");
  const std::size_t n = scenario.team.size();
  Moment m;
  m.t = t;
  m.dead_since.assign(n, std::nullopt);
  m.deaths.assign(n, 0);
  std::string line;
  std::size_t number = 0, events = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto bad = [&](const std::string& what) -> void {
      throw core::InputError(trace_path + ": line " + std::to_string(number) + ": " + what);
    };
    json e;
    try {
      e = json::parse(line);
    } catch (const json::parse_error&) {
      bad("not JSON (expected one `solve --trace` event per line)");
    }
    if (!e.is_object()) bad("expected a JSON object (one `solve --trace` event per line)");
    if (!e.contains("t") || !e["t"].is_number_integer() || e["t"].get<std::int64_t>() < 0)
      bad("t: expected an integer >= 0 (microseconds of the run)");
    if (!e.contains("event") || !e["event"].is_string()) bad("event: expected a string");
    const std::string kind = e["event"].get<std::string>();
    if (kind != "send" && kind != "deliver" && kind != "drop" && kind != "die" && kind != "revive")
      bad("event: unknown \"" + kind.substr(0, 40) + "\" (expected send, deliver, drop, die or revive)");
    // Robots are the team's indices; -1 is a broadcast.
    auto robot = [&](const char* key, bool broadcast_ok) {
      if (!e.contains(key) || !e[key].is_number_integer()) bad(std::string(key) + ": expected a robot index");
      const std::int64_t r = e[key].get<std::int64_t>();
      if ((r == -1 && broadcast_ok) || (r >= 0 && static_cast<std::size_t>(r) < n)) return r;
      bad(std::string(key) + ": robot " + std::to_string(r) + " is not in the scenario's team of " + std::to_string(n) +
          " (the trace is of another scenario)");
      return r;
    };
    const bool message = kind != "die" && kind != "revive";
    const std::int64_t from = robot("from", false);
    if (message) robot("to", true);
    ++events;
    const double at = static_cast<double>(e["t"].get<std::int64_t>()) / 1e6;
    if (message || at > t) continue;
    const auto r = static_cast<std::size_t>(from);
    if (kind == "die") {
      if (!m.dead_since[r]) m.dead_since[r] = at;
      ++m.deaths[r];
    } else {
      m.dead_since[r] = std::nullopt;
    }
  }
  if (events == 0) throw core::InputError(trace_path + ": no trace events (expected the JSONL of `solve --trace`)");
  return m;
}

compare::World load_world_arg(const std::string& source, const core::Scenario& scenario, std::uint64_t seed) {
  try {
    return compare::read_world(scenario, seed);
  } catch (const core::InputError& e) {
    throw core::InputError(name_source(source == "-" ? "<stdin>" : source, e.what()));
  }
}

std::string render_svg(const core::Problem& problem, const core::TeamSolution& solution, const compare::World& world,
                       const compare::Execution& execution, const std::string& title, int width, const std::optional<Moment>& moment) {
  return svg_of(moment ? build_moment(problem, solution, world, execution, title, width, *moment)
                       : build(problem, solution, world, execution, title, width),
                width);
}

std::string render_gnuplot(const core::Problem& problem, const core::TeamSolution& solution, const compare::World& world,
                           const compare::Execution& execution, const std::string& title, int width, const std::string& png_path,
                           const std::optional<Moment>& moment) {
  return gnuplot_of(moment ? build_moment(problem, solution, world, execution, title, width, *moment)
                           : build(problem, solution, world, execution, title, width),
                    width, png_path);
}

int run_render_command(const RenderOptions& o, std::ostream& /*out*/, std::ostream& err) {
  if (o.scenario == "-" && o.solution == "-")
    throw core::InputError("render: the scenario and the solution cannot both be - (stdin can be read only once)");
  const bool png = ends_with(o.out, ".png");
  if (!png && !ends_with(o.out, ".svg"))
    throw core::InputError("--out: expected a file name ending in .svg or .png, got \"" + o.out.substr(0, 60) + "\"");
  if (o.width < 200 || o.width > 4000) throw core::InputError("--width: must be in [200, 4000], got " + std::to_string(o.width));
  if (o.at && (!std::isfinite(*o.at) || *o.at < 0.0 || *o.at > 1e6))
    throw core::InputError("--at: must be a finite number of seconds in [0, 1e6], got " +
                           (std::isnan(*o.at) ? std::string("nan") : json(*o.at).dump()));
  if (!o.trace.empty() && !o.at) throw core::InputError("--trace: needs --at SECONDS (the moment of the run to draw)");
  core::Scenario scenario = load_scenario_arg(o.scenario);
  core::Problem problem = [&] {
    try {
      return core::Problem(std::move(scenario));
    } catch (const std::invalid_argument& e) {
      throw core::InputError(name_source(o.scenario, e.what()));
    }
  }();
  std::uint64_t seed = o.seed;
  const core::TeamSolution solution = load_solution_and_seed(problem.scenario(), o.solution, seed, o.seed_given);
  const compare::World world = load_world_arg(o.scenario, problem.scenario(), seed);
  const compare::Execution ex = compare::check_execution(problem, solution, world, seed);
  std::optional<Moment> moment;
  if (o.at) {
    if (o.trace.empty()) {
      moment = Moment{*o.at, std::vector<std::optional<double>>(problem.scenario().team.size()),
                      std::vector<int>(problem.scenario().team.size(), 0)};
    } else {
      moment = read_moment(o.trace, problem.scenario(), *o.at);
    }
  }
  const std::string title = problem.scenario().name + " (seed " + std::to_string(seed) + ")";
  if (!png) {
    write_file(o.out, render_svg(problem, solution, world, ex, title, o.width, moment));
  } else {
    if (std::system("command -v gnuplot >/dev/null 2>&1") != 0)
      throw core::InputError("--out: a .png needs gnuplot (Debian package gnuplot-nox); write a .svg instead");
    // gnuplot draws into a temporary file beside --out, renamed over it once complete.
    const std::filesystem::path target(o.out);
    const std::string temp = (target.parent_path() / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()))).string();
    const std::string script = o.out + ".gp";
    write_file(script, render_gnuplot(problem, solution, world, ex, title, o.width, temp, moment));
    std::string quoted = "'";
    for (char c : script) quoted += (c == '\'') ? std::string("'\\''") : std::string(1, c);
    quoted += "'";
    const int rc = std::system(("gnuplot " + quoted + " 1>&2").c_str());  // stdout stays the command's
    std::error_code ec;
    std::filesystem::remove(script, ec);
    const bool drawn = rc == 0 && std::filesystem::file_size(temp, ec) > 0 && !ec;
    if (!drawn) {
      std::filesystem::remove(temp, ec);
      if (free_bytes(target.parent_path().empty() ? "." : target.parent_path()) < (1u << 16))
        throw WriteError("--out: " + o.out + ": " + std::strerror(ENOSPC) + " (gnuplot could not write it)");
      throw std::runtime_error("gnuplot failed (exit " + std::to_string(rc) + ") writing " + o.out);
    }
    if (std::rename(temp.c_str(), o.out.c_str()) != 0) {
      const int error = errno;
      std::filesystem::remove(temp, ec);
      throw WriteError("--out: " + o.out + ": " + std::strerror(error));
    }
  }
  err << "render: " << o.out << ": "
      << (ex.executable ? "executable, makespan " + fmt(*ex.makespan, 1) + " s" : "not executable: " + ex.reason()) << "\n";
  // Exit 1 only for an invalid solution (as `check`); a drawn non-executable one is a result.
  return !ex.problems.empty() && ex.problems.front().kind == "invalid_solution" ? 1 : 0;
}

}  // namespace asymtre::experiments

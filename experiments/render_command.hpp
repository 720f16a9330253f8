// `asymtre render SCENARIO SOLUTION --out FILE.svg|FILE.png`: the execution check of a solution
// drawn — map, obstacles, every robot's path coloured by coalition, who guides whom, and where a
// camera constraint breaks. SVG is written directly; PNG through gnuplot (pngcairo).
// Also the world helpers `solve --execute` and `validate` share.
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/compare/execution.hpp"
#include "asymtre/compare/world.hpp"
#include "asymtre/core/problem.hpp"

namespace asymtre::experiments {

// compare::read_world with its errors prefixed by the scenario source ("FILE: world.map...: ...").
compare::World load_world_arg(const std::string& source, const core::Scenario& scenario, std::uint64_t seed);

struct RenderOptions {
  std::string scenario;
  std::string solution;    // solution JSON or a `solve` result; "-" reads stdin
  std::string out;         // FILE.svg or FILE.png
  std::uint64_t seed = 1;  // trial seed (generated poses, planning); a solve result's own seed by default
  bool seed_given = false;
  int width = 900;           // pixels of the map part, in [200, 4000]
  std::optional<double> at;  // --at: draw the team at this moment (s), in [0, 1e6]
  std::string trace;         // --trace: a `solve --trace` JSONL file (deaths, revivals); needs --at
};

// What a run's trace says about each robot at one moment (`render --at --trace`).
struct Moment {
  double t = 0.0;                                 // s, on the trace's clock (the execution starts at 0)
  std::vector<std::optional<double>> dead_since;  // per robot: dead at t since then (s)
  std::vector<int> deaths;                        // per robot: deaths up to t
};

// Reads a `solve --trace` JSONL file and the robots' state at t. Every line must be a trace event
// of this scenario's team; throws core::InputError "FILE: line N: field: problem" otherwise.
Moment read_moment(const std::string& trace_path, const core::Scenario& scenario, double t);

// The drawing as SVG text (deterministic: the same inputs give the same bytes).
// `moment`: the team at that moment instead of the whole plan.
std::string render_svg(const core::Problem& problem, const core::TeamSolution& solution, const compare::World& world,
                       const compare::Execution& execution, const std::string& title, int width,
                       const std::optional<Moment>& moment = std::nullopt);
// The same drawing as a gnuplot script writing a PNG to `png_path`.
std::string render_gnuplot(const core::Problem& problem, const core::TeamSolution& solution, const compare::World& world,
                           const compare::Execution& execution, const std::string& title, int width, const std::string& png_path,
                           const std::optional<Moment>& moment = std::nullopt);

// Throws core::InputError naming the argument or flag (exit 2). Prints a one-line summary on `err`.
int run_render_command(const RenderOptions& options, std::ostream& out, std::ostream& err);

}  // namespace asymtre::experiments

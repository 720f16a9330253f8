// The data of an experiment spec (experiments/experiment_spec.hpp reads the file): what to run,
// as the trial runner (compare/trial_runner.hpp) needs it. Format and rules: the spec parser.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/core/model.hpp"
#include "asymtre/distributed/retransmission.hpp"

namespace asymtre::compare {

inline constexpr int kExperimentSchema = 1;

struct SpecMethod {
  std::string label, method;
  nlohmann::json params = nlohmann::json::object();
};

enum class AxisTarget { kTeam, kScenario, kNetwork, kMethod, kFaults };

struct SweepAxis {
  std::string name;
  AxisTarget target = AxisTarget::kMethod;
  std::vector<nlohmann::json> values;
};

struct FigureSpec {
  std::string name, title, x, y, z, xlabel, ylabel, kind = "lines";  // lines | points | heatmap
  std::string xscale;                                                // "", linear, log ("": log when x spans 50x)
  nlohmann::json paper;                             // null, {vline|hline, label}, {points, label}; heatmap {cell: {x: v, y: v}, label}
  nlohmann::json where = nlohmann::json::object();  // axis/method -> value: rows drawn
};

struct ExperimentSpec {
  std::string name, title, source;  // source: the spec file (for messages and relative paths)
  std::string scenario = "builtin:transport_simple";
  core::Scenario base;             // loaded
  std::string team_kind = "base";  // base | copies | random
  int n = 0;                       // 0: the base team's size
  nlohmann::json mix = nlohmann::json::object();
  double cost_jitter = 0.0, probability_jitter = 0.0;
  nlohmann::json parameters = nlohmann::json::object();  // fixed scenario parameter values
  nlohmann::json network = nlohmann::json::object();     // fixed network values (model included)
  nlohmann::json faults;                                 // null, or one fault schedule (distributed/faults.hpp JSON) for every trial
  std::optional<distributed::RetransmissionPolicy> retransmission;  // for every method alike
  double timeline_period = 0.0;                                     // s; 0: no belief timeline
  // "reference": {"nodes": N}: every trial's team gets its certified optimum (branch and bound
  // within N nodes, computed once per team) and its row a gap; absent: no gap.
  std::optional<std::int64_t> reference_nodes;
  // "execute": true: the execution check (compare/execution.hpp) of every solution, in the default
  // map for a team without a world (a team with one is always checked).
  bool execute = false;
  // "report": {TEMPLATE: {...}}: settings of a report template (e.g. "table5": which label is
  // which row), read and checked by that template.
  nlohmann::json report = nlohmann::json::object();
  std::string order = "random";
  double start_gap = 0.1;
  std::vector<SpecMethod> methods;
  std::vector<SweepAxis> sweep;
  std::vector<std::uint64_t> seeds;
  std::vector<FigureSpec> figures;
  nlohmann::json raw;  // the spec as written (provenance, resume check)

  std::size_t points() const;      // product of the axes' sizes (1 without axes)
  std::size_t seed_slots() const;  // seeds, or the base team's start orders
  std::size_t trials() const { return points() * methods.size() * seed_slots(); }
  // The axis values of point p (first axis outermost).
  std::vector<nlohmann::json> point(std::size_t p) const;
};

// The value of axis `name` at a point (spec.point(p)); nullptr when `name` is not swept.
const nlohmann::json* axis_value(const ExperimentSpec& spec, const std::vector<nlohmann::json>& point, const std::string& name);

}  // namespace asymtre::compare

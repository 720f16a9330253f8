// Experiment specs (experiments/*.json): what to run — a scenario or a team generator, the
// methods (registered method ids with their declared parameters), sweep axes, seeds and the
// figures to draw. Parsed once and checked with errors that name the JSON path
// ("fig4.json: sweep[0].values[2]: 7 is not a multiple of the base team size 5").
//
// Spec format (schema 1; every key but name, methods and seeds is optional):
//   {"name": "fig4", "title": "...",
//    "scenario": "builtin:transport_simple",          // or a scenario file (relative to the spec)
//    "team": {"kind": "copies" | "random" | "base", "n": 10, "mix": {"I": 1},
//             "cost_jitter": 0.1, "probability_jitter": 0.05},   // random: a new team per seed
//    "parameters": {"k": 2, "w": 0.5, "lambda": 0.05, "max_coalition_size": null,
//                   "reply_timeout": 0.75, "request_window": 10, "confirmation_timeout": 4},
//    "network": {"model": "ideal" | "paper", "jitter_us": 2000, "loss": 0, "bandwidth_bps": 11e6,
//                "processing_us": 100, "start_offset_max": 0.01, "cpu_message_us": 1000, "cpu_utility_us": 200},
//    "start": {"order": "random" | "identity" | "permutations", "gap": 0.1},
//    "methods": ["asymtre-d", {"label": "central", "method": "central", "params": {...}}],
//    "sweep": [{"axis": "n", "values": [5, 10]}, {"axis": "reply_timeout", "range": [0, 2, 0.25]}],
//    "seeds": {"first": 1, "count": 10} | [1, 2, 3],
//    "faults": {...},   // one fault schedule (distributed::parse_fault_schedule) for every trial;
//                       // or an axis {"axis": "faults", "values": [{"name": "none", "faults": {}}, ...]}
//    "retransmission": {"count": 5, "interval": 0.1, "acknowledged": true},  // one policy for
//                       // every method of every trial (compare::Trial::retransmission); printed
//                       // in every row and in the report; absent: each method's own default
//    "timeline_period": 0.05,  // s: sample the robots' beliefs (distributed/timeline.hpp), for
//                       // recovery_time, recovered and settle_time; absent/0: not sampled
//    "figures": [{"name": "fig4", "x": "n", "y": "time_to_solution", "title": "...",
//                 "xlabel": "team size n", "ylabel": "time to solution (s)",
//                 "paper": {"vline": 0.5, "label": "paper threshold"} | {"points": [[x, y], ...]},
//                 "kind": "lines" | "heatmap", "z": "success", "where": {"method": "asymtre-d"}}]}
// Resilience metrics: a trial with faults (a schedule, or loss > 0) also runs its
// fault-free twin (same seed, method, parameters and point, no schedule, no loss) for
// quality_retained = quality / fault-free quality. survivors_* count the robots alive (and in the
// team) at the end; recovery_time = last fault of the schedule -> first timeline sample at which
// every live robot is solved; settle_time = last fault -> last change of the live/solved counts.
// A sweep's values are distinct (a repeat is refused, naming it), and a swept key has no fixed
// value elsewhere (parameters.K, network.K, team.K, methods[i].params.K, faults): one place only.
// An axis is a team axis (n, cost_jitter, probability_jitter), a scenario parameter (k, w,
// lambda, max_coalition_size, reply_timeout, request_window, confirmation_timeout), a network
// key (as under "network" but model), or a parameter a listed method declares (it then applies
// to the methods that declare it). "permutations" runs every start order of the base team as
// its own trial (seed = seeds.first + order index), for the paper's 120-order simple case.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/compare/experiment_spec.hpp"
#include "asymtre/compare/trial_row.hpp"

namespace asymtre::experiments {

using compare::AxisTarget;
using compare::ExperimentSpec;
using compare::FigureSpec;
using compare::kExperimentSchema;
using compare::metric_names;
using compare::SpecMethod;
using compare::SweepAxis;

// The names every spec may sweep besides method parameters, for --help and messages.
std::vector<std::string> builtin_axes();

// A suite (experiments/reproduce_all.json): {"name", "suite": ["simple_case.json", ...]}.
// suite_members lists its spec files, a member that is itself a suite expanded in place; a
// suite reached again through its own members is a cycle (InputError naming the chain
// "a.json -> b.json -> a.json").
bool is_suite(const nlohmann::json& j);
std::vector<std::string> suite_members(const nlohmann::json& j, const std::string& source);

// Throws core::InputError "SOURCE: PATH: problem".
ExperimentSpec parse_experiment_spec(const nlohmann::json& j, const std::string& source);
ExperimentSpec load_experiment_spec(const std::string& path);
nlohmann::json load_spec_json(const std::string& path);  // the file's JSON (InputError)

}  // namespace asymtre::experiments

// `asymtre demo`: the paper's simple case (Sec. IV-B) on the embedded transport scenario —
// every robot's potential solutions, then the two coalitions of Fig. 3 checked and scored.
#pragma once

#include <map>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/core/model.hpp"
#include "asymtre/core/solution.hpp"

namespace asymtre::experiments {

// A team solution written with names, as in a solution JSON file.
struct NamedReceipt {
  std::string info, sent, via, from;
};
struct NamedAssignment {
  std::vector<std::string> activate;
  std::vector<NamedReceipt> receive;
};
using NamedSolution = std::map<std::string, NamedAssignment>;  // robot id -> assignment; absent = failed

// Resolves names; throws std::invalid_argument naming the unknown robot, schema or information.
core::TeamSolution resolve(const core::Scenario& scenario, const NamedSolution& named);

struct Figure {
  std::string name;         // "fig3_left"
  std::string description;  // one line, for the text report
  NamedSolution solution;
};

// Fig. 3 left and right, with the robot ids of builtin:transport_simple.
std::vector<Figure> fig3_coalitions();

// Text report (or, with as_json, {"potential", "figures": [{name, description, solution,
// evaluation}]}) on `out`. Returns the process exit code.
int run_demo(std::ostream& out, bool as_json);

}  // namespace asymtre::experiments

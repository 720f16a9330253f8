// Scenario and solution JSON (DESIGN §3) <-> model. Every rejection names the JSON path.
#pragma once

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "asymtre/core/model.hpp"
#include "asymtre/core/solution.hpp"

namespace asymtre::core {

// Thrown for malformed input only; what() is "PATH: problem" (or "line L, column C: ..." for
// syntax errors). Never thrown for a well-formed file.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Strict JSON text parsing shared by every reader: syntax errors become "line L, column C: ..."
// and duplicate object keys (which nlohmann would silently merge) "PATH: duplicate key".
nlohmann::json parse_json_text(const std::string& text);   // throws InputError
std::string read_text_file(const std::string& path);       // throws InputError "PATH: cannot open"

Scenario scenario_from_json(const nlohmann::json& j);      // throws InputError
Scenario parse_scenario(const std::string& text);          // throws InputError (incl. syntax)
Scenario load_scenario(const std::string& path);           // throws InputError (incl. I/O)
nlohmann::json to_json(const Scenario& s);

// Solution JSON: {"robots": {"r1": {"activate": [...], "receive": [...]}, "r2": null}}.
// Unknown robot keys / schema / information names are InputErrors; an unknown provider id is
// kept as kNoRobot so the validator reports it as a violation.
TeamSolution solution_from_json(const Scenario& s, const nlohmann::json& j);
TeamSolution parse_solution(const Scenario& s, const std::string& text);
TeamSolution load_solution(const Scenario& s, const std::string& path);
nlohmann::json to_json(const Scenario& s, const TeamSolution& solution);

}  // namespace asymtre::core

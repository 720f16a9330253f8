// Scenario and solution JSON (DESIGN §3) <-> model. Every rejection names the JSON path.
#pragma once

#include <cstddef>
#include <iosfwd>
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

// Input limits (paper/MODEL.md "Loading scenarios"): every file or stream read is at most
// kMaxInputBytes, and JSON nests at most kMaxJsonDepth arrays/objects deep, so no input can
// exhaust memory or the stack.
inline constexpr std::size_t kMaxInputBytes = std::size_t{64} << 20;  // 64 MiB
inline constexpr std::size_t kMaxJsonDepth = 256;

// Strict JSON text parsing shared by every reader: syntax errors become "line L, column C: ...",
// duplicate object keys (which nlohmann would silently merge) "PATH: duplicate key", more than
// kMaxJsonDepth levels "nesting deeper than 256 levels", and a NUL byte (which nlohmann would
// take for the end of the input) "line L, column C: NUL byte at byte offset N".
nlohmann::json parse_json_text(const std::string& text);  // throws InputError
// The whole file. InputError "PATH: problem": "empty file name" (no path), "is a directory",
// "cannot open", "cannot read", "larger than 64 MiB (the input size limit)".
std::string read_text_file(const std::string& path, std::size_t max_bytes = kMaxInputBytes);
// The whole stream (e.g. std::cin), with the same size limit; `name` prefixes the errors.
std::string read_text_stream(std::istream& in, const std::string& name, std::size_t max_bytes = kMaxInputBytes);

Scenario scenario_from_json(const nlohmann::json& j);  // throws InputError
Scenario parse_scenario(const std::string& text);      // throws InputError (incl. syntax)
Scenario load_scenario(const std::string& path);       // throws InputError (incl. I/O)
nlohmann::json to_json(const Scenario& s);

// Solution JSON: {"robots": {"r1": {"activate": [...], "receive": [...]}, "r2": null}}.
// Unknown robot keys / schema / information names are InputErrors; an unknown provider id is
// kept as kNoRobot so the validator reports it as a violation.
TeamSolution solution_from_json(const Scenario& s, const nlohmann::json& j);
TeamSolution parse_solution(const Scenario& s, const std::string& text);
TeamSolution load_solution(const Scenario& s, const std::string& path);
nlohmann::json to_json(const Scenario& s, const TeamSolution& solution);

}  // namespace asymtre::core

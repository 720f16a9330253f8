// SCENARIO arguments of the CLI: a file path, `-` for stdin, or `builtin:NAME` for a scenario
// embedded in core.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "asymtre/core/model.hpp"

namespace asymtre::experiments {

inline constexpr const char* kBuiltinPrefix = "builtin:";

std::vector<std::string> builtin_scenario_names();

// Loads a scenario from `arg`. Throws core::InputError whose message starts with `arg`
// (the file or builtin name), then the loader's "PATH: problem".
core::Scenario load_scenario_arg(const std::string& arg);

// The text of a file argument: "-" reads stdin (as "<stdin>"), "" is "empty file name"; both
// capped at core::kMaxInputBytes. Throws core::InputError naming the source; `what` names the
// argument in the empty-name message ("scenario: empty file name").
std::string read_input_arg(const std::string& arg, const std::string& what);

// The cap read_input_arg applies (default core::kMaxInputBytes; the CLI's --max-input-mib).
void set_input_limit(std::size_t bytes);
std::size_t input_limit();

// Prefixes `message` with `source + ": "` unless it already names the source.
std::string name_source(const std::string& source, const std::string& message);

}  // namespace asymtre::experiments

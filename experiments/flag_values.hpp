// Flag values read by hand (asymtre-robot, `team run`) and by the CLI's validators alike, so a
// number out of range reads the same everywhere: "must be a number in [1, 3600], got \"0.5\"".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace asymtre::experiments {

// "" when `value` is a finite number in [lo, hi], else the problem.
std::string number_problem(const std::string& value, double lo, double hi);
// "" when `value` is an integer in [0, hi] (no sign), else the problem.
std::string count_problem(const std::string& value, std::uint64_t hi);

// The value; throws core::InputError "FLAG: problem".
double number_flag(const std::string& flag, const std::string& value, double lo, double hi);
std::uint64_t integer_flag(const std::string& flag, const std::string& value, std::uint64_t hi);

// --param KEY=VALUE items as a JSON object; VALUE is JSON when it parses as a JSON scalar
// (numbers, true), else a string. Throws core::InputError "--param: expected KEY=VALUE, ...".
nlohmann::json parse_params(const std::vector<std::string>& items);

}  // namespace asymtre::experiments

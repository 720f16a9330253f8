#include "asymtre/experiments/flag_values.hpp"

#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "asymtre/core/scenario_io.hpp"

namespace asymtre::experiments {

namespace {

std::string shown(const std::string& v) { return "\"" + v.substr(0, 40) + "\""; }

}  // namespace

std::string number_problem(const std::string& v, double lo, double hi) {
  std::size_t used = 0;
  double x = 0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (v.empty() || used != v.size() || !std::isfinite(x) || x < lo || x > hi)
    return "must be a number in [" + nlohmann::json(lo).dump() + ", " + nlohmann::json(hi).dump() + "], got " + shown(v);
  return "";
}

std::string count_problem(const std::string& v, std::uint64_t hi) {
  std::size_t used = 0;
  unsigned long long x = 0;
  try {
    x = std::stoull(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (v.empty() || v[0] == '-' || v[0] == '+' || used != v.size() || x > hi)
    return "must be an integer in [0, " + std::to_string(hi) + "], got " + shown(v);
  return "";
}

double number_flag(const std::string& flag, const std::string& value, double lo, double hi) {
  if (std::string p = number_problem(value, lo, hi); !p.empty()) throw core::InputError(flag + ": " + p);
  return std::stod(value);
}

std::uint64_t integer_flag(const std::string& flag, const std::string& value, std::uint64_t hi) {
  if (std::string p = count_problem(value, hi); !p.empty()) throw core::InputError(flag + ": " + p);
  return std::stoull(value);
}

nlohmann::json parse_params(const std::vector<std::string>& items) {
  nlohmann::json params = nlohmann::json::object();
  for (const auto& item : items) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw core::InputError("--param: expected KEY=VALUE, got \"" + (item.size() > 60 ? item.substr(0, 60) + "…" : item) + "\"");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    // Parameters are scalars: only a scalar is parsed as JSON (no nested input to recurse on).
    const bool scalar = !value.empty() && value.front() != '[' && value.front() != '{';
    nlohmann::json v =
        scalar ? nlohmann::json::parse(value, nullptr, /*allow_exceptions=*/false) : nlohmann::json(nlohmann::json::value_t::discarded);
    params[key] = v.is_discarded() ? nlohmann::json(value) : v;
  }
  return params;
}

}  // namespace asymtre::experiments

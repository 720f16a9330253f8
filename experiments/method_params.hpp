// Reading a method's --param KEY=VALUE object: every bad value is an InputError naming the key
// ("--param loss: must be in [0, 1], got 2"), and unknown keys are rejected, never ignored.
#pragma once

#include <cstdint>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "asymtre/distributed/simulator.hpp"
#include "asymtre/experiments/methods.hpp"

namespace asymtre::experiments::params {

[[noreturn]] void bad(const std::string& key, const std::string& what);
void reject_unknown(const nlohmann::json& p, const std::set<std::string>& known, const std::string& method);

double number(const nlohmann::json& p, const char* key, double lo, double hi);
double non_negative(const nlohmann::json& p, const char* key);  // finite, >= 0
std::int64_t positive_integer(const nlohmann::json& p, const char* key);
bool boolean(const nlohmann::json& p, const char* key);

// The network keys every simulated method takes: loss, jitter_us, bandwidth_bps.
const std::set<std::string>& network_keys();
// The trial's simulator: its seed and the network keys present in `o.params`.
distributed::SimulatorOptions simulator_options(const MethodOptions& o);

}  // namespace asymtre::experiments::params

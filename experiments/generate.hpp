// `asymtre generate`: scenarios for sweeps, built from a base scenario by core's generators.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "asymtre/core/model.hpp"

namespace asymtre::experiments {

struct GenerateOptions {
  std::string base;     // scenario file or builtin:NAME (--base)
  std::string builtin;  // builtin name (--builtin)
  int copies = 0;       // --copies N: the base team replicated N times
  int random = 0;       // --random N: N robots drawn from the base types
  std::uint64_t seed = 1;
  std::string mix;  // "I=1,II=2": type weights; empty = every base type equally likely
  double cost_jitter = 0.0;
  double probability_jitter = 0.0;
};

// Parses "I=1,II=2" against the scenario's types; throws core::InputError naming --mix.
std::map<std::string, double> parse_mix(const core::Scenario& base, const std::string& mix);

// Throws core::InputError for bad input (naming the flag or file).
core::Scenario generate_scenario(const GenerateOptions& options);

}  // namespace asymtre::experiments

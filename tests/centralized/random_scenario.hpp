// Random scenarios with random type libraries, for property tests and benchmarks (and any other
// suite that wants small random instances: include this header, it only needs asymtre::core).
// Everything is drawn from core::Rng seeded by the caller, so a seed names an instance.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "asymtre/core/generator.hpp"
#include "asymtre/core/model.hpp"
#include "asymtre/core/problem.hpp"
#include "asymtre/core/random.hpp"

namespace asymtre::centralized::testing {

// The generator lives in core (core/generator.hpp), where the soak uses it too; the same seed
// gives the same instance.
using RandomScenarioOptions = core::RandomLibraryOptions;
inline core::Scenario random_scenario(std::uint64_t seed, const RandomScenarioOptions& o = {}) { return core::random_library(seed, o); }

// Size of the brute-force space (choice vectors, ignoring provider combinations), capped.
inline double choice_space(const core::Problem& p) {
  double total = 1.0;
  for (core::RobotIdx r = 0; r < p.size(); ++r) total *= 1.0 + static_cast<double>(p.potential(r).size());
  return total;
}

// Whether some robot has a solution with received items (the interesting case).
inline bool needs_cooperation(const core::Problem& p) {
  for (core::RobotIdx r = 0; r < p.size(); ++r)
    for (const auto& s : p.potential(r))
      if (!s.local() && !p.self_sufficient(r)) return true;
  return false;
}

}  // namespace asymtre::centralized::testing

// The fault flags of `asymtre solve`: every kind of distributed/faults.hpp, plus a
// schedule from a file or from the scenario's own "faults" section. Flags add to the schedule
// the scenario or --faults FILE gives (same order: file/scenario first, then flags).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "asymtre/compare/method.hpp"
#include "asymtre/core/model.hpp"

namespace asymtre::experiments {

struct FaultArgs {
  std::string loss;  // = --param loss=P
  std::string burst, kill_base, faults_file;
  std::vector<std::string> kill, sensor_fail, partition, spike;

  void add_to(CLI::App& command);
  // Fills trial.faults; `loss` is added to `params` as loss=P (a method parameter, so every
  // simulated method checks its range). Throws core::InputError naming the flag or JSON path.
  void apply(const core::Scenario& scenario, compare::Trial& trial, std::vector<std::string>& params) const;
};

}  // namespace asymtre::experiments

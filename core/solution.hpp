// A team solution (DESIGN §2): per robot a chosen potential solution or failure, and for every
// received item its provider.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "asymtre/core/problem.hpp"

namespace asymtre::core {

struct Receipt {
  ReceivedItem item;
  RobotIdx from = kNoRobot;  // kNoRobot (or out of range): unknown provider
  friend bool operator==(const Receipt&, const Receipt&) = default;
};

struct Assignment {
  std::vector<SchemaId> activate;  // PS and MS activations
  std::vector<Receipt> receive;
  friend bool operator==(const Assignment&, const Assignment&) = default;
};

struct TeamSolution {
  std::vector<std::optional<Assignment>> robots;  // nullopt = failed robot
  // Provider ids as written for receipts whose provider is not a robot of the scenario, by
  // (receiver, index in its receive list): solution files only, for the validator's message.
  std::map<std::pair<RobotIdx, std::size_t>, std::string> unknown_providers = {};
  static TeamSolution all_failed(int n) { return TeamSolution{std::vector<std::optional<Assignment>>(static_cast<std::size_t>(n))}; }
  friend bool operator==(const TeamSolution&, const TeamSolution&) = default;
};

// Robot r takes its potential solution `solution`; providers[i] provides its i-th item.
Assignment make_assignment(const Problem& problem, RobotIdx r, int solution, const std::vector<RobotIdx>& providers);

// Index of the potential solution of r that `a` is, or -1.
int find_potential(const Problem& problem, RobotIdx r, const Assignment& a);

}  // namespace asymtre::core

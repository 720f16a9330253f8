// JSON views of core's tables and results, shared by the CLI commands (and by reports).
#pragma once

#include <nlohmann/json.hpp>

#include "core/problem.hpp"
#include "core/validator.hpp"

namespace asymtre::experiments {

// One robot: {id, type, self_sufficient, best_local, schemas: {name: {cost, probability,
// utility}}, solutions: [{activate, receive: [{info, sent, via}], local_utility}]}.
nlohmann::json potential_json(const core::Problem& problem, core::RobotIdx r);

// {scenario, robots (n), w, c_max, robots_potential: [...]} for the given robots (all when empty).
nlohmann::json potential_report(const core::Problem& problem, const std::vector<core::RobotIdx>& robots);

// {valid, violations: [{kind, robot, message}], success, solved, quality, robot_quality: {id: Q_r},
//  coalitions: [[ids...], ...]}; robot is null for violations not about one robot.
nlohmann::json evaluation_json(const core::Problem& problem, const core::Evaluation& evaluation);

// Coalitions as lists of robot indices, in order of their smallest member.
std::vector<std::vector<core::RobotIdx>> coalitions(const core::Evaluation& evaluation);

}  // namespace asymtre::experiments

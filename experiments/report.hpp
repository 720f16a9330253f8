// JSON views of core's tables and results, shared by the CLI commands (and by reports).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/core/problem.hpp"
#include "asymtre/core/validator.hpp"

namespace asymtre::experiments {

// Reports keep their keys in the documented order (nlohmann::json would sort them).
using Json = nlohmann::ordered_json;

// Schema names in reading order: PS, then CS, then MS, each by name ({PS1, PS2, MS1}).
std::vector<std::string> schema_names(const core::Scenario& scenario, const std::vector<core::SchemaId>& ids);

// One robot: {id, type, self_sufficient, best_local, schemas: {name: {cost, probability,
// utility}}, solutions: [{activate, receive: [{info, sent, via}], local_utility}]}.
Json potential_json(const core::Problem& problem, core::RobotIdx r);

// {scenario, robots (n), w, c_max, robots_potential: [...]} for the given robots (all when empty).
Json potential_report(const core::Problem& problem, const std::vector<core::RobotIdx>& robots);

// {valid, violations: [{kind, robot, message}], success, solved, quality, robot_quality: {id: Q_r},
//  coalitions: [[ids...], ...]}; robot is null for violations not about one robot.
Json evaluation_json(const core::Problem& problem, const core::Evaluation& evaluation);

// Coalitions as lists of robot indices, in order of their smallest member.
std::vector<std::vector<core::RobotIdx>> coalitions(const core::Evaluation& evaluation);

}  // namespace asymtre::experiments

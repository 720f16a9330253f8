// What a robot process reports at its end (asymtre-robot --out FILE) and `asymtre team run`
// reads back: its final belief (distributed/belief.hpp: the only input of the team assembly)
// and its figures. Ids are the scenario's indices (information, schema, robot).
//   {"format": "asymtre-robot/1", "method", "robot", "run", "seed",
//    "belief": null | {"own": null | {"activate": [schema], "receive": [{info, sent, via, from}]},
//                      "provides": [{to, info, sent, via}], "waiting": bool},
//    "figures": {messages, bytes, received, operations, solved_at (seconds after its mission start, or null)},
//    "runtime": {reason, team_discovered, discovery_seconds, mission_start_unix_us, wall_seconds,
//                cpu_seconds, clock_rate, losses: [{robot, at}], rejected: {reason: count}}}
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/core/problem.hpp"
#include "asymtre/distributed/belief.hpp"

namespace asymtre::experiments {

inline constexpr const char* kRobotReportFormat = "asymtre-robot/1";

struct RobotReport {
  std::string method;
  int robot = 0;
  int run = 0;
  std::uint64_t seed = 0;
  std::optional<distributed::Belief> belief;  // nullopt: it reports none (departed, no plan)
  std::uint64_t messages = 0, bytes = 0, received = 0, operations = 0;
  std::optional<double> solved_at;  // agent seconds after its mission start
  std::string reason;               // why its runtime ended
  bool team_discovered = false;
  double discovery_seconds = 0.0, wall_seconds = 0.0, clock_rate = 1.0;
  double cpu_seconds = 0.0;  // user + system CPU of the whole process (getrusage)
  std::int64_t mission_start_unix_us = 0;
  std::vector<std::pair<int, double>> losses;  // robots whose liveliness it lost, and when
  nlohmann::json rejected = nlohmann::json::object();
};

nlohmann::json to_json(const RobotReport& report);
// Throws core::InputError "SOURCE: JSON-PATH: problem" for anything malformed or outside the
// problem (ids out of range, a report of another team size).
RobotReport robot_report_from_json(const core::Problem& problem, const nlohmann::json& j, const std::string& source);

}  // namespace asymtre::experiments

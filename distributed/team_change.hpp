// A change of the team during a run (maintenance, Table V's last column): a robot joins, leaves
// or loses a sensor at a given virtual time. Injected by the harness; every protocol applies it
// the same way, and the method boundary judges on the team it leaves (compare/team_judgement.hpp).
#pragma once

#include <string>

#include "asymtre/core/model.hpp"

namespace asymtre::distributed {

enum class TeamChangeKind { kJoin, kLeave, kSensorLoss };
const char* to_string(TeamChangeKind kind);

// One change of the team at virtual time `at` (seconds):
//  Join: `robot` is absent (dead) until `at`, then starts and announces itself;
//  Leave: `robot` announces its departure at `at` (and stops taking part);
//  SensorLoss: `robot` loses sensor `sensor` (scenario sensor id) at `at` and re-announces.
struct TeamChange {
  TeamChangeKind kind = TeamChangeKind::kSensorLoss;
  core::RobotIdx robot = 0;
  core::SensorId sensor = -1;
  double at = 1.0;
  std::string validate(const core::Scenario& scenario) const;  // empty when valid
};

}  // namespace asymtre::distributed

#include "asymtre/distributed/team_change.hpp"

#include <algorithm>
#include <cmath>

namespace asymtre::distributed {

const char* to_string(TeamChangeKind kind) {
  switch (kind) {
    case TeamChangeKind::kJoin:
      return "join";
    case TeamChangeKind::kLeave:
      return "leave";
    case TeamChangeKind::kSensorLoss:
      return "sensor_loss";
  }
  return "unknown";
}

std::string TeamChange::validate(const core::Scenario& scenario) const {
  if (robot < 0 || robot >= static_cast<int>(scenario.team.size()))
    return "change.robot: " + std::to_string(robot) + " is not a robot of the team (0.." +
           std::to_string(static_cast<int>(scenario.team.size()) - 1) + ")";
  if (!std::isfinite(at) || at <= 0.0) return "change.at: " + std::to_string(at) + " must be finite and > 0";
  if (kind == TeamChangeKind::kSensorLoss) {
    const auto& type = scenario.robot_types[static_cast<std::size_t>(scenario.team[static_cast<std::size_t>(robot)].type)];
    if (std::find(type.sensors.begin(), type.sensors.end(), sensor) == type.sensors.end())
      return "change.sensor: robot " + scenario.team[static_cast<std::size_t>(robot)].id + " has no sensor " +
             (sensor >= 0 && sensor < static_cast<int>(scenario.sensors.size()) ? scenario.sensors[static_cast<std::size_t>(sensor)]
                                                                                : std::to_string(sensor));
  }
  return "";
}

}  // namespace asymtre::distributed

#include "asymtre/distributed/robot_knowledge.hpp"

#include <cmath>

#include "asymtre/distributed/knowledge_base.hpp"

namespace asymtre::distributed {

std::string RobotKnowledge::validate() const {
  if (library.team.size() > 1) return "library.team: must hold exactly this robot (none for a station)";
  if (library.faults || library.world) return "library: must hold neither the trial's faults nor the world";
  if (self < 0) return "self: must be >= 0";
  if (team_size < 1) return "team_size: must be >= 1";
  if (is_station() != (self >= team_size))
    return is_station() ? "self: a station node's id must be >= team_size" : "team_size: must be > self";
  if (!std::isfinite(c_max) || c_max < 0.0) return "c_max: must be finite and >= 0";
  return "";
}

RobotKnowledge knowledge_of(const core::Problem& team, core::RobotIdx r) {
  RobotKnowledge k;
  k.library = team.scenario();
  k.library.team = {team.scenario().team.at(static_cast<std::size_t>(r))};
  // Not the trial's future (its faults) nor the world the team moves in: what the world does to
  // the robot reaches it as events.
  k.library.faults.reset();
  k.library.world.reset();
  k.self = r;
  k.team_size = team.size();
  k.c_max = team.c_max();
  return k;
}

RobotKnowledge station_knowledge(const core::Problem& team, RobotId node) {
  RobotKnowledge k;
  k.library = team.scenario();
  k.library.team.clear();
  k.self = node;
  k.team_size = team.size();
  k.c_max = team.c_max();
  return k;
}

core::Problem own_problem(const RobotKnowledge& knowledge) { return core::Problem(knowledge.library, knowledge.c_max); }

capwire::Capability own_capability(const RobotKnowledge& knowledge, std::uint32_t epoch) {
  return capability_of(knowledge.library, knowledge.robot(), knowledge.self, epoch);
}

}  // namespace asymtre::distributed

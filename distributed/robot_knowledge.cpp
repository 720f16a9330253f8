#include "asymtre/distributed/robot_knowledge.hpp"

#include <cmath>

namespace asymtre::distributed {

std::string RobotKnowledge::validate() const {
  if (library.team.size() != 1) return "library.team: must hold exactly this robot";
  if (self < 0) return "self: must be >= 0";
  if (team_size < 1 || self >= team_size) return "team_size: must be > self";
  if (!std::isfinite(c_max) || c_max < 0.0) return "c_max: must be finite and >= 0";
  return "";
}

RobotKnowledge knowledge_of(const core::Problem& team, core::RobotIdx r) {
  RobotKnowledge k;
  k.library = team.scenario();
  k.library.team = {team.scenario().team.at(static_cast<std::size_t>(r))};
  k.self = r;
  k.team_size = team.size();
  k.c_max = team.c_max();
  return k;
}

core::Problem own_problem(const RobotKnowledge& knowledge) { return core::Problem(knowledge.library, knowledge.c_max); }

capwire::Capability own_capability(const RobotKnowledge& knowledge, std::uint32_t epoch) {
  const core::Robot& robot = knowledge.robot();
  const core::RobotType& type = knowledge.library.robot_types.at(static_cast<std::size_t>(robot.type));
  capwire::Capability c;
  c.robot = knowledge.self;
  c.epoch = epoch;
  for (auto s : type.sensors) c.sensors.push_back(static_cast<std::uint32_t>(s));
  for (auto s : type.schemas) c.schemas.push_back(static_cast<std::uint32_t>(s));
  for (const auto& [schema, o] : robot.overrides) {
    if (!o.cost && !o.probability) continue;
    capwire::Override w;
    w.schema = static_cast<std::uint32_t>(schema);
    if (o.cost) w.cost = o.cost->value;
    if (o.probability) w.probability = o.probability->value;
    c.overrides.push_back(w);
  }
  return c;
}

}  // namespace asymtre::distributed

// What one robot knows when it starts (DESIGN §4a: protocol agents are actors): its own robot
// (type, sensors, schemas, overrides), the schema library every robot is programmed with
// (information types, schemas, robot types, levels), the task and the team parameters, and
// Eq. 2's normaliser C_max. Nothing about the other robots: those it learns from messages.
//
// A runner builds one RobotKnowledge per robot with knowledge_of() (that is deployment: what
// an operator programs onto each robot) and hands it to the agent's constructor; the agent
// never sees the team's core::Problem. A base station that is no robot gets
// station_knowledge(): the same library and parameters, no robot of its own.
#pragma once

#include <cstdint>
#include <string>

#include "asymtre/core/model.hpp"
#include "asymtre/core/problem.hpp"
#include "asymtre/distributed/capability_wire.hpp"
#include "asymtre/distributed/runtime.hpp"

namespace asymtre::distributed {

struct RobotKnowledge {
  // The library with a team of one: this robot (its id, type and overrides); a station node's
  // team is empty. No "world" and no "faults" section.
  core::Scenario library;
  RobotId self = 0;    // this robot's node id in the runtime (its team index; a station: >= team_size)
  int team_size = 0;   // the roster size the robot is deployed with (who to wait for)
  double c_max = 0.0;  // Eq. 2's normaliser, the same on every robot of the team

  bool is_station() const { return library.team.empty(); }
  const core::Robot& robot() const { return library.team.front(); }  // not for a station
  std::string validate() const;                                      // empty when valid
};

// What robot r of `team` is programmed with.
RobotKnowledge knowledge_of(const core::Problem& team, core::RobotIdx r);
// What a base station with node id `node` (>= team.size(): no robot of the team) is programmed
// with: the library, the team's parameters, C_max and roster size, no robot.
RobotKnowledge station_knowledge(const core::Problem& team, RobotId node);

// The robot's own model: a one-robot core::Problem (robot index 0 is this robot) whose
// potential solutions, utilities and services are exactly its rows of the team's problem.
core::Problem own_problem(const RobotKnowledge& knowledge);

// The robot's capability as it announces it (capability_wire.hpp): sensors, schemas, overrides.
capwire::Capability own_capability(const RobotKnowledge& knowledge, std::uint32_t epoch = 0);

}  // namespace asymtre::distributed

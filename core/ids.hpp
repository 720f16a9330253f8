// Dense integer ids of a scenario's elements (core/model.hpp), in a header of their own so that
// the section types a Scenario holds (fault_schedule.hpp, world_spec.hpp) can name them.
#pragma once

namespace asymtre::core {

using InfoId = int;
using SensorId = int;
using SchemaId = int;
using TypeId = int;
using RobotIdx = int;

inline constexpr RobotIdx kNoRobot = -1;

struct Scenario;

}  // namespace asymtre::core

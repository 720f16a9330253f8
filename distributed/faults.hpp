// Faults as the simulator sees them: the schedule description is core's (core/fault_schedule.hpp,
// read and checked where it is written); what the simulator applied is this folder's.
#pragma once

#include <string>

#include "asymtre/core/fault_schedule.hpp"
#include "asymtre/core/model.hpp"
#include "asymtre/distributed/runtime.hpp"

namespace asymtre::distributed {

using core::BurstLoss;
using core::FaultSchedule;
using core::kMaxFaultEntries;
using core::LatencySpike;
using core::moment_name;
using core::parse_burst;
using core::parse_fault_schedule;
using core::parse_kill;
using core::parse_moment;
using core::parse_partition;
using core::parse_sensor_fail;
using core::parse_spike;
using core::parse_when;
using core::Partition;
using core::RobotDeath;
using core::SensorFailure;
using core::When;

// One fault the simulator applied (or could not apply), in time order.
struct AppliedFault {
  enum class Kind { kDeath, kRevival, kSensorFailure, kPartitionStart, kPartitionHeal, kSpikeStart, kSpikeEnd };
  Kind kind = Kind::kDeath;
  double at = 0.0;  // virtual seconds
  RobotId robot = kBroadcast;
  core::SensorId sensor = -1;
  std::string when;  // the schedule's When, e.g. "after_confirm+0.5"
};
const char* to_string(AppliedFault::Kind kind);

}  // namespace asymtre::distributed

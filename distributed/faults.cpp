#include "asymtre/distributed/faults.hpp"

namespace asymtre::distributed {

const char* to_string(AppliedFault::Kind kind) {
  switch (kind) {
    case AppliedFault::Kind::kDeath:
      return "death";
    case AppliedFault::Kind::kRevival:
      return "revival";
    case AppliedFault::Kind::kSensorFailure:
      return "sensor_failure";
    case AppliedFault::Kind::kPartitionStart:
      return "partition";
    case AppliedFault::Kind::kPartitionHeal:
      return "partition_heal";
    case AppliedFault::Kind::kSpikeStart:
      return "latency_spike";
    case AppliedFault::Kind::kSpikeEnd:
      return "latency_spike_end";
  }
  return "unknown";
}

}  // namespace asymtre::distributed

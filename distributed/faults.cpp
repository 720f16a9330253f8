#include "asymtre/distributed/faults.hpp"

namespace asymtre::distributed {

const char* to_string(AppliedFault::Kind kind) {
  switch (kind) {
    case AppliedFault::Kind::Death: return "death";
    case AppliedFault::Kind::Revival: return "revival";
    case AppliedFault::Kind::SensorFailure: return "sensor_failure";
    case AppliedFault::Kind::PartitionStart: return "partition";
    case AppliedFault::Kind::PartitionHeal: return "partition_heal";
    case AppliedFault::Kind::SpikeStart: return "latency_spike";
    case AppliedFault::Kind::SpikeEnd: return "latency_spike_end";
  }
  return "unknown";
}

}  // namespace asymtre::distributed

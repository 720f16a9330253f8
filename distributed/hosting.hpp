// What every host of a team does alike, whatever its clock (not installed): when a robot
// starts, and the count of a rejected message.
#pragma once

#include <cstddef>

#include "asymtre/distributed/simulator.hpp"

namespace asymtre::distributed {

// Robot `robot`'s start on the host's clock: its start time plus the start offset drawn for it
// from the seed (NetworkOptions::start_offset_max).
Time start_time(const SimulatorOptions& options, std::size_t robot);

// A message rejected at `receiver`, counted there and in the run's totals.
void tally_rejection(RobotStats& receiver, SimulationSummary& totals, Rejection reason);

}  // namespace asymtre::distributed

// Scenarios compiled into the library, so the CLI and tests have a default without files.
#pragma once

#include <string>

namespace asymtre::core {

// The paper's simple case (Sec. IV.B, Table IV with PS4 -> F1): five robots of types
// I, II, II, III, IV. Identical to experiments/scenarios/transport_simple.json (a test checks).
const std::string& transport_simple_json();

// A target-tracking library (not in the paper; the soak's tracking teams): two motor schemas in
// the task (follow the target, report its global position), the follow schema with two input
// alternatives (the target seen, or its global position and one's own), chains (an "eye" robot
// localizes from a guide's G and its own R, then computes W for a "blind" or "bare" robot), and
// a coalition cap of 3. Types: scout (laser, camera), tracker (gps, camera), blind (gps), eye
// (camera), bare (comm only).
const std::string& tracking_json();

}  // namespace asymtre::core

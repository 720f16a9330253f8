// Scenarios compiled into the library, so the CLI and tests have a default without files.
#pragma once

#include <string>

namespace asymtre::core {

// The paper's simple case (Sec. IV.B, Table IV with PS4 -> F1): five robots of types
// I, II, II, III, IV. Identical to experiments/scenarios/transport_simple.json (a test checks).
const std::string& transport_simple_json();

}  // namespace asymtre::core

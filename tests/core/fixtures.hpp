// Scenarios built in code for the core tests: the paper's Fig. 1 example and the transport task.
#pragma once

#include <cstdint>

#include "asymtre/core/builder.hpp"
#include "asymtre/core/generator.hpp"

namespace asymtre::core::testing {

// Fig. 1: MS1 needs F1 and F2; PS2 makes F1 from F3, which comes from PS1 (ES1) or CS1; PS3
// makes F2 from ES2, or CS2 receives it.
inline Scenario fig1(bool both_sensors = true) {
  ScenarioBuilder b("fig1");
  b.info("F1")
      .info("F2")
      .info("F3")
      .info("F4")
      .ps("PS1", {"ES1"}, {{}}, {"F3"}, 1, 0.9)
      .ps("PS2", {}, {{"F3"}}, {"F1"}, 1, 0.9)
      .ps("PS3", {"ES2"}, {{}}, {"F2"}, 1, 0.9)
      .cs("CS1", {"comm"}, {{"F3", "F3"}}, 1, 0.9)
      .cs("CS2", {"comm"}, {{"F2", "F2"}}, 1, 0.9)
      .ms("MS1", {}, {{"F1", "F2"}}, {"F4"}, 0, 0.9);
  if (both_sensors) b.type("R", {"ES1", "ES2", "comm"}, {"PS1", "PS2", "PS3", "CS1", "CS2", "MS1"});
  else b.type("R", {"ES2", "comm"}, {"PS1", "PS2", "PS3", "CS1", "CS2", "MS1"});
  return b.robot("r1", "R").task({"MS1"}).build();
}

// Table IV with the default levels (cost none/low/medium/high = 0/1/2/3, probability
// none/low/medium/high = 1.0/0.5/0.7/0.9), PS4 -> F1.
inline ScenarioBuilder transport_builder() {
  ScenarioBuilder b("transport-simple");
  b.info("F1")
      .info("F2", true)
      .info("F3", true)
      .info("F4")
      .info("F5")
      .ps("PS1", {"laser"}, {{}}, {"F1"}, 3, 0.9)
      .ps("PS2", {}, {{}}, {"F4"}, 0, 1.0)
      .ps("PS3", {"camera"}, {{}}, {"F3"}, 2, 0.7)
      .ps("PS4", {"camera"}, {{"F2", "F3"}}, {"F1"}, 2, 0.7)
      .ps("PS5", {"camera"}, {{"F1", "F3"}}, {"F2"}, 2, 0.7)
      .cs("CS1", {"comm"}, {{"F1", "F2"}, {"F2", "F1"}}, 1, 0.9)
      .ms("MS1", {}, {{"F1", "F4"}}, {"F5"}, 0, 0.9)
      .type("I", {"laser", "comm"}, {"PS1", "PS2", "CS1", "MS1"})
      .type("II", {"comm"}, {"PS2", "CS1", "MS1"})
      .type("III", {"camera", "comm"}, {"PS2", "PS3", "PS4", "PS5", "CS1", "MS1"})
      .type("IV", {"laser", "camera", "comm"}, {"PS1", "PS2", "PS3", "PS4", "PS5", "CS1", "MS1"})
      .task({"MS1"});
  Parameters p;
  p.w = 0.5;
  p.max_to_help = 2;
  p.coalition_penalty = 0.05;
  b.parameters(p);
  return b;
}

// The paper's simple case: r1 I, r2 II, r3 II, r4 III, r5 IV.
inline Scenario transport_simple(int k = 2) {
  auto b = transport_builder();
  Parameters p;
  p.max_to_help = k;
  p.coalition_penalty = 0.05;
  b.parameters(p);
  return b.robot("r1", "I").robot("r2", "II").robot("r3", "II").robot("r4", "III").robot("r5", "IV").build();
}

// A random team of n robots of the transport types (k = 2) with cost and probability jitter 0.3,
// so that every robot is a class of its own: the heterogeneous teams of the exact-search tests
// and benchmarks, named by (n, seed).
inline Scenario jittered_transport_team(int n, std::uint64_t seed) {
  RandomTeamOptions r;
  r.n = n;
  r.seed = seed;
  r.cost_jitter = r.probability_jitter = 0.3;
  return random_team(transport_simple(2), r);
}

}  // namespace asymtre::core::testing

// Checked-in traces of central and replicated on the simple case (beside asymtre-d's in
// asymtre_d_test.cpp), so a change of either protocol's behaviour shows up as a reviewable
// diff. Regenerate deliberately with ASYMTRE_UPDATE_GOLDEN=1 and review the diff.
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/central_protocol.hpp"
#include "asymtre/distributed/replicated_protocol.hpp"
#include "asymtre/distributed/trace.hpp"

namespace asymtre::distributed {
namespace {

SimulatorOptions seed42() {
  SimulatorOptions so;
  so.seed = 42;
  so.network.jitter = Jitter::uniform(milliseconds(2));
  return so;
}

// The execution phase on for 2 s of mission: capabilities, the plan, acknowledgements and the
// first heartbeats.
ExecutionOptions short_mission() {
  ExecutionOptions e;
  e.enabled = true;
  e.duration = 2.0;
  return e;
}

void expect_golden(const TraceSink& sink, const std::string& name) {
  std::string text;
  for (const auto& l : sink.lines) text += l + "\n";
  const std::string path = std::string(ASYMTRE_TEST_DATA) + "/golden/" + name;
  if (std::getenv("ASYMTRE_UPDATE_GOLDEN")) std::ofstream(path) << text;
  std::ifstream in(path);
  ASSERT_TRUE(in) << "missing " << path;
  std::stringstream golden;
  golden << in.rdbuf();
  EXPECT_EQ(text, golden.str());
}

TEST(GoldenTrace, CentralSimpleCaseByteForByte) {
  const core::Problem p(core::parse_scenario(core::transport_simple_json()));
  CentralOptions o;
  o.execution = short_mission();
  TraceSink sink;
  const PlanningResult r = run_central(p, o, seed42(), jsonl_trace(sink));
  ASSERT_TRUE(r.evaluation.success);
  expect_golden(sink, "central_simple_case_seed42.jsonl");
}

TEST(GoldenTrace, ReplicatedSimpleCaseByteForByte) {
  const core::Problem p(core::parse_scenario(core::transport_simple_json()));
  ReplicatedOptions o;
  o.execution = short_mission();
  TraceSink sink;
  const PlanningResult r = run_replicated(p, o, seed42(), jsonl_trace(sink));
  ASSERT_TRUE(r.evaluation.success);
  expect_golden(sink, "replicated_simple_case_seed42.jsonl");
}

}  // namespace
}  // namespace asymtre::distributed

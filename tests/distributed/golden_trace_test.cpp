// Checked-in traces of the three protocols on the simple case, so a change of a protocol's
// behaviour shows up as a reviewable diff. Regenerate deliberately with ASYMTRE_UPDATE_GOLDEN=1
// and review the diff.
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/asymtre_d.hpp"
#include "asymtre/distributed/central_protocol.hpp"
#include "asymtre/distributed/replicated_protocol.hpp"
#include "asymtre/distributed/trace.hpp"
#include "tests/distributed/judged_run.hpp"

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

// ASyMTRe-D, the paper's negotiation, order r4 r2 r1 r5 r3.
TEST(GoldenTrace, SimpleCaseByteForByte) {
  const core::Problem p(core::parse_scenario(core::transport_simple_json()));
  ASSERT_EQ(p.scenario().parameters.max_to_help, 2);
  TraceSink sink;
  const JudgedNegotiation r = judged_asymtre_d(p, {}, seed42(), StartOrder{{3, 1, 0, 4, 2}, 0.1}, &sink);
  ASSERT_TRUE(r.evaluation.success);
  expect_golden(sink, "simple_case_seed42.jsonl");
}

TEST(GoldenTrace, CentralSimpleCaseByteForByte) {
  const core::Problem p(core::parse_scenario(core::transport_simple_json()));
  CentralOptions o;
  o.execution = short_mission();
  TraceSink sink;
  const JudgedPlanning r = judged_central(p, o, seed42(), jsonl_trace(sink));
  ASSERT_TRUE(r.evaluation.success);
  expect_golden(sink, "central_simple_case_seed42.jsonl");
}

TEST(GoldenTrace, ReplicatedSimpleCaseByteForByte) {
  const core::Problem p(core::parse_scenario(core::transport_simple_json()));
  ReplicatedOptions o;
  o.execution = short_mission();
  TraceSink sink;
  const JudgedPlanning r = judged_replicated(p, o, seed42(), jsonl_trace(sink));
  ASSERT_TRUE(r.evaluation.success);
  expect_golden(sink, "replicated_simple_case_seed42.jsonl");
}

}  // namespace
}  // namespace asymtre::distributed

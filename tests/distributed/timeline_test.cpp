// The belief timeline (the snapshots of distributed/timeline.hpp, judged by
// compare::timeline_judge): what the samples say at the moments that matter, that sampling does
// not change the run, and the recovery read from it.
#include <gtest/gtest.h>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/asymtre_d.hpp"
#include "asymtre/distributed/central_protocol.hpp"
#include "asymtre/distributed/replicated_protocol.hpp"
#include "asymtre/distributed/timeline.hpp"
#include "tests/distributed/judged_run.hpp"

namespace asymtre::compare {
void PrintTo(const TimelineSample& s, std::ostream* os) {
  *os << "{" << s.at << ", " << s.live << ", " << s.believe_solved << ", " << s.solved << "}";
}
}  // namespace asymtre::compare

namespace asymtre::distributed {

namespace {

core::Problem simple_team() { return core::Problem(core::parse_scenario(core::transport_simple_json())); }

AsymtreDOptions executing() {
  AsymtreDOptions o;
  o.execution.enabled = true;  // period 0.5 s, detection 1.5 s, mission end 20 s
  return o;
}

const compare::TimelineSample& last_before(const compare::BeliefTimeline& t, double at) {
  const compare::TimelineSample* out = &t.samples.front();
  for (const auto& s : t.samples)
    if (s.at < at - 1e-9) out = &s;
  return *out;
}

const compare::TimelineSample& at_or_after(const compare::BeliefTimeline& t, double at) {
  for (const auto& s : t.samples)
    if (s.at >= at - 1e-9) return s;
  return t.samples.back();
}

TEST(BeliefTimeline, ReadsRecoveryAndSettlingFromTheSamples) {
  compare::BeliefTimeline t;
  t.period = 0.5;
  t.samples = {{0.0, 5, 0, 0}, {0.5, 5, 5, 5}, {1.0, 4, 4, 2}, {1.5, 4, 4, 2}, {2.0, 4, 3, 3}, {2.5, 4, 4, 4}, {3.0, 4, 4, 4}};
  EXPECT_EQ(t.all_solved_from(0.0), 0.5);
  EXPECT_EQ(t.all_solved_from(0.75), 2.5);
  EXPECT_EQ(t.settled_after(0.75), 2.5);
  EXPECT_EQ(t.settled_after(2.75), 2.75);  // nothing changes after it
  EXPECT_FALSE(t.all_solved_from(3.5));
  EXPECT_FALSE(t.settled_after(3.5));
  EXPECT_EQ(t.to_json()["samples"][2], nlohmann::json({1.0, 4, 4, 2}));
}

// r5 (type IV) dies at 3 s while it guides r2 and r3: at once they are no longer solved although
// they still believe it; after the detection timeout, a second chance and one re-negotiation
// every survivor is solved again (r1 helps r4, r4 helps r2 and r3).
TEST(BeliefTimeline, HelperDeathShowsBeliefAheadOfTruthUntilRecovery) {
  const core::Problem p = simple_team();
  SimulatorOptions plain;
  plain.network.outages = {{4, seconds(3.0), std::nullopt}};
  SimulatorOptions sampled = plain;
  sampled.timeline_period = 0.05;
  const JudgedNegotiation a = judged_asymtre_d(p, executing(), plain);
  const JudgedNegotiation r = judged_asymtre_d(p, executing(), sampled);
  EXPECT_TRUE(a.timeline.empty());
  // Sampling only reads: the same run.
  EXPECT_EQ(r.network.messages_sent, a.network.messages_sent);
  EXPECT_EQ(r.network.deliveries, a.network.deliveries);
  EXPECT_EQ(r.network.final_time, a.network.final_time);
  EXPECT_EQ(r.evaluation.quality, a.evaluation.quality);
  ASSERT_FALSE(r.timeline.empty());
  EXPECT_EQ(r.timeline.period, 0.05);
  EXPECT_EQ(r.timeline.samples.front(), (compare::TimelineSample{0.0, 5, 0, 0}));
  const compare::TimelineSample before = last_before(r.timeline, 3.0);
  EXPECT_GT(before.at, 2.0);
  EXPECT_EQ(before.live, 5);
  EXPECT_EQ(before.solved, 5);
  EXPECT_EQ(before.believe_solved, 5);
  EXPECT_EQ(at_or_after(r.timeline, 3.0), (compare::TimelineSample{3.0, 4, 4, 2}));
  EXPECT_EQ(r.timeline.samples.back().live, 4);
  EXPECT_EQ(r.timeline.samples.back().solved, 4);
  EXPECT_EQ(r.timeline.samples.back().believe_solved, 4);
  EXPECT_LE(r.timeline.samples.back().at, to_seconds(r.network.final_time));
  const auto back = r.timeline.all_solved_from(3.0);
  ASSERT_TRUE(back && r.recovery_time);
  // The same recovery as the robots' own "solved" marks, to one sample.
  EXPECT_NEAR(*back - 3.0, *r.recovery_time, 0.05 + 1e-9);
  for (const auto& s : r.timeline.samples) EXPECT_LE(s.solved, s.live);
}

// Central: the helper dies 2 s into its execution; the base re-plans after the detection
// timeout. Replicated: each robot re-plans locally. Both solve every survivor again.
TEST(BeliefTimeline, CentralAndReplicatedRecoverFromAHelperDeath) {
  const core::Problem p = simple_team();
  SimulatorOptions sim;
  sim.timeline_period = 0.05;
  sim.faults.deaths.push_back({4, When{Moment::kExecuting, 2.0}, std::nullopt});
  CentralOptions c;
  c.execution.enabled = true;
  ReplicatedOptions rep;
  rep.execution.enabled = true;
  for (const JudgedPlanning& r : {judged_central(p, c, sim), judged_replicated(p, rep, sim)}) {
    SCOPED_TRACE(r.method);
    ASSERT_EQ(r.network.faults.size(), 1U);
    const double died = r.network.faults[0].at;
    const compare::TimelineSample& just_after = at_or_after(r.timeline, died);
    EXPECT_EQ(just_after.live, 4);
    EXPECT_EQ(just_after.believe_solved, 4);
    EXPECT_LT(just_after.solved, 4);
    const auto back = r.timeline.all_solved_from(died);
    ASSERT_TRUE(back);
    EXPECT_GT(*back - died, 1.0);  // not before the detection timeout (1.5 s after its last heartbeat)
    EXPECT_LT(*back - died, 1.5 + 0.2);
    EXPECT_EQ(r.timeline.samples.back().solved, 4);
  }
}

}  // namespace
}  // namespace asymtre::distributed

#include "asymtre/compare/soak.hpp"

#include <gtest/gtest.h>

#include <iostream>

#include "asymtre/compare/method.hpp"
#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/faults.hpp"

namespace asymtre::compare {
namespace {

// The bounded soak of ./test.sh: random scenarios (3–8 robots, k, caps, λ, jitter), random fault
// schedules (loss, bursts, deaths and revivals at times and protocol moments, sensor failures,
// partitions, base death), every simulated method. No run may break an invariant. The full
// soak is `asymtre soak --count 1000` (README).
TEST(Soak, HundredRandomFaultSchedules) {
  SoakOptions o;
  o.count = 100;
  o.seed = 20261216;
  o.threads = 2;
  const SoakSummary s = run_soak(o);
  EXPECT_EQ(s.trials, 100);
  EXPECT_EQ(s.runs, 300);
  EXPECT_GT(s.faults_applied, 300u);  // the schedules do strike (626 at this seed)
  int errors = 0;
  for (const SoakFailure& f : s.failures) {
    errors += !f.error.empty();
    std::cerr << "soak: trial " << f.trial << " " << f.method << " seed " << f.seed << " scenario " << f.scenario.dump() << " faults "
              << f.faults.dump() << ": " << (f.error.empty() ? f.violations.front() : f.error) << "\n";
  }
  EXPECT_EQ(errors, 0);  // every run ends with a result
  EXPECT_EQ(s.failures.size(), 0u);  // no method breaks an invariant (listed above if one does)
}

// --- Regressions: the smallest case of each root cause the soak found (paper simple case) -------

const core::Problem& simple() {
  static const core::Problem p(core::parse_scenario(core::transport_simple_json()));
  return p;
}

// Runs `method` on the simple case under `faults` (JSON as in a scenario's "faults") and returns
// the invariants it broke.
std::vector<std::string> broken(const std::string& method, const char* faults, nlohmann::json params = nlohmann::json::object(),
                                std::uint64_t seed = 1) {
  Trial t;
  t.seed = seed;
  t.faults = distributed::parse_fault_schedule(nlohmann::json::parse(faults), simple().scenario(), "faults");
  const Result r = run_method(*builtin_methods().find(method), simple(), params, t);
  return r.invariant_violations;
}

// A sensor that fails while its robot is dead stays broken: the revived robot must know it (the
// runtime told nobody, so every method's revived r1 believed in a plan using its laser).
TEST(SoakRegression, SensorLostWhileDeadIsKnownOnRevival) {
  for (const char* m : {"asymtre-d", "central", "replicated"})
    EXPECT_EQ(broken(m, R"({"deaths": [{"robot": "r1", "at": 0.5, "revive_after": 2}],
                            "sensor_failures": [{"robot": "r1", "sensor": "laser", "at": 1}]})"),
              std::vector<std::string>{})
        << m;
}

// Replicated: a robot revived before its first plan lost its collect-window timer with its
// death, and with a dead team-mate it never learned the whole roster: it waited for ever.
TEST(SoakRegression, ReplicatedRevivedBeforeItsFirstPlanPlans) {
  EXPECT_EQ(broken("replicated", R"({"deaths": [{"robot": "r1", "at": "before_negotiation"},
                                               {"robot": "r2", "at": "mid_negotiation", "revive_after": 3}]})"),
            std::vector<std::string>{});
}

// Central and replicated: plans that differ at the end (a plan's every copy lost, suspicions
// that differ between robots) left receivers believing in help their providers did not plan.
// Plans now freeze one detection timeout after the mission end and a robot believes it is solved
// only once its providers announced the same plan, confirmed (planning_node.hpp).
TEST(SoakRegression, ReplicatedPlansConfirmedAtTheEnd) {
  // Seed 8: r2 believed in a plan its provider no longer held (30 % loss, bursts).
  EXPECT_EQ(broken("replicated", R"({"burst": {"p_enter_bad": 0.05, "p_leave_bad": 0.3, "loss_bad": 0.9}})", {{"loss", 0.3}}, 8),
            std::vector<std::string>{});
}

// Central with its base dead: a robot that loses a sensor gets no new plan; it kept believing in
// the old one (which needed the sensor). Its plan is void until a new one comes.
TEST(SoakRegression, CentralPlanVoidAfterASensorLossWithoutBase) {
  EXPECT_EQ(broken("central", R"({"base_death": {"at": "after_confirm", "delay": 0.5},
                                  "sensor_failures": [{"robot": "r5", "sensor": "camera", "at": 3}]})"),
            std::vector<std::string>{});
}

// ASyMTRe-D: a helper re-negotiated (cancelling its receivers; one cancellation lost), and that
// receiver's re-sent confirmation of the old offer was honoured once the helper was solved again
// through other robots: a cycle of help (r3 -> r4 -> r6 -> r3). Soak trial 998 at master seed 1
// (7 robots, k = 1, 30 % loss, r1 dies after confirming).
TEST(SoakRegression, AsymtreDRefusesOffersMadeBeforeItRenegotiated) {
  SoakOptions o;
  o.first = 998;
  o.count = 1;
  o.seed = 1;
  o.methods = {"asymtre-d"};
  const SoakSummary s = run_soak(o);
  EXPECT_EQ(s.runs, 1);
  EXPECT_TRUE(s.failures.empty()) << (s.failures.empty() ? "" : s.failures.front().violations.front());
}

// Replicated (resilience_moment, r5 killed as it holds its first plan, 1.6 ms in): r5 died with
// its capability in flight, which reached r3 and r4 only; r2 learned it forwarded, never heard
// r5, so never watched it, and planned with the dead r5 to the end (failing unconfirmed). A
// robot known second-hand is now watched like one heard directly: every survivor is solved.
TEST(SoakRegression, ReplicatedWatchesARobotKnownOnlySecondHand) {
  Trial t;
  t.seed = 11;
  t.faults = distributed::parse_fault_schedule(nlohmann::json::parse(R"({"deaths": [{"robot": "r5", "at": "after_confirm"}]})"),
                                               simple().scenario(), "faults");
  const Result r = run_method(*builtin_methods().find("replicated"), simple(), {{"jitter_us", 2000}}, t);
  EXPECT_EQ(r.invariant_violations, std::vector<std::string>{});
  ASSERT_EQ(r.summary.solution.robots.size(), 5u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_TRUE(r.summary.solution.robots[i].has_value()) << "r" << i + 1;
}

// One run of the soak (asymtre-d unless told): trial `trial` at master seed `seed`; the
// invariants it broke.
std::vector<std::string> soak_broken(int trial, std::uint64_t seed, const std::string& method = "asymtre-d") {
  SoakOptions o;
  o.first = trial;
  o.count = 1;
  o.seed = seed;
  o.methods = {method};
  const SoakSummary s = run_soak(o);
  EXPECT_EQ(s.runs, 1);
  return s.failures.empty() ? std::vector<std::string>{} : s.failures.front().violations;
}

// ASyMTRe-D: a provider's withdrawal lost near the mission end left its receiver believing in
// help nobody gave (its second detection would have come after the end): belief_mismatch.
// Streams now run two detection timeouts past the end with a confirmed bit; a robot believes it
// is solved only once every provider streamed confirmed (soak trials 242 and 905, master seed 1).
TEST(SoakRegression, AsymtreDUnconfirmedAtTheEndReportsFailure) {
  EXPECT_EQ(soak_broken(242, 1), std::vector<std::string>{});
  EXPECT_EQ(soak_broken(905, 1), std::vector<std::string>{});
}

// ASyMTRe-D under a coalition cap: the cap is checked against each robot's overheard helps graph;
// a confirmation lost to the two robots that later joined (trial 470: r1's confirmation of r7,
// lost to r4 and r5; r5 then helped r4: a coalition of 4 over a cap of 3), or forgotten by a
// revived robot (test-seed trial 28), was never learned. Streams now go to everyone under a cap,
// so every view learns each standing edge within a period.
TEST(SoakRegression, AsymtreDStreamsRepairTheHelpsGraphUnderACap) {
  EXPECT_EQ(soak_broken(470, 1), std::vector<std::string>{});
  EXPECT_EQ(soak_broken(28, 20261216), std::vector<std::string>{});
}

// Central: r4 lost its laser at the start, the base's first plan (from r4's first capability)
// reached it as it died, the newer plan was lost while it was dead and the base died before it
// came back: the revived r4 believed in a plan that needs the laser. A plan whose own part the
// robot's current sensors cannot run is void (soak master seed 3, trial 624).
TEST(SoakRegression, CentralPlanFromBeforeASensorLossIsVoid) {
  EXPECT_EQ(soak_broken(624, 3, "central"), std::vector<std::string>{});
}

TEST(Soak, SameReportWhateverTheThreads) {
  SoakOptions o;
  o.count = 6;
  o.seed = 3;
  o.threads = 1;
  const auto one = run_soak(o).to_json();
  o.threads = 3;
  EXPECT_EQ(run_soak(o).to_json(), one);
}

// The summary folds each trial in as it ends (memory does not grow with --count): progress sees
// every count from 1 to the end once, in order, whatever the threads.
TEST(Soak, ProgressCountsEveryTrialOnce) {
  SoakOptions o;
  o.count = 5;
  o.seed = 3;
  o.threads = 2;
  o.methods = {"central"};
  std::vector<int> seen;
  o.progress = [&](int done, int total) {
    EXPECT_EQ(total, 5);
    seen.push_back(done);
  };
  const SoakSummary s = run_soak(o);
  EXPECT_EQ(seen, (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_EQ(s.runs, 5);
  EXPECT_EQ(s.violations, s.failures.size());
  EXPECT_EQ(s.to_json()["violations"], s.violations);
}

TEST(Soak, RejectsBadOptions) {
  SoakOptions o;
  o.count = 0;
  EXPECT_EQ(o.validate(), "--count: 0 is not in [1, 1000000]");
  o.count = 1;
  o.methods = {"exact"};
  EXPECT_EQ(o.validate(), "--method: exact runs on no network (the soak needs a simulated method)");
  o.methods = {"nope"};
  EXPECT_THROW(run_soak(o), core::InputError);
}

}  // namespace
}  // namespace asymtre::compare

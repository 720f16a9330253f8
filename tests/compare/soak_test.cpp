#include "asymtre/compare/soak.hpp"

#include <gtest/gtest.h>

#include <iostream>

#include "asymtre/compare/method.hpp"
#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/faults.hpp"

namespace asymtre::compare {
namespace {

// The bounded soak of ./test.sh: random scenarios of three families (transport teams of 3–8
// robots, random schema libraries with alternatives, chains and caps, tracking teams with two
// motor schemas), k, caps, λ, jitter; the resilience studies' loss levels (0–50 %) and bursts
// (L = 1–16); random fault schedules (deaths and revivals at times and protocol moments, revivals
// inside the detection timeout, central's base among the victims, sensor failures, partitions,
// base death), every simulated method. No run may break an invariant. Deeper: `asymtre soak
// --count 3000` (README).
TEST(Soak, HundredRandomFaultSchedules) {
  SoakOptions o;
  o.count = 100;
  o.seed = 20261216;
  o.threads = 2;
  const SoakSummary s = run_soak(o);
  EXPECT_EQ(s.trials, 100);
  EXPECT_EQ(s.runs, 400);
  EXPECT_GT(s.faults_applied, 800u);  // the schedules do strike (1087 at this seed)
  int errors = 0;
  for (const SoakFailure& f : s.failures) {
    errors += !f.error.empty();
    std::cerr << "soak: trial " << f.trial << " " << f.method << " seed " << f.seed << " scenario " << f.scenario.dump() << " faults "
              << f.faults.dump() << ": " << (f.error.empty() ? f.violations.front() : f.error) << "\n";
  }
  EXPECT_EQ(errors, 0);              // every run ends with a result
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
  o.issue10_draw = true;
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
  ASSERT_EQ(r.solution.robots.size(), 5u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_TRUE(r.solution.robots[i].has_value()) << "r" << i + 1;
}

// One run of the soak (asymtre-d unless told): trial `trial` at master seed `seed`; the
// invariants it broke.
std::vector<std::string> soak_broken(int trial, std::uint64_t seed, const std::string& method = "asymtre-d") {
  SoakOptions o;
  o.first = trial;
  o.count = 1;
  o.seed = seed;
  o.methods = {method};
  o.issue10_draw = true;  // the trials these regressions name were drawn by the first fault soak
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
TEST(SoakRegression, CentralPlanFromBeforeASensorLossIsVoid) { EXPECT_EQ(soak_broken(624, 3, "central"), std::vector<std::string>{}); }

// --- Regressions of the widened soak: each trial rebuilt from what its failure printed

// A random team of `base`'s types as the soak draws it (generator seed, size, jitter, k, cap, λ).
core::Problem team_of(const std::string& base, std::uint64_t generator_seed, int n, double jitter, int k, std::optional<int> cap,
                      double penalty) {
  core::RandomTeamOptions t;
  t.n = n;
  t.seed = generator_seed;
  t.cost_jitter = t.probability_jitter = jitter;
  core::Scenario sc = core::random_team(core::parse_scenario(base), t);
  sc.parameters.max_to_help = k;
  sc.parameters.max_coalition_size = cap;
  sc.parameters.coalition_penalty = penalty;
  return core::Problem(std::move(sc));
}

Result run_trial(const core::Problem& p, const std::string& method, const nlohmann::json& params, const char* faults, std::uint64_t seed) {
  Trial t;
  t.seed = seed;
  t.faults = distributed::parse_fault_schedule(nlohmann::json::parse(faults), p.scenario(), "faults");
  return run_method(*builtin_methods().find(method), p, params, t);
}

// ASyMTRe-D on a tracking team (soak seed 20261216, trial 1: tracker, bare, bare, eye, scout; k = 1;
// 5 % loss; r2 dead from the start). The bare r3 confirmed both of its items (P, W) with the
// scout r5; the confirmation of W was lost, r5 served P only, and its streams (one per receiver)
// told r3 all was well: r3 believed in W, and r4, helped by r3, with it (belief mismatch 2).
// Streams now name the items they serve; one that leaves an item out is not heard, so r3
// confirmed again, then re-negotiated.
TEST(SoakRegression, AsymtreDStreamsNameTheItemsTheyServe) {
  const core::Problem p = team_of(core::tracking_json(), 320019305910794101ULL, 5, 0.2, 1, std::nullopt, 0.0);
  const Result r = run_trial(p, "asymtre-d", {{"loss", 0.05}},
                             R"({"base_death": {"at": "after_confirm"}, "deaths": [{"robot": "r2", "at": "before_negotiation"}]})",
                             1577646542234780618ULL);
  EXPECT_EQ(r.invariant_violations, std::vector<std::string>{});
  EXPECT_TRUE(r.mismatched.empty());
  EXPECT_EQ(r.evaluation.solved, 4);  // every survivor (r2 is dead)
}

// central-fallback on a transport team (soak seed 1, trial 1703: 6 robots, k = 1, 10 % loss, bursts
// of 8, r4 dies at 6.19 s): r3 and r6 both took the base role (terms 1 and 2; the bursts hid
// r6's claim from r3) and both numbered a plan 10, with different contents. r3, holding its own
// plan 10, heard its providers announce r6's plan 10, confirmed, and believed it was solved. After
// the freeze heartbeats now announce a key of the plan's content: r3 fails explicitly instead.
TEST(SoakRegression, CentralFallbackConfirmsPlansByContent) {
  const core::Problem p = team_of(core::transport_simple_json(), 7873174058433942883ULL, 6, 0.0, 1, std::nullopt, 0.0);
  const Result r = run_trial(p, "central-fallback", {{"loss", 0.1}},
                             R"({"burst": {"p_enter_bad": 0.013888888888888888, "p_leave_bad": 0.125, "loss_good": 0, "loss_bad": 1},
                                 "deaths": [{"robot": "r4", "at": 6.192774714979801}]})",
                             1578522401969394291ULL);
  EXPECT_EQ(r.invariant_violations, std::vector<std::string>{});
  EXPECT_TRUE(r.mismatched.empty());
  EXPECT_EQ(r.summary.details.at("elections"), 2);  // the split brain is still there; it is no longer believed
}

// Central on a transport team (soak seed 3, trial 2248: III, IV, II, III; k = 1; 30 % loss, bursts
// of 8, no death): r4 took F2 from r1, which took it from r2; a burst hid r2 from r4 for longer
// than the detection timeout before the end. After the freeze r4 was confirmed through r1 and
// still suspected r2, so it dropped its solution while r3, confirmed by r4, kept its own: belief
// mismatch. A confirmed robot now keeps its plan (its chain was heard after the freeze): all 4
// solved.
TEST(SoakRegression, ConfirmedRobotIgnoresAnOlderSuspicionUpItsChain) {
  const core::Problem p = team_of(core::transport_simple_json(), 8254501101910149927ULL, 4, 0.2, 1, std::nullopt, 0.0);
  const Result r = run_trial(p, "central", {{"loss", 0.3}},
                             R"({"burst": {"p_enter_bad": 0.013888888888888888, "p_leave_bad": 0.125, "loss_good": 0, "loss_bad": 1}})",
                             5698128862179918675ULL);
  EXPECT_EQ(r.invariant_violations, std::vector<std::string>{});
  EXPECT_EQ(r.status, Status::kSolved);
}

// ASyMTRe-D on a tracking team under a cap of 3 (soak seed 11, trial 2296: 8 robots, k = 2, 2 ms
// jitter): at 2.25 s r7 confirmed r2 and r6 while r8 confirmed r2; with the jitter r2 heard r8's
// confirmation before r7's of r6 and took both, r6 took r7: a coalition of 4, an invalid team
// solution to the end. The coalition's highest-id receiver (r8) now sees it over the cap and
// negotiates again.
TEST(SoakRegression, AsymtreDCoalitionOverTheCapIsLeftByItsLastReceiver) {
  const core::Problem p = team_of(core::tracking_json(), 6967972400942206943ULL, 8, 0.0, 2, 3, 0.0);
  const Result r = run_trial(p, "asymtre-d", {{"jitter_us", 2000}, {"loss", 0.0}},
                             R"({"base_death": {"at": 5.996381902628434},
                                 "deaths": [{"robot": "r5", "at": 3.19415498033833},
                                            {"robot": "r4", "at": "after_confirm", "delay": 1.742397343914154, "revive_after": 0.7555358162816427}],
                                 "partitions": [{"robots": ["r5"], "at": 3.3388122137241125, "heal_at": 6.68752901291791}]})",
                             9143646089093993761ULL);
  EXPECT_EQ(r.invariant_violations, std::vector<std::string>{});
  EXPECT_TRUE(r.evaluation.valid);
}

// Every method on the widened draw's families, one at a time (tracking and library teams run).
TEST(Soak, EveryFamilyRuns) {
  for (const char* family : {"transport", "library", "tracking"}) {
    SoakOptions o;
    o.count = 8;
    o.seed = 5;
    o.families = {family};
    const SoakSummary s = run_soak(o);
    EXPECT_EQ(s.runs, 32) << family;
    EXPECT_EQ(s.failures.size(), 0u) << family;
    EXPECT_GT(s.solved + s.partial, 0) << family;
  }
  SoakOptions bad;
  bad.families = {"nope"};
  EXPECT_EQ(bad.validate(), "--family: unknown scenario family 'nope' (transport, library, tracking)");
}

// What a failure reports reproduces its run: the soak command names the trial, and the drawn
// scenario, seed, parameters (the loss among them) and schedule it carries — what its solve
// command runs — give the soak's result again.
TEST(Soak, AFailureRecordReproducesTheRun) {
  SoakOptions o;
  o.seed = 5;
  o.first = 3;
  o.count = 1;
  o.methods = {"central-fallback"};
  const SoakFailure f = describe_trial(o, 3, "central-fallback");
  EXPECT_EQ(f.command, "asymtre soak --seed 5 --first 3 --count 1 --method central-fallback");
  ASSERT_TRUE(f.params.contains("loss"));
  EXPECT_EQ(f.solve.rfind("asymtre solve SCENARIO.json --method central-fallback --seed " + std::to_string(f.seed) + " --param ", 0), 0u)
      << f.solve;
  EXPECT_NE(f.solve.find("loss=" + f.params["loss"].dump()), std::string::npos) << f.solve;
  EXPECT_NE(f.solve.find(" --faults <(echo '" + f.faults.dump() + "')"), std::string::npos) << f.solve;
  EXPECT_EQ(f.scenario.at("loss"), f.params.at("loss"));
  const core::Problem p(core::parse_scenario(f.scenario_json.dump()));
  Trial t;
  t.seed = f.seed;
  t.faults = distributed::parse_fault_schedule(f.faults, p.scenario(), "faults");
  const Result r = run_method(*builtin_methods().find("central-fallback"), p, f.params, t);
  const SoakSummary s = run_soak(o);
  ASSERT_EQ(s.runs, 1);
  EXPECT_EQ(s.solved, r.status == Status::kSolved ? 1 : 0);
  EXPECT_EQ(s.partial, r.status == Status::kPartial ? 1 : 0);
  EXPECT_EQ(s.failed, r.status == Status::kFailed ? 1 : 0);
  EXPECT_EQ(s.faults_applied, r.summary.details.at("faults").at("applied").size());
  EXPECT_EQ(o.families.size(), 3u);  // the default: no --family in the command
  o.families = {"tracking"};
  EXPECT_EQ(describe_trial(o, 3, "asymtre-d").command, "asymtre soak --seed 5 --first 3 --count 1 --method asymtre-d --family tracking");
}

TEST(Soak, ShellWordsQuoteWhatTheShellWouldSplit) {
  EXPECT_EQ(shell_word("builtin:transport_simple"), "builtin:transport_simple");
  EXPECT_EQ(shell_word("loss=0.1"), "loss=0.1");
  EXPECT_EQ(shell_word(R"({"deaths":[]})"), R"('{"deaths":[]}')");
  EXPECT_EQ(shell_word("it's"), R"('it'\''s')");
  EXPECT_EQ(shell_word(""), "''");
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

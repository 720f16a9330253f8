// Experiment specs (path-named errors), the runner (thread-count independence, resume, shards
// and merge) and the report files.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <gtest/gtest.h>

#include "asymtre/core/scenario_io.hpp"
#include "asymtre/experiments/durable_write.hpp"
#include "asymtre/experiments/experiment_report.hpp"
#include "asymtre/experiments/experiment_runner.hpp"
#include "asymtre/experiments/experiment_spec.hpp"

namespace asymtre::experiments {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json small_spec() {
  return json::parse(R"({"name": "t", "team": {"kind": "copies"}, "network": {"jitter_us": 2000},
    "methods": ["asymtre-d", "central"],
    "sweep": [{"axis": "n", "values": [5, 10]}, {"axis": "k", "values": [1, 2]}],
    "seeds": {"first": 1, "count": 2},
    "figures": [{"name": "q", "x": "n", "y": "quality"}]})");
}

std::string error_of(const json& j) {
  try {
    (void)parse_experiment_spec(j, "s.json");
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ExperimentSpec, CountsTrialsAndPoints) {
  const ExperimentSpec s = parse_experiment_spec(small_spec(), "s.json");
  EXPECT_EQ(s.points(), 4u);
  EXPECT_EQ(s.trials(), 16u);
  EXPECT_EQ(s.point(1), (std::vector<json>{5, 2}));
  EXPECT_EQ(s.point(2), (std::vector<json>{10, 1}));
}

TEST(ExperimentSpec, PermutationsAreTheSeedSlots) {
  json j = small_spec();
  j.erase("team");
  j["sweep"] = json::array({{{"axis", "k"}, {"values", {1, 2}}}});
  j.erase("figures");
  j["start"] = {{"order", "permutations"}};
  EXPECT_EQ(parse_experiment_spec(j, "s.json").trials(), 2u * 2u * 120u);
}

TEST(ExperimentSpec, ErrorsNameTheJsonPath) {
  json j = small_spec();
  j["sweep"][0]["values"][1] = 7;
  EXPECT_EQ(error_of(j), "s.json: sweep[0].values[1]: 7 is not a multiple of the base team size 5 (team.kind copies)");
  j = small_spec();
  j["methods"][1] = {{"method", "centrall"}};
  EXPECT_EQ(error_of(j).rfind("s.json: methods[1].method: unknown method \"centrall\" (known: asymtre-d", 0), 0u);
  j = small_spec();
  j["methods"][0] = {{"method", "asymtre-d"}, {"params", {{"loss", 2}}}};
  EXPECT_NE(error_of(j).find("s.json: methods[0].params: --param loss: must be in [0.0, 1.0], got 2"), std::string::npos) << error_of(j);
  j = small_spec();
  j["sweep"][1] = {{"axis", "nonsense"}, {"values", {1}}};
  EXPECT_NE(error_of(j).find("s.json: sweep[1].axis: \"nonsense\" is neither a spec axis"), std::string::npos);
  j = small_spec();
  j["sweep"][1] = {{"axis", "pn_wait"}, {"values", {-1}}};
  EXPECT_NE(error_of(j).find("s.json: sweep[1].values[0]: --param pn_wait"), std::string::npos) << error_of(j);
  j = small_spec();
  j["seeds"] = json::array({1, 1});
  EXPECT_EQ(error_of(j), "s.json: seeds[1]: seed 1 listed twice");
  j = small_spec();
  j["network"]["model"] = "wifi";
  EXPECT_EQ(error_of(j), "s.json: network.model: \"wifi\" is not a timing model (ideal, paper)");
  j = small_spec();
  j["figures"][0]["y"] = "speed";
  EXPECT_NE(error_of(j).find("s.json: figures[0].y: \"speed\" is not a metric"), std::string::npos);
  j = small_spec();
  j["sweep"][1] = {{"axis", "faults"}, {"values", {{{"name", "none"}}}}};
  EXPECT_EQ(error_of(j), "s.json: sweep[1].values[0]: must be {\"name\": \"...\", \"faults\": {...}}");
  j = small_spec();
  j["sweep"][1] = {{"axis", "faults"}, {"values", {{{"name", "none"}, {"faults", json::object()}}}}};
  EXPECT_EQ(parse_experiment_spec(j, "s.json").sweep[1].target, AxisTarget::kFaults);
  j = small_spec();
  j["extra"] = 1;
  EXPECT_NE(error_of(j).find("s.json: extra: unknown key"), std::string::npos);
  j = small_spec();
  j["sweep"][0] = {{"axis", "reply_timeout"}, {"range", {0.5, 0.1, 0.1}}};
  EXPECT_NE(error_of(j).find("s.json: sweep[0].range[1]"), std::string::npos) << error_of(j);
}

TEST(ExperimentSpec, FigureOptionsAreCheckedWithTheirPath) {
  json j = small_spec();
  j["figures"][0]["kind"] = "bars";
  EXPECT_EQ(error_of(j), "s.json: figures[0].kind: \"bars\" is not lines, points or heatmap");
  j = small_spec();
  j["figures"][0]["xscale"] = "cubic";
  EXPECT_EQ(error_of(j), "s.json: figures[0].xscale: \"cubic\" is not linear or log");
  j = small_spec();
  j["figures"][0] = json::parse(R"({"name": "h", "kind": "heatmap", "x": "n", "y": "k", "z": "success", "xscale": "log"})");
  EXPECT_EQ(error_of(j), "s.json: figures[0].xscale: not for kind heatmap (its cells are categories)");
  j = small_spec();
  j["figures"][0]["paper"] = {{"cell", {{"n", 5}, {"k", 1}}}};
  EXPECT_EQ(error_of(j), "s.json: figures[0].paper.cell: only for kind heatmap");
  j = small_spec();
  j["figures"][0] = json::parse(R"({"name": "h", "kind": "heatmap", "x": "n", "y": "k", "z": "success",
                                    "paper": {"cell": {"n": 5, "k": 3}}})");
  EXPECT_EQ(error_of(j), "s.json: figures[0].paper.cell.k: 3 is not one of the axis's values");
  j["figures"][0]["paper"]["cell"] = {{"n", 5}};
  EXPECT_EQ(error_of(j), "s.json: figures[0].paper.cell: must be {\"n\": value, \"k\": value}");
  j["figures"][0]["paper"]["cell"] = {{"n", 10}, {"k", 2}};
  EXPECT_EQ(parse_experiment_spec(j, "s.json").figures[0].paper["cell"]["k"], 2);
}

// Every spec the project ships loads (a suite: every member), so a study's file cannot rot
// unnoticed until someone runs it.
TEST(ExperimentSpec, EveryShippedSpecLoads) {
  std::size_t specs = 0;
  for (const auto& e : fs::directory_iterator(fs::path(ASYMTRE_SOURCE_DIR) / "experiments")) {
    if (e.path().extension() != ".json") continue;
    const std::string file = e.path().string();
    const json j = load_spec_json(file);
    std::vector<std::string> members = is_suite(j) ? suite_members(j, file) : std::vector<std::string>{file};
    for (const auto& m : members) {
      EXPECT_NO_THROW((void)load_experiment_spec(m)) << m;
      ++specs;
    }
  }
  EXPECT_GE(specs, 20u);
}

std::string strip_timing(const fs::path& dir) {
  std::ostringstream o;
  const json r = json::parse(std::ifstream(dir / "report.json"));
  for (json row : r["rows"]) {
    row.erase("timing");
    o << row.dump() << "\n";
  }
  json aggregates = r["aggregates"];
  for (json& a : aggregates) a.erase("timing");
  o << aggregates.dump();
  return o.str();
}

TEST(ExperimentRunner, SameResultsOnOneAndTwoThreadsAndResumes) {
  json j = small_spec();
  j["sweep"][0]["values"] = {5};  // 8 trials: fast under sanitizers
  const ExperimentSpec s = parse_experiment_spec(j, "s.json");
  const fs::path base = fs::temp_directory_path() / ("asymtre_exp_" + std::to_string(::getpid()));
  fs::remove_all(base);
  std::ostringstream err;
  RunOptions one{(base / "one").string(), 1, 0, 1, "test"};
  RunOptions two{(base / "two").string(), 2, 0, 1, "test"};
  EXPECT_EQ(run_experiment(s, one, err).ran, 8u);
  EXPECT_EQ(run_experiment(s, two, err).ran, 8u);
  EXPECT_EQ(strip_timing(base / "one"), strip_timing(base / "two"));
  // Rerun: nothing left to do.
  const RunOutcome again = run_experiment(s, one, err);
  EXPECT_EQ(again.resumed, 8u);
  EXPECT_EQ(again.ran, 0u);
  // Shards plus merge give the same report.
  RunOptions s0{(base / "s0").string(), 1, 0, 2, "test"};
  RunOptions s1{(base / "s1").string(), 1, 1, 2, "test"};
  EXPECT_EQ(run_experiment(s, s0, err).ran, 4u);
  EXPECT_THROW(merge_results({(base / "s0").string()}, (base / "m").string(), "test", err), core::InputError);
  EXPECT_EQ(run_experiment(s, s1, err).ran, 4u);
  merge_results({(base / "s0").string(), (base / "s1").string()}, (base / "m").string(), "test", err);
  EXPECT_EQ(strip_timing(base / "m"), strip_timing(base / "one"));
  EXPECT_TRUE(fs::exists(base / "one" / "aggregates.csv"));
  EXPECT_TRUE(fs::exists(base / "one" / "figures" / "q.gp"));
  // Another spec in the same directory is refused.
  json other = j;
  other["seeds"]["count"] = 3;
  EXPECT_THROW(run_experiment(parse_experiment_spec(other, "s.json"), one, err), core::InputError);
  fs::remove_all(base);
}

TEST(ExperimentRunner, OnePoolForASuiteGivesEachMembersOwnReport) {
  // Two members in one pool of 2 threads (largest teams first, reports while trials run) give
  // the rows and aggregates each member gets alone on 1 thread; a heat map of a fraction is
  // coloured on [0, 1].
  json a = small_spec();
  a["sweep"][0]["values"] = {5, 10};
  a["sweep"][1]["values"] = {1};
  a["methods"] = {"asymtre-d"};
  json b = a;
  b["name"] = "u";
  b["sweep"][1]["values"] = {1, 2};
  b["figures"] = json::parse(R"([{"name": "h", "kind": "heatmap", "x": "n", "y": "k", "z": "success"}])");
  const ExperimentSpec sa = parse_experiment_spec(a, "a.json"), sb = parse_experiment_spec(b, "b.json");
  const fs::path base = fs::temp_directory_path() / ("asymtre_pool_" + std::to_string(::getpid()));
  fs::remove_all(base);
  std::ostringstream err;
  run_experiment(sa, RunOptions{(base / "a1").string(), 1, 0, 1, "test"}, err);
  run_experiment(sb, RunOptions{(base / "b1").string(), 1, 0, 1, "test"}, err);
  const std::vector<RunOutcome> pooled = run_experiments(
      {&sa, &sb}, {RunOptions{(base / "a2").string(), 2, 0, 1, "test"}, RunOptions{(base / "b2").string(), 2, 0, 1, "test"}}, "suite", err);
  ASSERT_EQ(pooled.size(), 2u);
  EXPECT_EQ(pooled[0].ran, 4u);
  EXPECT_EQ(pooled[1].ran, 8u);
  EXPECT_TRUE(pooled[0].report_written && pooled[1].report_written);
  EXPECT_EQ(strip_timing(base / "a2"), strip_timing(base / "a1"));
  EXPECT_EQ(strip_timing(base / "b2"), strip_timing(base / "b1"));
  std::ifstream gp(base / "b2" / "figures" / "h.gp");
  const std::string script((std::istreambuf_iterator<char>(gp)), std::istreambuf_iterator<char>());
  EXPECT_NE(script.find("set cbrange [0:1]\n"), std::string::npos) << script;
  EXPECT_THROW(run_experiments({&sa}, {}, "suite", err), std::invalid_argument);
  fs::remove_all(base);
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// What makes a figure readable: series with the same points are drawn once with their names
// joined (none hides under another); categories are not joined by lines and are shifted apart;
// a numeric axis spans its data, on a log scale when it spans decades; the paper's cell is framed.
TEST(ExperimentReport, FiguresShowEverySeriesAndSpanTheirData) {
  json j = json::parse(R"({"name": "f", "methods": ["central", "replicated", "asymtre-d"],
    "sweep": [{"axis": "reply_timeout", "values": [0.01, 0.1, 1.0]},
              {"axis": "faults", "values": [{"name": "none", "faults": {}}, {"name": "loss10", "faults": {}, "loss": 0.1}]}],
    "seeds": {"first": 1, "count": 1},
    "figures": [{"name": "t", "x": "reply_timeout", "y": "quality", "where": {"faults": "none"}},
                {"name": "c", "x": "faults", "y": "survivors_solved_fraction", "where": {"reply_timeout": 0.1}},
                {"name": "h", "kind": "heatmap", "x": "reply_timeout", "y": "faults", "z": "success",
                 "where": {"method": "asymtre-d"}, "paper": {"cell": {"reply_timeout": 1.0, "faults": "none"}, "label": "here"}}]})");
  const ExperimentSpec s = parse_experiment_spec(j, "f.json");
  const fs::path base = fs::temp_directory_path() / ("asymtre_fig_" + std::to_string(::getpid()));
  fs::remove_all(base);
  std::ostringstream err;
  run_experiment(s, RunOptions{base.string(), 1, 0, 1, "test"}, err);
  const std::string t = read_all(base / "figures" / "t.gp"), c = read_all(base / "figures" / "c.gp"),
                    h = read_all(base / "figures" / "h.gp");
  // central and replicated plan the same team without loss: one series named for both.
  EXPECT_NE(t.find("title \"central = replicated\""), std::string::npos) << t;
  EXPECT_EQ(t.find("title \"replicated\""), std::string::npos) << t;
  EXPECT_NE(t.find("with yerrorlines"), std::string::npos) << t;
  EXPECT_NE(t.find("set logscale x\n"), std::string::npos) << t;  // 0.01 .. 1: two decades
  EXPECT_NE(t.find("set autoscale xfix\n"), std::string::npos) << t;
  EXPECT_EQ(c.find("with yerrorlines"), std::string::npos) << c;  // categories: not joined
  EXPECT_NE(c.find("with yerrorbars"), std::string::npos) << c;
  EXPECT_NE(c.find("set yrange [-0.03:1.03]"), std::string::npos) << c;
  EXPECT_NE(h.find("set object 1 rect from 2-0.5, 0-0.5 to 2+0.5, 0+0.5"), std::string::npos) << h;
  EXPECT_NE(h.find("title \"framed: here\""), std::string::npos) << h;
  fs::remove_all(base);
}

TEST(ExperimentRunner, SeedsChangeTheStartOrder) {
  const ExperimentSpec s = parse_experiment_spec(small_spec(), "s.json");
  EXPECT_NE(run_trial_row(s, 0)["order"], run_trial_row(s, 1)["order"]);
}

}  // namespace
}  // namespace asymtre::experiments

namespace asymtre::experiments {
namespace {

json resilience_spec() {
  return json::parse(R"({"name": "r", "network": {"jitter_us": 2000},
    "methods": ["asymtre-d", "central"],
    "retransmission": {"count": 5, "interval": 0.1, "acknowledged": true},
    "timeline_period": 0.05,
    "sweep": [{"axis": "faults", "values": [{"name": "none", "faults": {}},
              {"name": "r5", "faults": {"deaths": [{"robot": "r5", "at": "during_execution", "delay": 2}]}}]}],
    "seeds": [1],
    "figures": [{"name": "rec", "x": "faults", "y": "recovery_time"}]})");
}

TEST(ExperimentSpec, ResilienceKeysAreCheckedWithTheirPath) {
  const ExperimentSpec ok = parse_experiment_spec(resilience_spec(), "s.json");
  ASSERT_TRUE(ok.retransmission);
  EXPECT_EQ(*ok.retransmission, (distributed::RetransmissionPolicy{5, 0.1, true}));
  EXPECT_EQ(ok.timeline_period, 0.05);
  json j = resilience_spec();
  j["retransmission"]["count"] = -1;
  EXPECT_EQ(error_of(j), "s.json: retransmission.count: must be in [0, 1000], got -1");
  j = resilience_spec();
  j["retransmission"]["interval"] = 0;
  EXPECT_EQ(error_of(j), "s.json: retransmission.interval: must be in [0.001, 1e6] seconds, got 0.0");
  j = resilience_spec();
  j["retransmission"]["acknowledged"] = "yes";
  EXPECT_EQ(error_of(j), "s.json: retransmission.acknowledged: must be true or false");
  j = resilience_spec();
  j["retransmission"]["tries"] = 3;
  EXPECT_EQ(error_of(j), "s.json: retransmission: unknown key \"tries\" (count, interval, acknowledged)");
  j = resilience_spec();
  j["retransmission"] = 5;
  EXPECT_EQ(error_of(j), "s.json: retransmission: must be an object {count, interval, acknowledged}");
  j = resilience_spec();
  j["timeline_period"] = 0;
  EXPECT_EQ(error_of(j), "s.json: timeline_period: 0 is not in [0.001, 1000.0]");
  j = resilience_spec();
  j["timeline_period"] = "fast";
  EXPECT_EQ(error_of(j), "s.json: timeline_period: must be a number, got \"fast\"");
  // Fault schedules: a fixed one and an axis value, each error at its own path.
  j = resilience_spec();
  j["faults"] = {{"deaths", {{{"robot", "r9"}, {"at", 3}}}}};
  EXPECT_EQ(error_of(j), "s.json: faults.deaths[0].robot: unknown robot 'r9'");
  j = resilience_spec();
  j["sweep"][0]["values"][1]["faults"]["deaths"][0]["at"] = "lunch";
  EXPECT_EQ(error_of(j).rfind("s.json: sweep[0].values[1].faults.deaths[0].at: 'lunch'", 0), 0u) << error_of(j);
  j = resilience_spec();
  j["sweep"][0]["values"][1]["faults"]["sensor_failures"] = {{{"robot", "r2"}, {"sensor", "camera"}, {"at", 1}}};
  EXPECT_EQ(error_of(j).rfind("s.json: sweep[0].values[1].faults.sensor_failures[0].sensor: robot 'r2' has no sensor 'camera'", 0), 0u)
      << error_of(j);
  j = resilience_spec();
  j["sweep"][0]["values"][1]["faults"]["burst"] = {{"p_enter_bad", 2}, {"p_leave_bad", 0.5}};
  EXPECT_EQ(error_of(j).rfind("s.json: sweep[0].values[1].faults.burst.p_enter_bad", 0), 0u) << error_of(j);
  j = resilience_spec();
  j["figures"][0]["y"] = "recovery";
  EXPECT_NE(error_of(j).find("s.json: figures[0].y: \"recovery\" is not a metric"), std::string::npos);
}

// A helper death 2 s into its execution: every method gets the spec's policy (printed in each
// row), the survivors are solved again, recovery is read from the belief timeline, and quality
// is compared with the fault-free twin of the same seed.
TEST(ExperimentRunner, ResilienceRowsReadRecoveryFromTheTimeline) {
  const ExperimentSpec s = parse_experiment_spec(resilience_spec(), "s.json");
  ASSERT_EQ(s.trials(), 4u);  // points x methods x seeds: index = (point * 2 + method)
  const json policy = {{"count", 5}, {"interval", 0.1}, {"acknowledged", true}};
  for (std::size_t m = 0; m < 2; ++m) {
    const json none = run_trial_row(s, m);
    const json hit = run_trial_row(s, 2 + m);
    SCOPED_TRACE(hit["method"].get<std::string>());
    EXPECT_EQ(none["retransmission"], policy);
    EXPECT_EQ(hit["retransmission"], policy);
    EXPECT_TRUE(none["fault_at"].is_null());
    EXPECT_TRUE(none["recovery_time"].is_null());
    EXPECT_TRUE(none["quality_retained"].is_null());
    EXPECT_EQ(none["survivors"], 5);
    EXPECT_EQ(none["survivors_success"], 1);
    EXPECT_GT(none["all_solved_at"].get<double>(), 0.0);
    EXPECT_EQ(hit["survivors"], 4);
    EXPECT_EQ(hit["survivors_success"], 1);
    EXPECT_EQ(hit["survivors_solved_fraction"], 1.0);
    EXPECT_EQ(hit["recovered"], 1);
    EXPECT_GT(hit["fault_at"].get<double>(), 2.0);
    EXPECT_EQ(hit["last_fault_at"], hit["fault_at"]);  // one fault
    EXPECT_EQ(hit["invariant_violations"], 0);
    // Detection timeout 1.5 s (ASyMTRe-D: then a second chance and one re-negotiation).
    EXPECT_GT(hit["recovery_time"].get<double>(), 0.9);
    EXPECT_LT(hit["recovery_time"].get<double>(), 2 * 1.5 + 3 * 0.75);
    EXPECT_GE(hit["settle_time"].get<double>(), hit["recovery_time"].get<double>());
    EXPECT_EQ(hit["quality_fault_free"], none["quality"]);
    EXPECT_EQ(hit["quality_retained"], hit["quality"].get<double>() / none["quality"].get<double>());
    EXPECT_LT(hit["quality_retained"].get<double>(), 1.0);
  }
}

// --- specs that cannot conflict, durable results ---------------------------------

TEST(ExperimentSpec, RepeatedSweepValuesAndFixedSweptKeysAreRefused) {
  json j = small_spec();
  j["sweep"][1]["values"] = {1, 1};
  EXPECT_EQ(error_of(j), "s.json: sweep[1].values[1]: 1 repeats sweep[1].values[0]");
  j["sweep"][1]["values"] = {1, 2, 1.0};  // 1.0 is 1
  EXPECT_EQ(error_of(j), "s.json: sweep[1].values[2]: 1.0 repeats sweep[1].values[0]");
  j = small_spec();
  j["sweep"][1] = {{"axis", "faults"},
                   {"values", {{{"name", "none"}, {"faults", json::object()}}, {{"name", "none"}, {"faults", json::object()}}}}};
  EXPECT_EQ(error_of(j), "s.json: sweep[1].values[1].name: \"none\" repeats sweep[1].values[0].name");
  j = small_spec();
  j["parameters"] = {{"k", 1}};
  EXPECT_EQ(error_of(j), "s.json: sweep[1].axis: \"k\" is swept and also fixed at parameters.k; give it in one place");
  j = small_spec();
  j["sweep"][1] = {{"axis", "jitter_us"}, {"values", {0, 1000}}};
  EXPECT_EQ(error_of(j), "s.json: sweep[1].axis: \"jitter_us\" is swept and also fixed at network.jitter_us; give it in one place");
  j = small_spec();
  j["team"]["n"] = 5;
  EXPECT_EQ(error_of(j), "s.json: sweep[0].axis: \"n\" is swept and also fixed at team.n; give it in one place");
  j = small_spec();
  j["methods"][1] = {{"method", "central"}, {"params", {{"loss", 0.1}}}};
  j["sweep"][1] = {{"axis", "loss"}, {"values", {0, 0.2}}};
  j.erase("network");
  EXPECT_EQ(error_of(j), "s.json: sweep[1].axis: \"loss\" is swept and also fixed at methods[1].params.loss; give it in one place");
  j = small_spec();
  j["faults"] = json::object();
  j["sweep"][1] = {{"axis", "faults"}, {"values", {{{"name", "none"}, {"faults", json::object()}}}}};
  EXPECT_EQ(error_of(j), "s.json: sweep[1].axis: \"faults\" is swept and also fixed at faults; give it in one place");
  // A faults value's loss and team change (Table V's lines) have one place too, and their ranges.
  const json lossy{{"name", "loss10"}, {"faults", json::object()}, {"loss", 0.1}};
  j = small_spec();
  j["sweep"][1] = {{"axis", "faults"}, {"values", {lossy}}};
  j["network"]["loss"] = 0.2;
  EXPECT_EQ(error_of(j), "s.json: sweep[1].values[0].loss: the loss is also fixed at network.loss; give it in one place");
  j = small_spec();
  j["sweep"] = {{{"axis", "faults"}, {"values", {lossy}}}, {{"axis", "loss"}, {"values", {0, 0.2}}}};
  j["figures"] = json::array();
  EXPECT_EQ(error_of(j), "s.json: sweep[0].values[0].loss: the loss is also swept (axis \"loss\"); give it in one place");
  j = small_spec();
  j["sweep"][1] = {{"axis", "faults"}, {"values", {lossy}}};
  j["methods"][1] = {{"method", "central"}, {"params", {{"loss", 0.1}}}};
  EXPECT_EQ(error_of(j), "s.json: sweep[1].values[0].loss: the loss is also fixed at methods[1].params.loss; give it in one place");
  j = small_spec();
  j["sweep"][1] = {{"axis", "faults"}, {"values", {{{"name", "x"}, {"faults", json::object()}, {"loss", 1.5}}}}};
  EXPECT_NE(error_of(j).find("s.json: sweep[1].values[0].loss: "), std::string::npos) << error_of(j);
  j["sweep"][1]["values"][0] = {{"name", "x"}, {"faults", json::object()}, {"change", {{"kind", "explode"}, {"at", 2}}}};
  EXPECT_EQ(error_of(j), "s.json: sweep[1].values[0].change.kind: \"explode\" is not one of sensor_loss, join, leave");
  j["sweep"][1]["values"][0] = {{"name", "x"}, {"faults", json::object()}, {"crash", 1}};
  EXPECT_NE(error_of(j).find("s.json: sweep[1].values[0]"), std::string::npos) << error_of(j);
  EXPECT_NE(error_of(j).find("crash"), std::string::npos) << error_of(j);
  // A death's "random" robot is drawn per seed; any other unknown robot is refused.
  j["sweep"][1]["values"][0] = {{"name", "x"}, {"faults", {{"deaths", {{{"robot", "random"}, {"at", "after_confirm"}}}}}}};
  EXPECT_EQ(error_of(j), "");
  j["sweep"][1]["values"][0]["faults"]["deaths"][0]["robot"] = "r99";
  EXPECT_NE(error_of(j).find("r99"), std::string::npos) << error_of(j);
}

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) : path(fs::temp_directory_path() / ("asymtre_" + tag + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

void write_text(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(ExperimentSpec, ASuiteIncludingItselfIsACycleNamingTheChain) {
  const TempDir t("suite");
  const fs::path a = t.path / "a.json", b = t.path / "b.json", c = t.path / "c.json";
  write_text(a, R"({"name": "a", "suite": ["b.json"]})");
  write_text(b, R"({"name": "b", "suite": ["c.json", "a.json"]})");
  write_text(c, small_spec().dump());
  std::string error;
  try {
    (void)suite_members(load_spec_json(a.string()), a.string());
  } catch (const core::InputError& e) {
    error = e.what();
  }
  EXPECT_EQ(error, b.string() + ": suite[1]: a cycle of suites: " + a.string() + " -> " + b.string() + " -> " + a.string());
  write_text(a, R"({"name": "a", "suite": ["a.json"]})");
  error.clear();
  try {
    (void)suite_members(load_spec_json(a.string()), a.string());
  } catch (const core::InputError& e) {
    error = e.what();
  }
  EXPECT_EQ(error, a.string() + ": suite[0]: a cycle of suites: " + a.string() + " -> " + a.string());
  // A suite of suites without a cycle is its members, in order.
  write_text(a, R"({"name": "a", "suite": ["b.json", "c.json"]})");
  write_text(b, R"({"name": "b", "suite": ["c.json"]})");
  EXPECT_EQ(suite_members(load_spec_json(a.string()), a.string()),
            (std::vector<std::string>{(t.path / "c.json").string(), (t.path / "c.json").string()}));
}

json eight_trial_spec() {
  json j = small_spec();
  j["sweep"][0]["values"] = {5};  // 8 trials
  j.erase("figures");
  return j;
}

TEST(ExperimentRunner, EveryRowHasTheRequiredFields) {
  const json row = run_trial_row(parse_experiment_spec(eight_trial_spec(), "s.json"), 0);
  for (const auto& k : required_row_fields()) EXPECT_TRUE(row.contains(k)) << k;
}

TEST(ExperimentRunner, TornAndIncompleteRowsAreSetAsideAndRunAgain) {
  const ExperimentSpec s = parse_experiment_spec(eight_trial_spec(), "s.json");
  const TempDir t("reject");
  const std::string dir = (t.path / "r").string(), fresh = (t.path / "f").string();
  std::ostringstream err;
  ASSERT_EQ(run_experiment(s, RunOptions{fresh, 1, 0, 1, "test"}, err).ran, 8u);
  ASSERT_EQ(run_experiment(s, RunOptions{dir, 1, 0, 1, "test"}, err).ran, 8u);
  // Row 2 loses a field, the last row is cut mid-line (kill -9 during a write).
  std::vector<std::string> lines = lines_of(fs::path(dir) / "trials.jsonl");
  ASSERT_EQ(lines.size(), 8u);
  json incomplete = json::parse(lines[2]);
  incomplete.erase("belief_mismatch");
  lines[2] = incomplete.dump();
  std::string text;
  for (std::size_t i = 0; i < 7; ++i) text += lines[i] + "\n";
  text += lines[7].substr(0, lines[7].size() / 2);
  write_text(fs::path(dir) / "trials.jsonl", text);

  std::ostringstream again_err;
  const RunOutcome again = run_experiment(s, RunOptions{dir, 1, 0, 1, "test"}, again_err);
  EXPECT_EQ(again.resumed, 6u);
  EXPECT_EQ(again.ran, 2u);
  EXPECT_NE(again_err.str().find("t: 2 lines of " + dir + " set aside in " + (fs::path(dir) / kRejectedFile).string() +
                                 " (1 missing belief_mismatch; 1 not a JSON object); their trials run again"),
            std::string::npos)
      << again_err.str();
  const std::vector<std::string> rejected = lines_of(fs::path(dir) / kRejectedFile);
  ASSERT_EQ(rejected.size(), 2u);
  EXPECT_EQ(json::parse(rejected[0])["line"], 3);
  EXPECT_EQ(json::parse(rejected[0])["reason"], "missing belief_mismatch");
  EXPECT_EQ(json::parse(rejected[1])["file"], "trials.jsonl");
  EXPECT_EQ(json::parse(rejected[1])["text"], lines[7].substr(0, lines[7].size() / 2));
  // Only good rows are left, every one whole; the report equals an uninterrupted run's.
  const std::vector<std::string> kept = lines_of(fs::path(dir) / "trials.jsonl");
  EXPECT_EQ(kept.size(), 8u);
  for (const auto& line : kept) {
    const json row = json::parse(line, nullptr, false);
    ASSERT_FALSE(row.is_discarded()) << line;
    for (const auto& k : required_row_fields()) EXPECT_TRUE(row.contains(k)) << k;
  }
  EXPECT_EQ(strip_timing(dir), strip_timing(fresh));
  // A clean rerun sets nothing aside.
  std::ostringstream third;
  EXPECT_EQ(run_experiment(s, RunOptions{dir, 1, 0, 1, "test"}, third).resumed, 8u);
  EXPECT_EQ(third.str().find("set aside"), std::string::npos) << third.str();
}

TEST(ExperimentRunner, MergeRefusesTwoDifferentRowsForOneTrialNamingBothFiles) {
  const ExperimentSpec s = parse_experiment_spec(eight_trial_spec(), "s.json");
  const TempDir t("mergeconflict");
  const fs::path s0 = t.path / "s0", s1 = t.path / "s1";
  std::ostringstream err;
  run_experiment(s, RunOptions{s0.string(), 1, 0, 2, "test"}, err);
  run_experiment(s, RunOptions{s1.string(), 1, 1, 2, "test"}, err);
  // An identical copy of shard 0's rows in shard 1's directory (a trial run twice) is fine.
  fs::copy_file(s0 / "trials.0-of-2.jsonl", s1 / "trials.0-of-2.jsonl");
  merge_results({s0.string(), s1.string()}, (t.path / "m").string(), "test", err);
  EXPECT_EQ(lines_of(t.path / "m" / "trials.jsonl").size(), 8u);
  // The same trial with another result is refused, both places named.
  std::vector<std::string> lines = lines_of(s1 / "trials.0-of-2.jsonl");
  json changed = json::parse(lines[0]);
  changed["quality"] = changed["quality"].get<double>() + 1.0;
  lines[0] = changed.dump();
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  write_text(s1 / "trials.0-of-2.jsonl", text);
  std::string error;
  try {
    merge_results({s0.string(), s1.string()}, (t.path / "m2").string(), "test", err);
  } catch (const core::InputError& e) {
    error = e.what();
  }
  EXPECT_EQ(error, "merge: two different rows for trial " + changed["index"].dump() + ": " + (s0 / "trials.0-of-2.jsonl").string() +
                       " line 1 and " + (s1 / "trials.0-of-2.jsonl").string() + " line 1; remove the wrong one");
  EXPECT_FALSE(fs::exists(t.path / "m2" / "trials.jsonl"));
}

TEST(ExperimentRunner, ALockedDirectoryIsRefusedNamingTheHolder) {
  const ExperimentSpec s = parse_experiment_spec(eight_trial_spec(), "s.json");
  const TempDir t("lock");
  const fs::path dir = t.path / "d";
  fs::create_directories(dir);
  std::ostringstream err;
  {
    const DirLock held(dir, "--out");
    std::string error;
    try {
      run_experiment(s, RunOptions{dir.string(), 1, 0, 1, "test"}, err);
    } catch (const core::InputError& e) {
      error = e.what();
    }
    EXPECT_EQ(error, "--out: " + dir.string() + " is being written by another run (pid " + std::to_string(::getpid()) + ", lock " +
                         (dir / DirLock::kFileName).string() + "); wait for it to finish or use another directory");
    EXPECT_FALSE(fs::exists(dir / "trials.jsonl"));
  }
  EXPECT_EQ(run_experiment(s, RunOptions{dir.string(), 1, 0, 1, "test"}, err).ran, 8u);  // released
}

TEST(ExperimentRunner, TooLittleFreeSpaceIsRefusedBeforeTheFirstTrial) {
  const ExperimentSpec s = parse_experiment_spec(eight_trial_spec(), "s.json");
  const TempDir t("space");
  RunOptions o{(t.path / "d").string(), 1, 0, 1, "test"};
  o.min_free_bytes = std::uint64_t{1} << 60;
  std::ostringstream err;
  std::string error;
  try {
    run_experiment(s, o, err);
  } catch (const WriteError& e) {
    error = e.what();
  }
  EXPECT_EQ(error.rfind("--out: " + o.out_dir + ": ", 0), 0u) << error;
  EXPECT_NE(error.find(" KiB free, this run needs about 1125899906842624 KiB (--min-free-mib)"), std::string::npos) << error;
  EXPECT_TRUE(lines_of(fs::path(o.out_dir) / "trials.jsonl").empty());
}

TEST(DurableWrite, AFailedWriteNamesTheFileAndLeavesTheOldOne) {
  const TempDir t("durable");
  const fs::path f = t.path / "out.json";
  write_file_durably(f, "old\n", "-o");
  EXPECT_EQ(lines_of(f), std::vector<std::string>{"old"});
  std::string error;
  try {
    write_file_durably("/dev/full", "x", "-o");
  } catch (const WriteError& e) {
    error = e.what();
  }
  EXPECT_EQ(error, "-o: /dev/full: No space left on device");
  error.clear();
  try {
    write_file_durably(t.path / "no" / "such.json", "x", "-o");
  } catch (const WriteError& e) {
    error = e.what();
  }
  EXPECT_EQ(error, "-o: " + (t.path / "no" / "such.json").string() + ": cannot create a temporary file in " + (t.path / "no").string() +
                       ": No such file or directory");
  {
    DurableFile d(f, "--trace");
    d.write("new, never committed\n");
  }
  EXPECT_EQ(lines_of(f), std::vector<std::string>{"old"});
  DurableFile d(f, "--trace");
  d.write("new\n");
  d.commit();
  EXPECT_EQ(lines_of(f), std::vector<std::string>{"new"});
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(t.path)) entries += e.path().filename() == "out.json" ? 1 : 100;
  EXPECT_EQ(entries, 1u);  // no temporary file left
  AppendFile full("/dev/full", "--out");
  error.clear();
  try {
    full.append("{}\n");
  } catch (const WriteError& e) {
    error = e.what();
  }
  EXPECT_EQ(error, "--out: /dev/full: No space left on device");
}

}  // namespace
}  // namespace asymtre::experiments

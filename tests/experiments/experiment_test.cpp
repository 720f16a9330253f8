// Experiment specs (path-named errors), the runner (thread-count independence, resume, shards
// and merge) and the report files.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "asymtre/core/scenario_io.hpp"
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
  EXPECT_EQ(parse_experiment_spec(j, "s.json").sweep[1].target, AxisTarget::Faults);
  j = small_spec();
  j["extra"] = 1;
  EXPECT_NE(error_of(j).find("s.json: extra: unknown key"), std::string::npos);
  j = small_spec();
  j["sweep"][0] = {{"axis", "reply_timeout"}, {"range", {0.5, 0.1, 0.1}}};
  EXPECT_NE(error_of(j).find("s.json: sweep[0].range[1]"), std::string::npos) << error_of(j);
}

std::string strip_timing(const fs::path& dir) {
  std::ostringstream o;
  const json r = json::parse(std::ifstream(dir / "report.json"));
  for (json row : r["rows"]) {
    row.erase("timing");
    o << row.dump() << "\n";
  }
  o << r["aggregates"].dump();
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

TEST(ExperimentRunner, SeedsChangeTheStartOrder) {
  const ExperimentSpec s = parse_experiment_spec(small_spec(), "s.json");
  EXPECT_NE(run_trial_row(s, 0)["order"], run_trial_row(s, 1)["order"]);
}

}  // namespace
}  // namespace asymtre::experiments

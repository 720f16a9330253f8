// Runs the built `asymtre` binary with good and bad arguments, as scripts outside the project
// do (DESIGN §3 CLI contract), and checks exit codes, stdout and stderr.
#include <sys/wait.h>
#include <unistd.h>
#include <csignal>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "asymtre/compare/method.hpp"
#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/experiments/durable_write.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Result {
  int code = -1;
  std::string out, err;
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_file(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) / ("asymtre_cli_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path path(const std::string& name) const { return dir_ / name; }

  // Runs asymtre ARGS (stdin from `input` when given); captures both streams separately.
  Result run(const std::vector<std::string>& args, const std::string& input = "") const {
    std::string cmd = quote(ASYMTRE_CLI);
    for (const auto& a : args) cmd += " " + quote(a);
    const fs::path in = path("stdin"), out = path("stdout"), err = path("stderr");
    write_file(in, input);
    cmd += " <" + quote(in.string()) + " >" + quote(out.string()) + " 2>" + quote(err.string());
    const int status = std::system(cmd.c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_file(out);
    r.err = read_file(err);
    return r;
  }

  std::string scenario_file() const {
    const fs::path p = path("transport_simple.json");
    write_file(p, asymtre::core::transport_simple_json());
    return p.string();
  }

  fs::path dir_;
};

TEST_F(Cli, ValidateGoodFileExitsZeroWithNothingOnStdout) {
  const std::string file = scenario_file();
  const Result r = run({"validate", file});
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, file + ": valid (5 robots, 4 robot types, 7 schemas)\n");
}

TEST_F(Cli, ValidateBuiltinAndStdin) {
  EXPECT_EQ(run({"validate", "builtin:transport_simple"}).code, 0);
  const Result r = run({"validate", "-"}, asymtre::core::transport_simple_json());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST_F(Cli, ValidateBadFileExitsTwoWithPathNamedError) {
  json j = json::parse(asymtre::core::transport_simple_json());
  j["team"][3]["type"] = "V";
  const std::string file = path("bad.json").string();
  write_file(file, j.dump());
  const Result r = run({"validate", file});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, file + ": team[3].type: unknown robot type \"V\"\n");
}

TEST_F(Cli, ValidateMissingFileAndSyntaxErrorNameTheFile) {
  const std::string missing = path("missing.json").string();
  Result r = run({"validate", missing});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.rfind(missing + ": ", 0), 0u) << r.err;

  const std::string broken = path("broken.json").string();
  write_file(broken, "{\"name\": ");
  r = run({"validate", broken});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind(broken + ": line ", 0), 0u) << r.err;
}

TEST_F(Cli, UnknownBuiltinIsAnInputError) {
  const Result r = run({"validate", "builtin:nope"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "builtin:nope: unknown builtin scenario \"nope\" (known: transport_simple, tracking)\n");
}

TEST_F(Cli, UnknownSubcommand) {
  const Result r = run({"frobnicate"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  // The list grows as commands are added; the contract commands must be in it.
  const std::string head = "asymtre: unknown command \"frobnicate\" (known: ";
  const std::string tail = ")\nRun 'asymtre --help' for usage.\n";
  ASSERT_EQ(r.err.rfind(head, 0), 0u) << r.err;
  ASSERT_GE(r.err.size(), head.size() + tail.size());
  EXPECT_EQ(r.err.substr(r.err.size() - tail.size()), tail) << r.err;
  const std::string known = ", " + r.err.substr(head.size(), r.err.size() - head.size() - tail.size()) + ",";
  for (const char* command : {"check", "demo", "generate", "potential", "solve", "validate"})
    EXPECT_NE(known.find(std::string(", ") + command + ","), std::string::npos) << command << " in " << r.err;
}

TEST_F(Cli, NoSubcommandAndBadFlagsExitTwoNamingTheFlag) {
  Result r = run({});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("subcommand is required"), std::string::npos) << r.err;

  r = run({"validate", "builtin:transport_simple", "--bogus"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err,
            "asymtre validate: The following argument was not expected: --bogus\n"
            "Run 'asymtre validate --help' for usage.\n");

  r = run({"validate"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "asymtre validate: scenario is required\nRun 'asymtre validate --help' for usage.\n");

  r = run({"solve", "builtin:transport_simple", "--method", "x", "--seed", "abc"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--seed"), std::string::npos) << r.err;
}

// soak --trace: one trial of one method only (a readable trace); it writes the JSONL trace.
TEST_F(Cli, SoakTraceNeedsOneTrialAndOneMethod) {
  Result r = run({"soak", "--count", "2", "--method", "central", "--trace", "t.jsonl"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--trace: needs --count 1 and one --method"), std::string::npos) << r.err;
  r = run({"soak", "--count", "1", "--trace", "t.jsonl"});  // four methods by default
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--trace: needs --count 1 and one --method"), std::string::npos) << r.err;
  const std::string file = ::testing::TempDir() + "soak_trace.jsonl";
  r = run({"soak", "--count", "1", "--method", "central", "--trace", file, "-o", ::testing::TempDir() + "soak.json"});
  EXPECT_EQ(r.code, 0) << r.err;
  std::ifstream in(file);
  std::string first;
  ASSERT_TRUE(std::getline(in, first));
  EXPECT_EQ(first.rfind("{\"event\":", 0), 0U) << first;
}

TEST_F(Cli, HelpAndVersionExitZeroOnStdout) {
  Result r = run({"--help"});
  EXPECT_EQ(r.code, 0);
  for (const char* command : {"validate", "potential", "check", "generate", "solve", "demo"})
    EXPECT_NE(r.out.find(command), std::string::npos) << command;
  for (const char* command : {"validate", "potential", "check", "generate", "solve", "demo"}) {
    r = run({command, "--help"});
    EXPECT_EQ(r.code, 0) << command;
    EXPECT_NE(r.out.find(std::string("Usage: asymtre ") + command), std::string::npos) << r.out;
  }
  r = run({"--version"});
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out.rfind("asymtre ", 0), 0u);
}

TEST_F(Cli, SolveUnknownMethodListsEveryMethodWithItsParameters) {
  const Result r = run({"solve", "builtin:transport_simple", "--method", "foo"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.rfind("asymtre solve: --method: unknown method \"foo\"; the methods and their parameters", 0), 0u) << r.err;
  // DESIGN §1's ids and the search alone, each with its description and its parameters.
  const auto ids = asymtre::compare::builtin_methods().ids();
  EXPECT_EQ(ids, (std::vector<std::string>{"asymtre-d", "central", "replicated", "central-fallback", "exact", "search", "exact-mip"}));
  for (const auto& id : ids) {
    const auto* m = asymtre::compare::builtin_methods().find(id);
    EXPECT_NE(r.err.find("  " + id + ": " + m->description() + "\n"), std::string::npos) << id;
    for (const auto& p : m->params().specs()) EXPECT_NE(r.err.find(p.describe()), std::string::npos) << id << " " << p.name;
  }
  const Result help = run({"solve", "--help"});
  EXPECT_EQ(help.code, 0);
  for (const auto& id : ids) EXPECT_NE(help.out.find("  " + id + ": "), std::string::npos) << id;
  EXPECT_NE(help.out.find("budget_ms (default 10 s)"), std::string::npos) << help.out;
}

TEST_F(Cli, SolveOutputOfEveryMethodHasOneShapeAndChecksTheSame) {
  std::set<std::string> shape;
  for (const auto& method : asymtre::compare::builtin_methods().ids()) {
    const Result r = run({"solve", "builtin:transport_simple", "--method", method, "--seed", "3"});
    ASSERT_EQ(r.code, 0) << method << ": " << r.err;
    const json j = json::parse(r.out);
    for (const char* key : {"method", "status", "success", "quality", "belief_mismatch", "solution", "stats"})
      EXPECT_TRUE(j.contains(key)) << method << " lacks " << key;
    std::set<std::string> keys;
    for (const auto& [k, v] : j.items()) keys.insert(k);
    if (shape.empty()) shape = keys;
    EXPECT_EQ(keys, shape) << method;
    EXPECT_EQ(j["method"], method);
    EXPECT_EQ(j["status"], "solved") << method;
    EXPECT_EQ(j["belief_mismatch"], 0) << method;
    EXPECT_EQ(j["solution"]["robots"].size(), 5u) << method;
    for (const char* key : {"time_to_solution", "messages", "bytes", "operations", "by_type", "robots", "maintenance"})
      EXPECT_TRUE(j["stats"].contains(key)) << method << " stats lack " << key;
    // A `solve` result is accepted by `check`, from stdin, with the same score.
    const Result c = run({"check", "builtin:transport_simple", "-"}, r.out);
    ASSERT_EQ(c.code, 0) << method << ": " << c.err;
    EXPECT_EQ(json::parse(c.out)["quality"], j["quality"]) << method;
  }
}

TEST_F(Cli, SolveRequiresMethod) {
  const Result r = run({"solve", "builtin:transport_simple"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--method is required"), std::string::npos) << r.err;
}

TEST_F(Cli, PotentialOfTypeTwoRobotHasExactlyOneSolution) {
  const Result r = run({"potential", "builtin:transport_simple", "--robot", "r2"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const json j = json::parse(r.out);
  ASSERT_EQ(j["robots"].size(), 1u);
  const json& robot = j["robots"][0];
  EXPECT_EQ(robot["id"], "r2");
  EXPECT_EQ(robot["type"], "II");
  EXPECT_EQ(robot["self_sufficient"], false);
  ASSERT_EQ(robot["solutions"].size(), 1u);
  const json& s = robot["solutions"][0];
  EXPECT_EQ(s["activate"], json({"PS2", "MS1"}));
  EXPECT_EQ(s["receive"], json::parse(R"([{"info": "F1", "sent": "F2", "via": "CS1"}])"));
  EXPECT_TRUE(s["local_utility"].is_number());
  EXPECT_TRUE(robot["schemas"].contains("CS1"));
  EXPECT_TRUE(robot["schemas"]["MS1"]["utility"].is_number());
  EXPECT_EQ(j["c_max"], 3.0);
}

TEST_F(Cli, PotentialOfEveryRobotAndUnknownRobot) {
  Result r = run({"potential", "builtin:transport_simple"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["robots"].size(), 5u);
  EXPECT_EQ(j["robots"][0]["self_sufficient"], true);

  r = run({"potential", "builtin:transport_simple", "--robot", "r9"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "asymtre potential: --robot: unknown robot \"r9\" in builtin:transport_simple\n");
}

// Fig. 3 left as a solution file (DESIGN §3 format).
const char* kFig3Left = R"({"robots": {
  "r1": {"activate": ["PS1", "PS2", "MS1"], "receive": []},
  "r2": {"activate": ["PS2", "MS1"], "receive": [{"info": "F1", "sent": "F2", "via": "CS1", "from": "r5"}]},
  "r3": {"activate": ["PS2", "MS1"], "receive": [{"info": "F1", "sent": "F2", "via": "CS1", "from": "r5"}]},
  "r4": {"activate": ["PS2", "PS3", "PS4", "MS1"], "receive": [{"info": "F2", "sent": "F1", "via": "CS1", "from": "r1"}]},
  "r5": {"activate": ["PS1", "PS2", "MS1"], "receive": []}}})";

TEST_F(Cli, CheckValidSolution) {
  const std::string file = path("left.json").string();
  write_file(file, kFig3Left);
  const Result r = run({"check", scenario_file(), file});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["valid"], true);
  EXPECT_EQ(j["violations"], json::array());
  EXPECT_EQ(j["success"], true);
  EXPECT_GT(j["quality"].get<double>(), 0.0);
  EXPECT_EQ(j["coalitions"], json::parse(R"([["r1", "r4"], ["r2", "r3", "r5"]])"));
}

TEST_F(Cli, CheckInvalidSolutionExitsOne) {
  json j = json::parse(kFig3Left);
  j["robots"]["r2"]["receive"][0]["from"] = "r2";  // a robot cannot help itself
  const std::string file = path("self.json").string();
  write_file(file, j.dump());
  const Result r = run({"check", "builtin:transport_simple", file});
  EXPECT_EQ(r.code, 1) << r.err;
  const json out = json::parse(r.out);
  EXPECT_EQ(out["valid"], false);
  ASSERT_FALSE(out["violations"].empty());
  for (const json& v : out["violations"]) {
    EXPECT_TRUE(v["kind"].is_string());
    EXPECT_TRUE(v["message"].is_string());
    EXPECT_TRUE(v.contains("robot"));
  }
  EXPECT_EQ(out["violations"][0]["robot"], "r2");
}

TEST_F(Cli, CheckMalformedSolutionExitsTwo) {
  json j = json::parse(kFig3Left);
  j["robots"]["r2"]["activate"][0] = "PS9";
  const std::string file = path("unknown_schema.json").string();
  write_file(file, j.dump());
  Result r = run({"check", "builtin:transport_simple", file});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.rfind(file + ": ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("PS9"), std::string::npos) << r.err;

  r = run({"check", "builtin:transport_simple", path("none.json").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("none.json"), std::string::npos) << r.err;
}

TEST_F(Cli, GenerateCopiesThreeGivesFifteenRobotsThatValidate) {
  const std::string file = path("g3.json").string();
  Result r = run({"generate", "--builtin", "transport_simple", "--copies", "3", "-o", file});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  const json j = json::parse(read_file(file));
  EXPECT_EQ(j["team"].size(), 15u);
  r = run({"validate", file});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, file + ": valid (15 robots, 4 robot types, 7 schemas)\n");
}

TEST_F(Cli, GenerateRandomIsDeterministicAndChecksFlags) {
  const std::vector<std::string> args{"generate", "--base", scenario_file(), "--random",      "8",  "--seed",
                                      "7",        "--mix",  "I=1,II=2",      "--cost-jitter", "0.1"};
  const Result a = run(args), b = run(args);
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_EQ(json::parse(a.out)["team"].size(), 8u);
  EXPECT_EQ(run({"validate", "-"}, a.out).code, 0);

  Result r = run({"generate", "--builtin", "transport_simple", "--random", "4", "--mix", "V=1"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "--mix: unknown robot type \"V\" (known: I, II, III, IV)\n");
  r = run({"generate", "--builtin", "transport_simple", "--copies", "2", "--random", "3"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--copies"), std::string::npos) << r.err;
  r = run({"generate", "--builtin", "transport_simple"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "asymtre generate: one of --copies or --random is required\n");
  r = run({"generate", "--copies", "2"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "asymtre generate: one of --base or --builtin is required\n");
  r = run({"generate", "--builtin", "transport_simple", "--copies", "0"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--copies"), std::string::npos) << r.err;
}

TEST_F(Cli, DemoShowsBothFig3CoalitionsWithTheQualityCheckGives) {
  const Result text = run({"demo"});
  ASSERT_EQ(text.code, 0) << text.err;
  const Result js = run({"demo", "--json"});
  ASSERT_EQ(js.code, 0) << js.err;
  const json demo = json::parse(js.out);
  ASSERT_EQ(demo["figures"].size(), 2u);
  EXPECT_EQ(demo["potential"]["robots"].size(), 5u);

  std::size_t from = 0;
  for (const json& figure : demo["figures"]) {
    // The figure's solution, written to a file, gets the same score from `check`.
    const std::string file = path(figure["name"].get<std::string>() + ".json").string();
    write_file(file, figure["solution"].dump());
    const Result c = run({"check", "builtin:transport_simple", file});
    ASSERT_EQ(c.code, 0) << c.err;
    const json checked = json::parse(c.out);
    EXPECT_EQ(checked["valid"], true);
    EXPECT_EQ(checked["success"], true);
    EXPECT_EQ(checked["quality"], figure["evaluation"]["quality"]);

    char quality[64];
    std::snprintf(quality, sizeof quality, "quality Q = %.4f", checked["quality"].get<double>());
    const std::string title = figure["name"] == "fig3_left" ? "Fig. 3 left" : "Fig. 3 right";
    const std::size_t at = text.out.find(title, from);
    ASSERT_NE(at, std::string::npos) << title;
    const std::size_t q = text.out.find(quality, at);
    EXPECT_NE(q, std::string::npos) << quality << "\n" << text.out;
    from = q;
  }
  EXPECT_EQ(demo["figures"][0]["evaluation"]["coalitions"], json::parse(R"([["r1", "r4"], ["r2", "r3", "r5"]])"));
  EXPECT_EQ(demo["figures"][1]["evaluation"]["coalitions"], json::parse(R"([["r1", "r2", "r4"], ["r3", "r5"]])"));
}

}  // namespace

namespace {

TEST_F(Cli, ReproduceReportsTheSimpleCaseBesideThePaper) {
  const Result r = run({"reproduce", "--eq3-trials", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  // k = 2 always succeeds; k = 1 without jitter too, 99 of 120 with the default 2 ms jitter.
  EXPECT_NE(r.out.find("| 2 | 100 % | 120/120 | 120/120 |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| 1 | 50 % | 120/120 | 99/120 |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Fig. 3 left"), std::string::npos);
  EXPECT_NE(r.out.find("Fig. 3 right"), std::string::npos);
  EXPECT_NE(r.out.find("| t_min = n e s / r + v (s) | 0.50064 |"), std::string::npos);
  const Result bad = run({"reproduce", "--eq3-trials", "0"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--eq3-trials"), std::string::npos) << bad.err;
}

TEST_F(Cli, Table5PrintsThePaperLayoutAndWritesTheReport) {
  const std::string report = path("table5.json").string(), dir = path("t5").string();
  const Result r = run({"table5", "--n-min", "5", "--n-max", "10", "--seeds", "1", "2", "--out", dir, "-o", report});
  ASSERT_EQ(r.code, 0) << r.err;
  // Progress on stderr (its last line counts every trial of the run).
  EXPECT_NE(r.err.find("asymtre table5: "), std::string::npos) << r.err;
  EXPECT_NE(
      r.out.find("| Method | Computational Complexity | Solution Quality | Robustness | Maintenance of Knowledge Base | Time per trial |"),
      std::string::npos)
      << r.out;
  for (const char* row : {"| 1. ASyMTRe-D (with execution phase and acknowledged confirmations) |",
                          "| 1p. ASyMTRe-D, the paper's protocol (negotiation only, one confirmation) |",
                          "| 2. Centralized ASyMTRe on one robot (base station) |", "| 3. Centralized ASyMTRe on every robot |"})
    EXPECT_NE(r.out.find(row), std::string::npos) << row;
  // Stated at one n (the largest swept n up to 20), intervals over the seeds of that point.
  EXPECT_NE(r.out.find("Every cell at n = 10: mean ± 95% CI (Student t) over 2 seeds"), std::string::npos) << r.out;
  // Copies close at the root (paper/centralized.md): a constant node count, not a fitted exponent;
  // the exhaustive search is measured where it finishes and extrapolated (marked) beyond.
  EXPECT_NE(
      r.out.find("optimum: B&B nodes 1 at every n (each proven); exhaustive orderings 5.04e+04 ops at n=10 (measured, 720 orderings)"),
      std::string::npos)
      << r.out;
  // At a larger n the same cell is marked as an extrapolation.
  const Result big =
      run({"table5", "--n-min", "15", "--n-max", "20", "--report-n", "20", "--seeds", "1", "--out", path("t5x").string(), "-o", "-"});
  ASSERT_EQ(big.code, 0) << big.err;
  EXPECT_NE(big.out.find("exhaustive orderings: measured up to n=15"), std::string::npos) << big.out;
  EXPECT_NE(big.out.find("ops EXTRAPOLATED (ops per ordering x n/15 x orderings)"), std::string::npos) << big.out;
  const nlohmann::json j = nlohmann::json::parse(read_file(report));
  EXPECT_EQ(j["stated_n"], 10);
  EXPECT_EQ(j["complexity"].size(), 2u);
  ASSERT_TRUE(j["fits"]["asymtre_d_ops_per_robot_m"].is_object()) << j["fits"].dump();
  // Every n is in the JSON: the protocol aggregates hold both team sizes for every method and fault.
  std::set<int> ns;
  for (const auto& a : j["aggregates"]["table5_protocols"]) ns.insert(a["point"]["n"].get<int>());
  EXPECT_EQ(ns, (std::set<int>{5, 10}));
  // The trials are an experiment's result directories (resumable): a rerun runs nothing.
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(dir) / "table5_protocols" / "trials.jsonl"));
  const Result again = run({"table5", "--n-min", "5", "--n-max", "10", "--seeds", "1", "2", "--out", dir, "-o", "-"});
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("table5_protocols: 208 of 208 trials already in"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("table5_variants: 24 of 24 trials already in"), std::string::npos) << again.err;  // the same seeds
  EXPECT_EQ(again.out, r.out);
  const Result het =
      run({"table5", "--heterogeneous", "--n-min", "5", "--n-max", "5", "--seeds", "1", "--out", path("t5h").string(), "-o", "-"});
  ASSERT_EQ(het.code, 0) << het.err;
  EXPECT_NE(het.out.find("Random teams of the paper's types (a new team per seed"), std::string::npos) << het.out;
  const Result bad = run({"table5", "--n-min", "7"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--n-min: 7 must be a multiple of 5"), std::string::npos) << bad.err;
  const Result bad_n = run({"table5", "--n-max", "10", "--report-n", "15", "--out", path("t5b").string()});
  EXPECT_EQ(bad_n.code, 2);
  EXPECT_NE(bad_n.err.find("--report-n: 15 is not one of the swept n"), std::string::npos) << bad_n.err;
}

}  // namespace

namespace {

// The mission-end rules hold only with the execution phase: without it there is no mission end.
TEST_F(Cli, MissionEndRulesApplyOnlyWithTheExecutionPhase) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--method", "asymtre-d", "--param", "execution=false", "--order",
                                                                        "r1,r2,r3,r4,r5", "--param", "start_gap=5"},
                                               {"--method", "asymtre-d", "--param", "execution=false", "--param", "mission_time=0"},
                                               {"--method", "central", "--param", "execution=false", "--param", "collect_window=20"}}) {
    std::vector<std::string> full{"solve", "builtin:transport_simple"};
    full.insert(full.end(), args.begin(), args.end());
    const Result r = run(full);
    EXPECT_EQ(r.code, 0) << args[1] << " " << r.err;
  }
}

TEST_F(Cli, BadMethodParametersNameTheKey) {
  // The unknown-key message lists the method's declared parameters, in declaration order.
  std::string central_keys;
  for (const auto& p : asymtre::compare::builtin_methods().find("central")->params().specs())
    central_keys += (central_keys.empty() ? "" : ", ") + p.name;
  EXPECT_EQ(central_keys.rfind("operations, seconds_per_operation, collect_window, loss, jitter_us, bandwidth_bps, max_events", 0), 0u);
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--method", "asymtre-d", "--param", "loss=2"}, "--param loss: must be in [0.0, 1.0], got 2\n"},
      {{"--method", "asymtre-d", "--param", "simple_requests=1"}, "--param simple_requests: expected true or false, got 1\n"},
      {{"--method", "asymtre-d", "--order", "r1,r1,r2,r3,r4"}, "--order: robot \"r1\" listed twice\n"},
      {{"--method", "asymtre-d", "--param", "order=r1,r1,r2,r3,r4"}, "--param order: robot \"r1\" listed twice\n"},
      {{"--method", "search", "--budget-ms", "-5"}, "--budget-ms: must be in [0.0, 1000000000.0], got -5\n"},
      {{"--method", "search", "--budget-ms", "1e13"}, "--budget-ms: must be in [0.0, 1000000000.0], got 10000000000000.0\n"},
      {{"--method", "search", "--max-orderings", "0"}, "--max-orderings: must be in [1, 2^63-1], got 0\n"},
      {{"--method", "search", "--max-orderings", "1.5"}, "--max-orderings: expected an integer in [1, 2^63-1], got 1.5\n"},
      {{"--method", "asymtre-d", "--order", "r1,r2"}, "--order: names 2 robots, the team has 5\n"},
      {{"--method", "central", "--loss", "2"}, "--loss: must be in [0.0, 1.0], got 2\n"},
      {{"--method", "central", "--loss", "x"}, "--loss: expected a number, got \"x\"\n"},
      // Given twice, it is the conflict that is refused, before either value is read.
      {{"--method", "central", "--param", "loss=0.5", "--loss", "2"},
       "asymtre solve: --loss 2 and --param loss=0.5 both set loss; give it once\n"},
      // A key no flag set keeps its --param name, also when some flag was given.
      {{"--method", "asymtre-d", "--budget-ms", "100", "--param", "reply_timeout=0"},
       "--param reply_timeout: must be in [0.001, 1000000.0], got 0\n"},
      {{"--method", "central-fallback", "--param", "execution=false", "--budget-ms", "100"},
       "--param execution: central-fallback needs the execution phase to detect a silent base\n"},
      {{"--method", "central", "--param", "period=2", "--param", "detection_timeout=1"},
       "--param detection_timeout: must be longer than the period (2.0 s: every stream message would be late), got 1.0\n"},
      {{"--method", "asymtre-d", "--param", "period=2", "--param", "detection_timeout=2"},
       "--param detection_timeout: must be longer than the period (2.0 s: every stream message would be late), got 2.0\n"},
      // A helper's hold against the requester's reply timeout, whichever of the two is given.
      {{"--method", "asymtre-d", "--param", "confirmation_timeout=0.5"},
       "--param confirmation_timeout: must be longer than the reply timeout (0.75 s: every offer would expire before the requester ranks), "
       "got 0.5\n"},
      {{"--method", "asymtre-d", "--param", "reply_timeout=5"},
       "--param reply_timeout: must be shorter than the confirmation timeout (4.0 s: every offer would expire before the requester ranks), "
       "got 5.0\n"},
      {{"--method", "asymtre-d", "--param", "reply_timeout=2", "--param", "confirmation_timeout=2"},
       "--param confirmation_timeout: must be longer than the reply timeout (2.0 s: every offer would expire before the requester ranks), "
       "got 2.0\n"},
      // The backoff is compared in the agent's microsecond ticks: one that rounds to the timeout.
      {{"--method", "asymtre-d", "--param", "reply_timeout=0.001", "--param", "reply_backoff=0.0009999999"},
       "--param reply_backoff: must be shorter than the reply timeout (0.001 s), got 0.0009999999\n"},
      // The execution phase's mission end against the start order and against planning.
      {{"--method", "asymtre-d", "--param", "mission_time=0"},
       "--param mission_time: must be > 0 with the execution phase (the mission would end before any robot starts), got 0\n"},
      {{"--method", "asymtre-d", "--order", "r1,r2,r3,r4,r5", "--param", "start_gap=5"},
       "--param start_gap: the last robot of order would start at 20.0 s, not before the mission end (mission_time 20.0 s), got 5.0\n"},
      {{"--method", "central", "--param", "collect_window=20"},
       "--param collect_window: the base would plan at 20.0 s, not before the mission end (mission_time 20.0 s)\n"},
      {{"--method", "replicated", "--param", "collect_window=25", "--param", "mission_time=25"},
       "--param collect_window: the robots would plan at 25.0 s, not before the mission end (mission_time 25.0 s)\n"},
      {{"--method", "replicated", "--param", "consistency_rounds=10", "--param", "digest_interval=2"},
       "--param consistency_rounds: with the digest rounds the robots would plan at 21.0 s, not before the mission end (mission_time 20.0 "
       "s)\n"},
      // Derived constraints: a backoff no reply could wait out, against the reply timeout in force.
      {{"--method", "asymtre-d", "--param", "reply_backoff=1"},
       "--param reply_backoff: must be shorter than the reply timeout (0.75 s), got 1.0\n"},
      {{"--method", "asymtre-d", "--param", "reply_backoff=0.5", "--param", "reply_timeout=0.5"},
       "--param reply_backoff: must be shorter than the reply timeout (0.5 s), got 0.5\n"},
      {{"--method", "asymtre-d", "--param", "confirmation_timeout=1e13"},
       "--param confirmation_timeout: must be in [0.001, 1000000.0], got 10000000000000.0\n"},
      {{"--method", "asymtre-d", "--param", "reply_timeout=0"}, "--param reply_timeout: must be in [0.001, 1000000.0], got 0\n"},
      {{"--method", "replicated", "--param", "jitter_us=-1"}, "--param jitter_us: must be in [0.0, 1000000000.0], got -1\n"},
      {{"--method", "replicated", "--param", "consistency_rounds=1.5"},
       "--param consistency_rounds: expected an integer in [0, 100], got 1.5\n"},
      {{"--method", "replicated", "--param", "consistency_rounds=4294967296"},
       "--param consistency_rounds: must be in [0, 100], got 4294967296\n"},
      {{"--method", "central", "--param", "order=r1"}, "--param order: unknown parameter for central (known: " + central_keys + ")\n"},
      {{"--method", "search", "--param", "symmetry=3"}, "--param symmetry: expected true or false, got 3\n"},
      {{"--method", "exact", "--param", "nodes=0"}, "--param nodes: must be in [1, 2^63-1], got 0\n"},
      {{"--method", "exact", "--param", "nodes=18446744073709551615"},
       "--param nodes: expected an integer in [1, 2^63-1], got 18446744073709551615\n"},
      {{"--method", "exact", "--trace", "t.jsonl"}, "asymtre solve: --trace: method exact sends no messages (it runs on no network)\n"},
  };
  for (const auto& [args, message] : cases) {
    std::vector<std::string> full{"solve", "builtin:transport_simple"};
    full.insert(full.end(), args.begin(), args.end());
    const Result r = run(full);
    EXPECT_EQ(r.code, 2) << message;
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err, message);
  }
}

// --- hostile input: exit 2 with an exact message, never a signal ---------------------

TEST_F(Cli, DeeplyNestedFilesAreRejectedNotCrashedOn) {
  const std::string deep = std::string(150000, '[') + std::string(150000, ']');
  const std::string file = path("deep.json").string();
  write_file(file, deep);
  Result r = run({"check", "builtin:transport_simple", file});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, file + ": nesting deeper than 256 levels\n");
  const std::string wrapped = path("wrapped.json").string();  // a `solve` result whose solution is deep
  write_file(wrapped, "{\"solution\": " + deep + "}");
  r = run({"check", "builtin:transport_simple", wrapped});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, wrapped + ": nesting deeper than 256 levels\n");
  r = run({"validate", file});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, file + ": nesting deeper than 256 levels\n");
  r = run({"check", "builtin:transport_simple", "-"}, deep);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "<stdin>: nesting deeper than 256 levels\n");
}

TEST_F(Cli, UnreadableFileArgumentsSayWhy) {
  Result r = run({"validate", "/dev/zero"});  // read until bad_alloc before
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "/dev/zero: larger than 64 MiB (the input size limit; asymtre --max-input-mib N raises it)\n");
  r = run({"validate", dir_.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, dir_.string() + ": is a directory\n");
  r = run({"check", "builtin:transport_simple", dir_.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, dir_.string() + ": is a directory\n");
  r = run({"validate", ""});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "scenario: empty file name\n");
  r = run({"check", "builtin:transport_simple", ""});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "solution: empty file name\n");
}

TEST_F(Cli, CheckRejectsStdinTwice) {
  const Result r = run({"check", "-", "-"}, asymtre::core::transport_simple_json());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "asymtre check: the scenario and the solution cannot both be - (stdin can be read only once)\n");
}

TEST_F(Cli, TrailingNulByteIsRejectedWithItsOffset) {
  const std::string text = kFig3Left;
  const std::string file = path("nul.json").string();
  write_file(file, text + std::string(1, '\0'));
  Result r = run({"check", "builtin:transport_simple", file});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find(file + ": line 6, column "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("NUL byte at byte offset " + std::to_string(text.size())), std::string::npos) << r.err;
  write_file(file, text);
  EXPECT_EQ(run({"check", "builtin:transport_simple", file}).code, 0);
}

TEST_F(Cli, LookAlikeRobotIdIsRejectedAtLoad) {
  json j = json::parse(asymtre::core::transport_simple_json());
  j["team"][1]["id"] = "r1\u200b";  // r1 + zero-width space
  const std::string file = path("lookalike.json").string();
  write_file(file, j.dump());
  const Result r = run({"validate", file});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, file + ": team[1].id: robot id \"r1\\u200b\" contains U+200B, an invisible format character\n");
}

TEST_F(Cli, CheckNamesTheUnknownProviderAndTheMissingInput) {
  json j = json::parse(kFig3Left);
  j["robots"]["r2"]["receive"][0]["from"] = "r9";
  j["robots"]["r3"]["receive"] = json::array();  // F1 simply missing: no cycle anywhere
  const std::string file = path("bad.json").string();
  write_file(file, j.dump());
  const Result r = run({"check", "builtin:transport_simple", file});
  EXPECT_EQ(r.code, 1) << r.err;
  const json out = json::parse(r.out);
  std::set<std::string> messages;
  for (const json& v : out["violations"]) messages.insert(v["message"].get<std::string>());
  EXPECT_TRUE(messages.count("r2: receives F1 from an unknown robot \"r9\"")) << r.out;
  EXPECT_TRUE(messages.count("r3: MS1 is missing input F1: not received and not produced by an activated schema whose inputs are met"))
      << r.out;
  EXPECT_EQ(r.out.find("without a cycle"), std::string::npos) << r.out;
}

// A relay chain r1 -> r2 -> ... -> rn: the recursive cycle check overflowed the stack at 100 000
// robots and reading the solution was quadratic. Kept at 5000 robots for the sanitizer build;
// 100 000 robots are checked with a release build (paper/MEASUREMENTS.md).
TEST_F(Cli, CheckLongRelayChain) {
  constexpr int kRobots = 5000;
  json sc = json::parse(R"({"name": "relay_chain",
    "information": {"L": {}, "M": {}},
    "schemas": {
      "PS_sense": {"kind": "PS", "sensors": ["laser"], "inputs": [[]], "outputs": ["L"], "cost": 1, "probability": 0.9},
      "MS_go": {"kind": "MS", "sensors": [], "inputs": [["L"]], "outputs": ["M"], "cost": 0, "probability": 0.9},
      "CS_share": {"kind": "CS", "sensors": ["radio"], "transfers": {"L": "L"}, "cost": 1, "probability": 0.9}},
    "robot_types": {"source": {"sensors": ["laser", "radio"], "schemas": ["PS_sense", "MS_go", "CS_share"]},
                    "relay": {"sensors": ["radio"], "schemas": ["MS_go", "CS_share"]}},
    "team": [], "task": ["MS_go"], "parameters": {"w": 0.5, "max_to_help": 1}})");
  json robots = json::object();
  for (int i = 1; i <= kRobots; ++i) {
    const std::string id = "r" + std::to_string(i);
    sc["team"].push_back({{"id", id}, {"type", i == 1 ? "source" : "relay"}});
    robots[id] = i == 1 ? json{{"activate", {"PS_sense", "MS_go"}}, {"receive", json::array()}}
                        : json{{"activate", {"MS_go"}},
                               {"receive", {{{"info", "L"}, {"sent", "L"}, {"via", "CS_share"}, {"from", "r" + std::to_string(i - 1)}}}}};
  }
  const std::string scenario = path("chain.json").string(), solution = path("chain_solution.json").string();
  write_file(scenario, sc.dump());
  write_file(solution, json{{"robots", robots}}.dump());
  const Result r = run({"check", scenario, solution});
  ASSERT_EQ(r.code, 0) << r.err;
  const json out = json::parse(r.out);
  EXPECT_EQ(out["valid"], true);
  EXPECT_EQ(out["solved"], kRobots);
  ASSERT_EQ(out["coalitions"].size(), 1u);
  EXPECT_EQ(out["coalitions"][0].size(), static_cast<std::size_t>(kRobots));
  EXPECT_EQ(out["robot_quality"].size(), static_cast<std::size_t>(kRobots));
}

}  // namespace

namespace {

// Numbers users type are checked as text: nothing wraps, truncates or becomes NaN (exit 2 naming the flag).
TEST_F(Cli, NumericFlagsAreRangeCheckedNotWrapped) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"solve", "builtin:transport_simple", "--method", "search", "--seed", "-1"},
       "asymtre solve: --seed: a seed is an integer in [0, 18446744073709551615], got \"-1\""},
      {{"solve", "builtin:transport_simple", "--method", "search", "--seed", "18446744073709551616"},
       "asymtre solve: --seed: a seed is an integer in [0, 18446744073709551615], got \"18446744073709551616\""},
      {{"reproduce", "--start-gap", "nan"}, "asymtre reproduce: --start-gap: must be a number in [0.0, 1000000.0], got \"nan\""},
      {{"reproduce", "--jitter-us", "2147483648"},
       "asymtre reproduce: --jitter-us: must be an integer in [0, 1000000000], got \"2147483648\""},
      {{"generate", "--builtin", "transport_simple", "--copies", "0"},
       "asymtre generate: --copies: must be an integer in [1, 20000], got \"0\""},
      {{"generate", "--builtin", "transport_simple", "--copies", "2147483647"},
       "asymtre generate: --copies: must be an integer in [1, 20000], got \"2147483647\""},
      {{"generate", "--builtin", "transport_simple", "--random", "1000000000"},
       "asymtre generate: --random: must be an integer in [1, 100000], got \"1000000000\""},
      {{"table5", "--n-max", "100000"}, "asymtre table5: --n-max: must be an integer in [5, 1000], got \"100000\""},
      {{"table5", "--threads", "1000"}, "asymtre table5: --threads: must be an integer in [1, 256], got \"1000\""},
  };
  for (const auto& [args, message] : cases) {
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << message;
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err.rfind(message, 0), 0u) << r.err;
  }
  // The largest seed is a seed, and the result carries it.
  const Result r = run({"solve", "builtin:transport_simple", "--method", "search", "--seed", "18446744073709551615"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["seed"].get<std::uint64_t>(), 18446744073709551615ULL);
}

}  // namespace

namespace {

TEST_F(Cli, TheInputLimitIsAFlag) {
  Result r = run({"--max-input-mib", "1", "validate", "/dev/zero"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "/dev/zero: larger than 1 MiB (the input size limit; asymtre --max-input-mib N raises it)\n");
  r = run({"--max-input-mib", "0", "validate", "builtin:transport_simple"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("asymtre: --max-input-mib: must be an integer in [1, 256], got \"0\"", 0), 0u) << r.err;
  // Past what the machine parses within its memory (4096 MiB of /dev/urandom once ran out of it).
  r = run({"--max-input-mib", "4096", "validate", "/dev/urandom"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("asymtre: --max-input-mib: must be an integer in [1, 256], got \"4096\"", 0), 0u) << r.err;
  r = run({"--max-input-mib", "128", "validate", "builtin:transport_simple"});
  EXPECT_EQ(r.code, 0) << r.err;
}

// --- durable results, one writer, flags that cannot conflict ----------------------

// Runs `script` with sh; stdout and stderr captured apart. ASYMTRE stands for the binary (a
// build path: no quotes or spaces, so it can stand inside quoted text too).
Result shell(const std::string& script, const fs::path& dir) {
  std::string cmd = script;
  for (std::size_t at; (at = cmd.find("ASYMTRE")) != std::string::npos;) cmd.replace(at, 7, ASYMTRE_CLI);
  const fs::path out = dir / "sh.stdout", err = dir / "sh.stderr";
  const int status = std::system(("(" + cmd + ") >" + quote(out.string()) + " 2>" + quote(err.string())).c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

// A small tmpfs needs a user and mount namespace (unshare -rm); some sandboxes refuse one.
bool can_mount_tmpfs(const fs::path& dir) {
  const fs::path m = dir / "probe";
  fs::create_directories(m);
  return std::system(("unshare -rm sh -c 'mount -t tmpfs -o size=64k tmpfs " + m.string() + "' >/dev/null 2>&1").c_str()) == 0;
}

// A spec of `count` quick trials (exact on the simple case).
std::string quick_spec(const fs::path& file, int count) {
  write_file(file, R"({"name": "q", "methods": ["exact"], "seeds": {"first": 1, "count": )" + std::to_string(count) + "}}");
  return file.string();
}

TEST_F(Cli, StdoutThatCannotBeWrittenIsExitTwoNamingIt) {
  for (const std::string& args :
       {std::string("solve builtin:transport_simple --method central"), std::string("generate --builtin transport_simple --copies 400"),
        std::string("potential builtin:transport_simple"), std::string("demo --json"), std::string("soak --count 1 --method central")}) {
    const Result r = shell("ASYMTRE " + args + " >/dev/full", dir_);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("asymtre: stdout: write failed: No space left on device"), std::string::npos) << args << "\n" << r.err;
  }
  EXPECT_EQ(shell("ASYMTRE solve builtin:transport_simple --method central >/dev/null", dir_).code, 0);
}

TEST_F(Cli, OutputFilesThatCannotBeWrittenAreExitTwoNamingFileAndError) {
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::string missing = path("no/such/dir/out.json").string();
  const std::vector<Case> cases{
      {{"generate", "--builtin", "transport_simple", "--copies", "2", "-o", "/dev/full"}, "-o: /dev/full: No space left on device"},
      {{"soak", "--count", "1", "--method", "central", "-o", "/dev/full"}, "-o: /dev/full: No space left on device"},
      {{"soak", "--count", "1", "--method", "central", "--trace", "/dev/full", "-o", path("s.json").string()},
       "--trace: /dev/full: No space left on device"},
      {{"solve", "builtin:transport_simple", "--method", "central", "--trace", "/dev/full"}, "--trace: /dev/full: No space left on device"},
      {{"table5", "--n-max", "5", "--seeds", "1", "--out", path("t5full").string(), "-o", "/dev/full"},
       "--output: /dev/full: No space left on device"},
      {{"generate", "--builtin", "transport_simple", "--copies", "2", "-o", missing},
       "-o: " + missing + ": cannot create a temporary file in " + path("no/such/dir").string() + ": No such file or directory"},
  };
  for (const Case& c : cases) {
    const Result r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args[0] << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args[0] << "\n" << r.err;
  }
}

TEST_F(Cli, AFullDiskStopsTheExperimentAtTheFirstFailedWrite) {
  if (!can_mount_tmpfs(dir_)) GTEST_SKIP() << "unshare -rm with a tmpfs mount is not permitted here (no user or mount namespace)";
  const std::string spec = quick_spec(path("q.json"), 5000);
  const fs::path disk = path("disk"), kept = path("kept.jsonl");
  fs::create_directories(disk);
  auto in_tmpfs = [&](const std::string& size, const std::string& inner) {
    return shell("unshare -rm sh -c " + quote("mount -t tmpfs -o size=" + size + " tmpfs " + disk.string() + " && " + inner), dir_);
  };
  // Clearly too little: refused before any trial, naming the directory.
  Result r = in_tmpfs("256k", "ASYMTRE experiment " + spec + " --out " + (disk / "x").string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("--out: " + (disk / "x").string() + ": ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(" KiB free, this run needs about 21024 KiB (1 MiB + 4 KiB per trial)"), std::string::npos) << r.err;
  // Without the check the disk fills: exit 2 naming trials.jsonl and ENOSPC, no trial after it,
  // and every row kept whole.
  r = in_tmpfs("256k", "ASYMTRE experiment " + spec + " --threads 1 --min-free-mib 0 --out " + (disk / "x").string() + "; rc=$?; cp " +
                           (disk / "x" / "trials.jsonl").string() + " " + kept.string() + "; exit $rc");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--out: " + (disk / "x" / "trials.jsonl").string() + ": No space left on device"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("q: stopped at the first failed write; trials kept: "), std::string::npos) << r.err;
  std::ifstream in(kept);
  std::size_t rows = 0;
  for (std::string line; std::getline(in, line); ++rows) ASSERT_FALSE(json::parse(line, nullptr, false).is_discarded()) << line;
  EXPECT_GT(rows, 10u);
  EXPECT_LT(rows, 5000u);
  EXPECT_NE(r.err.find("trials kept: " + std::to_string(rows) + " of 5000 in "), std::string::npos) << r.err;
  // A file that does not fit leaves nothing behind, not a cut file nor a temporary one.
  r = in_tmpfs("64k", "ASYMTRE generate --builtin transport_simple --copies 2000 -o " + (disk / "big.json").string() + "; rc=$?; ls -A " +
                          disk.string() + "; exit $rc");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("-o: " + (disk / "big.json").string() + ": No space left on device"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");  // ls: an empty directory
}

TEST_F(Cli, ASecondExperimentIntoTheSameDirectoryExitsTwoNamingTheFirstsPid) {
  const std::string spec = quick_spec(path("q.json"), 100000);
  const fs::path out = path("out"), pidfile = path("first.pid");
  // The first run, in the background (its own process), holds the lock while it runs.
  ASSERT_EQ(
      shell("ASYMTRE experiment " + spec + " --threads 1 --out " + out.string() + " >/dev/null 2>&1 & echo $! > " + pidfile.string(), dir_)
          .code,
      0);
  const std::string pid = [&] {
    std::string p = read_file(pidfile);
    while (!p.empty() && p.back() == '\n') p.pop_back();
    return p;
  }();
  ASSERT_FALSE(pid.empty());
  for (int i = 0; i < 600 && read_file(out / ".asymtre.lock") != pid + "\n"; ++i) ::usleep(100'000);
  ASSERT_EQ(read_file(out / ".asymtre.lock"), pid + "\n");
  const Result second = run({"experiment", spec, "--out", out.string()});
  ::kill(static_cast<pid_t>(std::stoi(pid)), SIGKILL);
  EXPECT_EQ(second.code, 2) << second.err;
  EXPECT_EQ(second.err, "--out: " + out.string() + " is being written by another run (pid " + pid + ", lock " +
                            (out / ".asymtre.lock").string() + "); wait for it to finish or use another directory\n");
  // Killed (kill -9), its lock went with it.
  bool free = false;
  for (int i = 0; i < 100 && !free; ++i) {
    try {
      const asymtre::experiments::DirLock lock(out, "--out");
      free = true;
    } catch (const std::exception&) {
      ::usleep(50'000);
    }
  }
  EXPECT_TRUE(free);
}

TEST_F(Cli, AKeyGivenTwiceIsExitTwoNamingBoth) {
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases{
      {{"--loss", "0.1", "--param", "loss=0.5"}, "asymtre solve: --loss 0.1 and --param loss=0.5 both set loss; give it once"},
      {{"--param", "loss=0.5", "--loss", "0.1"}, "asymtre solve: --loss 0.1 and --param loss=0.5 both set loss; give it once"},
      {{"--order", "r1,r2,r3,r4,r5", "--param", "order=r5,r4,r3,r2,r1"},
       "asymtre solve: --order r1,r2,r3,r4,r5 and --param order=r5,r4,r3,r2,r1 both set order; give it once"},
      {{"--budget-ms", "100", "--param", "budget_ms=200"},
       "asymtre solve: --budget-ms 100 and --param budget_ms=200 both set budget_ms; give it once"},
      {{"--param", "pn_wait=1", "--param", "pn_wait=2"},
       "asymtre solve: --param pn_wait=1 and --param pn_wait=2 both set pn_wait; give it once"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args{"solve", "builtin:transport_simple", "--method", "asymtre-d"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << c.message << "\n" << r.err;
    EXPECT_EQ(r.err, c.message + "\n");
    EXPECT_EQ(r.out, "");
  }
  // A repeatable flag naming one thing twice.
  for (const auto& [args, message] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"potential", "builtin:transport_simple", "--robot", "r1", "--robot", "r2", "--robot", "r1"},
            "asymtre potential: --robot: \"r1\" given twice\n"},
           {{"soak", "--count", "1", "--method", "central", "--method", "central"}, "asymtre soak: --method: \"central\" given twice\n"},
           {{"table5", "--n-max", "5", "--seeds", "1", "2", "1"}, "asymtre table5: --seeds: 1 given twice\n"}}) {
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << message;
    EXPECT_EQ(r.err, message);
  }
  // The same flag twice: CLI11 refuses it, naming the flag.
  const Result twice = run({"solve", "builtin:transport_simple", "--method", "asymtre-d", "--loss", "0.1", "--loss", "0.2"});
  EXPECT_EQ(twice.code, 2);
  EXPECT_NE(twice.err.find("--loss"), std::string::npos) << twice.err;
}

TEST_F(Cli, RobotIdsCarryNoCharacterTheFaultAndOrderFlagsSeparateOn) {
  for (const char* id : {"c@1", "d:e", "a,b"}) {
    json j = json::parse(asymtre::core::transport_simple_json());
    j["team"][2]["id"] = id;
    const std::string file = path("id.json").string();
    write_file(file, j.dump());
    const Result r = run({"validate", file});
    EXPECT_EQ(r.code, 2) << id;
    EXPECT_EQ(r.err, file + ": team[2].id: robot id \"" + id + "\" contains '" + std::string(1, id[1]) +
                         "', a separator of the fault and order flags (--kill ROBOT@WHEN, --sensor-fail ROBOT:SENSOR@WHEN, "
                         "--partition R1,R2@AT, --order R1,R2); ids may not contain @ , or :\n");
  }
  // What the rule allows can be named by every flag.
  json j = json::parse(asymtre::core::transport_simple_json());
  j["team"][2]["id"] = "robot-3.b_x";
  const std::string file = path("ok.json").string();
  write_file(file, j.dump());
  const Result r = run({"solve", file, "--method", "asymtre-d", "--kill", "robot-3.b_x@1", "--order", "robot-3.b_x,r1,r2,r4,r5",
                        "--partition", "robot-3.b_x,r1@2-3"});
  EXPECT_NE(r.code, 2) << r.err;
  EXPECT_EQ(r.err.find("unknown robot"), std::string::npos) << r.err;
}

TEST_F(Cli, ASuiteThatIncludesItselfIsRefusedAsACycle) {
  const std::string suite = path("all.json").string(), inner = path("inner.json").string();
  write_file(suite, R"({"name": "all", "suite": ["inner.json"]})");
  write_file(inner, R"({"name": "inner", "suite": ["all.json"]})");
  const Result r = run({"experiment", suite, "--out", path("out").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, inner + ": suite[0]: a cycle of suites: " + suite + " -> " + inner + " -> " + suite + "\n");
}

}  // namespace

namespace {

// Every scenario of the malformed corpus (tests/core/malformed) is refused by validate with exit
// 2 and its message (naming the file and the JSON path); the world, faults and timeouts sections
// are refused by solve with the same message, so validate accepts only what solve can run.
TEST_F(Cli, ValidateAndSolveRefuseEveryMalformedScenarioAlike) {
  const fs::path dir = fs::path(ASYMTRE_SOURCE_DIR) / "tests" / "core" / "malformed";
  const json expected = json::parse(read_file(dir / "expected.json"));
  ASSERT_GE(expected.size(), 90u);
  int sections = 0;
  for (const auto& [name, message] : expected.items()) {
    const std::string file = (dir / name).string();
    const std::string err = file + ": " + message.get<std::string>() + "\n";
    const Result v = run({"validate", file});
    EXPECT_EQ(v.code, 2) << name;
    EXPECT_EQ(v.err, err) << name;
    if (name.rfind("world_", 0) != 0 && name.rfind("faults_", 0) != 0 && name.rfind("timeouts_", 0) != 0) continue;
    ++sections;
    const Result s = run({"solve", file, "--method", "asymtre-d"});
    EXPECT_EQ(s.code, 2) << name;
    EXPECT_EQ(s.err, err) << name;
    EXPECT_EQ(s.out, "") << name;
  }
  EXPECT_GE(sections, 40);
}

// A scenario's faults section is checked by validate as by solve, both naming the file; a
// schedule past the entry limit is refused before its entries are read.
TEST_F(Cli, ValidateAndSolveRefuseABadFaultsSectionAlike) {
  json s = json::parse(asymtre::core::transport_simple_json());
  s["faults"] = {{"deaths", json::array({{{"robot", "zz"}, {"at", 1}}})}};
  const fs::path bad = path("bad_faults.json");
  write_file(bad, s.dump());
  const std::string message = bad.string() + ": faults.deaths[0].robot: unknown robot 'zz'\n";
  for (const auto& args :
       std::vector<std::vector<std::string>>{{"validate", bad.string()}, {"solve", bad.string(), "--method", "central"}}) {
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << args[0];
    EXPECT_EQ(r.err, message) << args[0];
    EXPECT_EQ(r.out, "");
  }
  json deaths = json::array();
  for (int i = 0; i < 10'001; ++i) deaths.push_back({{"robot", "r1"}, {"at", 1.0 + i}, {"revive_after", 0.5}});
  s["faults"] = {{"deaths", deaths}};
  const fs::path big = path("big_faults.json");
  write_file(big, s.dump());
  const Result r = run({"validate", big.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            big.string() + ": faults: 10001 entries (latency_spikes + partitions + deaths + sensor_failures) exceed the limit of 10000\n");
}

// The Eq. 3 trials stop at their wall-clock budget and the report says how many ran; the flag is
// range-checked.
TEST_F(Cli, ReproduceHonoursItsBudget) {
  Result r = run({"reproduce", "--eq3-copies", "20", "--eq3-trials", "1000", "--eq3-budget-s", "1", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json e = json::parse(r.out)["eq3"];
  EXPECT_TRUE(e["stopped_by_budget"].get<bool>());
  EXPECT_EQ(e["trials_asked"], 1000);
  EXPECT_GE(e["trials"].get<int>(), 1);
  EXPECT_LT(e["trials"].get<int>(), 1000);
  EXPECT_NE(r.err.find("asymtre reproduce: "), std::string::npos) << r.err;  // the progress line
  r = run({"reproduce", "--eq3-budget-s", "0"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("asymtre reproduce: --eq3-budget-s: must be a number in [1.0, 86400.0], got \"0\"", 0), 0u) << r.err;
}

}  // namespace

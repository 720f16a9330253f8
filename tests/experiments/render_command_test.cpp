// `asymtre render` and the execution parts of `solve` / `validate`, through run_cli.
#include "asymtre/experiments/render_command.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/core/scenario_io.hpp"
#include "asymtre/experiments/cli.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kTransport = std::string(ASYMTRE_SOURCE_DIR) + "/experiments/scenarios/transport_simple.json";

struct CliRun {
  int code = -1;
  std::string out, err;
};

CliRun cli(std::vector<std::string> args) {
  args.insert(args.begin(), "asymtre");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  CliRun r;
  r.code = asymtre::experiments::run_cli(static_cast<int>(argv.size()), argv.data(), out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class Render : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::path(::testing::TempDir()) / ("asymtre_render_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // The transport scenario with r2's goal moved into the central block of its map.
  std::string bad_world() const {
    json j = json::parse(slurp(kTransport));
    j["team"][1]["goal"] = {5, 5};
    const std::string p = path("bad.json");
    std::ofstream(p) << j.dump();
    return p;
  }
  fs::path dir_;
};

TEST_F(Render, SolveReportsExecutionWhenTheScenarioHasAWorld) {
  const CliRun r = cli({"solve", kTransport, "--method", "asymtre-d"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_TRUE(j.contains("execution"));
  EXPECT_EQ(j["execution"]["executable"], true);
  EXPECT_GT(j["execution"]["makespan"].get<double>(), 0.0);
  EXPECT_EQ(j["execution"]["robots"].size(), 5u);
  EXPECT_EQ(j["execution"]["map"], "inline");
  // No world: no execution unless asked; asked: the default map.
  const CliRun plain = cli({"solve", "builtin:transport_simple", "--method", "search"});
  ASSERT_EQ(plain.code, 0);
  EXPECT_FALSE(json::parse(plain.out).contains("execution"));
  const CliRun asked = cli({"solve", "builtin:transport_simple", "--method", "search", "--execute"});
  ASSERT_EQ(asked.code, 0);
  EXPECT_EQ(json::parse(asked.out)["execution"]["map"], "default");
  EXPECT_EQ(json::parse(asked.out)["execution"]["executable"], true);
}

TEST_F(Render, SvgIsWrittenAndIdenticalForAFixedSeed) {
  const CliRun s = cli({"solve", kTransport, "--method", "exact", "--seed", "3"});
  ASSERT_EQ(s.code, 0);
  const std::string solution = path("solution.json");
  std::ofstream(solution) << s.out;
  ASSERT_EQ(cli({"render", kTransport, solution, "--out", path("a.svg")}).code, 0);
  ASSERT_EQ(cli({"render", kTransport, solution, "--out", path("b.svg"), "--seed", "3"}).code, 0);
  const std::string a = slurp(path("a.svg"));
  EXPECT_EQ(a.rfind("<svg ", 0), 0u);
  EXPECT_NE(a.find("r5 -&gt; r2"), std::string::npos);  // who guides whom, labelled
  EXPECT_NE(a.find("(seed 3)"), std::string::npos);     // the solve result's seed
  EXPECT_NE(a.find("executable, makespan"), std::string::npos);
  EXPECT_EQ(a, slurp(path("b.svg")));
}

TEST_F(Render, PngThroughGnuplot) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot not installed";
  const CliRun s = cli({"solve", kTransport, "--method", "central"});
  ASSERT_EQ(s.code, 0);
  const std::string solution = path("solution.json");
  std::ofstream(solution) << s.out;
  const CliRun r = cli({"render", kTransport, solution, "--out", path("t.png")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(path("t.png")).substr(1, 3), "PNG");
  EXPECT_FALSE(fs::exists(path("t.png.gp")));  // the script is removed
}

TEST_F(Render, ABrokenConvoyIsDrawnAndSaid) {
  json j = json::parse(slurp(kTransport));
  j["world"]["camera_ranges"] = {{"r5", 0.5}};
  const std::string scenario = path("short.json");
  std::ofstream(scenario) << j.dump();
  const CliRun s = cli({"solve", scenario, "--method", "exact"});
  ASSERT_EQ(s.code, 0);
  EXPECT_EQ(json::parse(s.out)["execution"]["executable"], false);
  EXPECT_TRUE(json::parse(s.out)["execution"]["makespan"].is_null());
  const std::string solution = path("solution.json");
  std::ofstream(solution) << s.out;
  const CliRun r = cli({"render", scenario, solution, "--out", path("x.svg")});
  ASSERT_EQ(r.code, 0);
  EXPECT_NE(r.err.find("not executable: r2 loses sight of its guide r5"), std::string::npos) << r.err;
  EXPECT_NE(slurp(path("x.svg")).find("camera constraint broken"), std::string::npos);
}

TEST_F(Render, BadInputExitsTwoNamingWhatAndWhere) {
  const std::string bad = bad_world();
  const std::string where = bad + ": team[1].goal: point (5, 5) is inside the obstacle world.map.obstacles[0]\n";
  const CliRun v = cli({"validate", bad});
  EXPECT_EQ(v.code, 2);
  EXPECT_EQ(v.err, where);
  const CliRun s = cli({"solve", bad, "--method", "search"});
  EXPECT_EQ(s.code, 2);
  EXPECT_EQ(s.err, where);
  EXPECT_TRUE(s.out.empty());
  const CliRun ok = cli({"solve", kTransport, "--method", "search"});
  const std::string solution = path("solution.json");
  std::ofstream(solution) << ok.out;
  const CliRun r = cli({"render", bad, solution, "--out", path("x.svg")});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, where);
  const CliRun ext = cli({"render", kTransport, solution, "--out", path("x.txt")});
  EXPECT_EQ(ext.code, 2);
  EXPECT_EQ(ext.err, "--out: expected a file name ending in .svg or .png, got \"" + path("x.txt") + "\"\n");
  const CliRun width = cli({"render", kTransport, solution, "--out", path("x.svg"), "--width", "10"});
  EXPECT_EQ(width.code, 2);
  EXPECT_NE(width.err.find("--width"), std::string::npos) << width.err;
  const CliRun missing = cli({"render", kTransport, solution});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("--out"), std::string::npos) << missing.err;
  const CliRun nosol = cli({"render", kTransport, path("none.json"), "--out", path("x.svg")});
  EXPECT_EQ(nosol.code, 2);
  EXPECT_EQ(nosol.err, path("none.json") + ": cannot open\n");
  const CliRun unwritable = cli({"render", kTransport, solution, "--out", path("no/such/dir/x.svg")});
  EXPECT_EQ(unwritable.code, 2);
  EXPECT_EQ(unwritable.err, "--out: " + path("no/such/dir/x.svg") + ": cannot create a temporary file in " + path("no/such/dir") +
                                ": No such file or directory\n");
  EXPECT_FALSE(fs::exists(path("x.svg")));
}

}  // namespace

namespace {

// The transport scenario solved by `exact`, and a trace of a run in which r5 dies at 6 s.
struct MomentCase {
  std::string solution, trace;
};

class RenderAt : public Render {
 protected:
  MomentCase prepare(bool with_trace = true) {
    MomentCase c{path("solution.json"), path("trace.jsonl")};
    const CliRun s = cli({"solve", kTransport, "--method", "exact"});
    EXPECT_EQ(s.code, 0) << s.err;
    std::ofstream(c.solution) << s.out;
    if (!with_trace) {
      std::ofstream(c.trace) << "{\"event\":\"die\",\"from\":4,\"t\":6000000}\n";
      return c;
    }
    const CliRun k = cli({"solve", kTransport, "--method", "asymtre-d", "--kill", "r5@6", "--trace", c.trace});
    EXPECT_NE(k.code, 2) << k.err;
    return c;
  }
};

TEST_F(RenderAt, TheTeamAtAMomentWithTheDeadFromTheTrace) {
  const MomentCase c = prepare();
  const asymtre::core::Scenario sc = asymtre::core::load_scenario(kTransport);
  EXPECT_FALSE(asymtre::experiments::read_moment(c.trace, sc, 5.9).dead_since[4].has_value());
  const auto m = asymtre::experiments::read_moment(c.trace, sc, 6.0);
  ASSERT_TRUE(m.dead_since[4].has_value());
  EXPECT_DOUBLE_EQ(*m.dead_since[4], 6.0);
  EXPECT_EQ(m.deaths[4], 1);
  for (std::size_t r = 0; r < 4; ++r) EXPECT_FALSE(m.dead_since[r].has_value()) << r;

  ASSERT_EQ(cli({"render", kTransport, c.solution, "--at", "12", "--trace", c.trace, "--out", path("m.svg")}).code, 0);
  const std::string svg = slurp(path("m.svg"));
  // r1 leads r4 from 8 s; r5 met r2 at 5.7 s and died before r2 set off (7.7 s), and never got to r3.
  EXPECT_NE(svg.find("t = 12.0 s: r1 leads r4; dead: r5"), std::string::npos);
  EXPECT_NE(svg.find("r5: dead since 6.0 s"), std::string::npos);
  EXPECT_NE(svg.find("r2: stopped at 6.0 s: its guide r5 died during the convoy"), std::string::npos);
  EXPECT_NE(svg.find("r3: waits: its guide r5 died at 6.0 s, before they met"), std::string::npos);
  EXPECT_NE(svg.find("r4: led by r1 (r4's camera; convoy 8.0-"), std::string::npos);
  EXPECT_NE(svg.find("r5 (dead)"), std::string::npos);
  // Without the trace nobody is dead: r5 leads r2 at 12 s.
  ASSERT_EQ(cli({"render", kTransport, c.solution, "--at", "12", "--out", path("n.svg")}).code, 0);
  EXPECT_NE(slurp(path("n.svg")).find("t = 12.0 s: r1 leads r4; r5 leads r2 (plan: makespan"), std::string::npos);
  // At the end everybody is at its goal.
  ASSERT_EQ(cli({"render", kTransport, c.solution, "--at", "1000", "--out", path("e.svg")}).code, 0);
  const std::string end = slurp(path("e.svg"));
  EXPECT_NE(end.find("t = 1000.0 s: no convoy under way"), std::string::npos);
  for (const char* r : {"r1", "r2", "r3", "r4", "r5"}) EXPECT_NE(end.find(std::string(r) + ": at its goal ("), std::string::npos) << r;
  // The same inputs, the same bytes.
  ASSERT_EQ(cli({"render", kTransport, c.solution, "--at", "12", "--trace", c.trace, "--out", path("m2.svg")}).code, 0);
  EXPECT_EQ(slurp(path("m2.svg")), svg);
}

TEST_F(RenderAt, BadMomentsAndTracesExitTwoNamingWhat) {
  const MomentCase c = prepare(false);
  for (const char* at : {"nan", "-1", "inf", "2e6"}) {
    const CliRun r = cli({"render", kTransport, c.solution, "--at", at, "--out", path("x.svg")});
    EXPECT_EQ(r.code, 2) << at;
    EXPECT_EQ(r.err.rfind("--at: must be a finite number of seconds in [0, 1e6], got ", 0), 0u) << r.err;
  }
  const CliRun notrace = cli({"render", kTransport, c.solution, "--trace", c.trace, "--out", path("x.svg")});
  EXPECT_EQ(notrace.code, 2);
  EXPECT_EQ(notrace.err, "--trace: needs --at SECONDS (the moment of the run to draw)\n");
  // A trace of a larger team: robot 7 is not in the transport team.
  const std::string other = path("other.jsonl");
  std::ofstream(other) << "{\"event\":\"send\",\"from\":1,\"size\":3,\"t\":5,\"to\":-1}\n\n{\"event\":\"die\",\"from\":7,\"t\":100}\n";
  const CliRun o = cli({"render", kTransport, c.solution, "--at", "1", "--trace", other, "--out", path("x.svg")});
  EXPECT_EQ(o.code, 2);
  EXPECT_EQ(o.err, other + ": line 3: from: robot 7 is not in the scenario's team of 5 (the trace is of another scenario)\n");
  const std::string text = path("text.jsonl");
  std::ofstream(text) << "{\"event\":\"send\",\"from\":1,\"size\":3,\"t\":5,\"to\":-1}\nhello\n";
  const CliRun t = cli({"render", kTransport, c.solution, "--at", "1", "--trace", text, "--out", path("x.svg")});
  EXPECT_EQ(t.code, 2);
  EXPECT_EQ(t.err, text + ": line 2: not JSON (expected one `solve --trace` event per line)\n");
  const std::string neg = path("neg.jsonl");
  std::ofstream(neg) << "{\"event\":\"die\",\"from\":1,\"t\":-5}\n";
  const CliRun n = cli({"render", kTransport, c.solution, "--at", "1", "--trace", neg, "--out", path("x.svg")});
  EXPECT_EQ(n.err, neg + ": line 1: t: expected an integer >= 0 (microseconds of the run)\n");
  const std::string kind = path("kind.jsonl");
  std::ofstream(kind) << "{\"event\":\"explode\",\"from\":1,\"t\":5}\n";
  EXPECT_EQ(cli({"render", kTransport, c.solution, "--at", "1", "--trace", kind, "--out", path("x.svg")}).err,
            kind + ": line 1: event: unknown \"explode\" (expected send, deliver, drop, die or revive)\n");
  const std::string empty = path("empty.jsonl");
  std::ofstream(empty) << "\n";
  EXPECT_EQ(cli({"render", kTransport, c.solution, "--at", "1", "--trace", empty, "--out", path("x.svg")}).err,
            empty + ": no trace events (expected the JSONL of `solve --trace`)\n");
  const CliRun missing = cli({"render", kTransport, c.solution, "--at", "1", "--trace", path("none.jsonl"), "--out", path("x.svg")});
  EXPECT_EQ(missing.code, 2);
  EXPECT_EQ(missing.err, path("none.jsonl") + ": cannot open\n");
  EXPECT_FALSE(fs::exists(path("x.svg")));
}

}  // namespace

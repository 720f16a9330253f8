// Inputs a hostile user could give ("no crash on any input"): deep JSON nesting, NUL
// bytes, oversized and non-regular files, look-alike robot ids, and teams large and deep enough
// to break recursion or quadratic lookups. Everything is generated here, nothing is checked in.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "asymtre/core/builder.hpp"
#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/core/validator.hpp"
#include "tests/core/large_scenarios.hpp"

namespace asymtre::core {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string nested(std::size_t depth, const std::string& inner = "") { return std::string(depth, '[') + inner + std::string(depth, ']'); }

// --- JSON nesting ---------------------------------------------------------------------------

TEST(HostileInput, NestingIsLimitedTo256Levels) {
  EXPECT_NO_THROW(parse_json_text(nested(kMaxJsonDepth)));
  EXPECT_EQ(error_of([] { parse_json_text(nested(kMaxJsonDepth + 1)); }), "nesting deeper than 256 levels");
  // 150 000 levels crashed the copy in the CLI; now the parser stops at level 257.
  EXPECT_EQ(error_of([] { parse_json_text(nested(150000)); }), "nesting deeper than 256 levels");
  EXPECT_EQ(error_of([] { parse_json_text("{\"a\": " + nested(300) + "}"); }), "nesting deeper than 256 levels");
  std::string objects;
  for (int i = 0; i < 300; ++i) objects += "{\"k\": ";
  objects += "1" + std::string(300, '}');
  EXPECT_EQ(error_of([&] { parse_json_text(objects); }), "nesting deeper than 256 levels");
  // Unterminated deep input is still a nesting error, not a syntax error at the end.
  EXPECT_EQ(error_of([] { parse_json_text(std::string(100000, '[')); }), "nesting deeper than 256 levels");
}

TEST(HostileInput, DeepNestingInScenarioAndSolutionFiles) {
  json j = json::parse(transport_simple_json());
  const std::string text = j.dump();
  const std::string deep_scenario = text.substr(0, text.size() - 1) + ", \"x\": " + nested(100000) + "}";
  EXPECT_EQ(error_of([&] { parse_scenario(deep_scenario); }), "nesting deeper than 256 levels");
  const Scenario s = parse_scenario(text);
  EXPECT_EQ(error_of([&] { parse_solution(s, "{\"robots\": " + nested(100000) + "}"); }), "nesting deeper than 256 levels");
}

// --- NUL bytes ------------------------------------------------------------------------------

TEST(HostileInput, NulBytesAreRejectedWithTheirOffset) {
  using namespace std::string_literals;
  EXPECT_EQ(error_of([] { parse_json_text("{}\0"s); }), "line 1, column 3: NUL byte at byte offset 2 (JSON text cannot contain one)");
  EXPECT_EQ(error_of([] { parse_json_text("{\"a\": 1}\n\0garbage"s); }),
            "line 2, column 1: NUL byte at byte offset 9 (JSON text cannot contain one)");
  EXPECT_EQ(error_of([] { parse_json_text("[1, \0"s); }), "line 1, column 5: NUL byte at byte offset 4 (JSON text cannot contain one)");
  EXPECT_EQ(error_of([] { parse_json_text("[\"a\0\"]"s); }), "line 1, column 4: NUL byte at byte offset 3 (JSON text cannot contain one)");
  // A syntax error before the NUL is reported as such.
  EXPECT_EQ(error_of([] { parse_json_text("[1,,\0"s).dump(); }).rfind("line 1, column 4: syntax error", 0), 0u);
  const Scenario s = parse_scenario(transport_simple_json());
  const std::string sol = R"({"robots": {"r1": null, "r2": null, "r3": null, "r4": null, "r5": null}})";
  EXPECT_NO_THROW(parse_solution(s, sol));
  EXPECT_NE(error_of([&] { parse_solution(s, sol + "\0"s); }).find("NUL byte at byte offset " + std::to_string(sol.size())),
            std::string::npos);
}

// --- files ----------------------------------------------------------------------------------

class HostileFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("asymtre_hostile_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
                                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(HostileFiles, DirectoryEmptyNameAndMissingFile) {
  EXPECT_EQ(error_of([&] { read_text_file(dir_.string()); }), dir_.string() + ": is a directory");
  EXPECT_EQ(error_of([&] { load_scenario(dir_.string()); }), dir_.string() + ": is a directory");
  EXPECT_EQ(error_of([] { read_text_file(""); }), "empty file name");
  const std::string missing = (dir_ / "missing.json").string();
  EXPECT_EQ(error_of([&] { read_text_file(missing); }), missing + ": cannot open");
}

TEST_F(HostileFiles, SizeLimit) {
  EXPECT_EQ(kMaxInputBytes, std::size_t{64} << 20);
  const std::string file = (dir_ / "big.json").string();
  std::ofstream(file, std::ios::binary) << std::string(100, ' ') << "[]";
  EXPECT_EQ(read_text_file(file, 102).size(), 102u);
  EXPECT_EQ(error_of([&] { read_text_file(file, 101); }), file + ": larger than 101 bytes (the input size limit)");
  std::istringstream in(std::string(3u << 20, 'x'));
  EXPECT_EQ(error_of([&] { read_text_stream(in, "<stdin>", std::size_t{2} << 20); }), "<stdin>: larger than 2 MiB (the input size limit)");
  std::istringstream small("[1]");
  EXPECT_EQ(read_text_stream(small, "<stdin>"), "[1]");
  // A device that never ends is read only up to the limit.
  if (fs::exists("/dev/zero")) {
    EXPECT_EQ(error_of([] { read_text_file("/dev/zero", std::size_t{1} << 20); }), "/dev/zero: larger than 1 MiB (the input size limit)");
  }
}

// --- robot ids ------------------------------------------------------------------------------

std::string scenario_with_id(const std::string& id) {
  json j = json::parse(transport_simple_json());
  j["team"][1]["id"] = id;
  return j.dump();
}

TEST(HostileInput, LookAlikeRobotIdsAreRejectedAtLoad) {
  EXPECT_EQ(error_of([] { parse_scenario(scenario_with_id("r2 ")); }), "team[1].id: robot id \"r2 \" ends with whitespace (U+0020)");
  EXPECT_EQ(error_of([] { parse_scenario(scenario_with_id(" r2")); }), "team[1].id: robot id \" r2\" begins with whitespace (U+0020)");
  EXPECT_EQ(error_of([] { parse_scenario(scenario_with_id("r2\u00a0")); }),
            "team[1].id: robot id \"r2\\u00a0\" ends with whitespace (U+00A0)");
  EXPECT_EQ(error_of([] { parse_scenario(scenario_with_id("r1\u200b")); }),
            "team[1].id: robot id \"r1\\u200b\" contains U+200B, an invisible format character");
  EXPECT_EQ(error_of([] { parse_scenario(scenario_with_id("\ufeffr2")); }),
            "team[1].id: robot id \"\\ufeffr2\" contains U+FEFF, an invisible format character");
  EXPECT_EQ(error_of([] { parse_scenario(scenario_with_id("r\t2")); }),
            "team[1].id: robot id \"r\\u00092\" contains U+0009, a control character");
  EXPECT_EQ(error_of([] { parse_scenario(scenario_with_id("r\u00852")); }),
            "team[1].id: robot id \"r\\u00852\" contains U+0085, a control character");
  EXPECT_EQ(error_of([] { parse_scenario(scenario_with_id("r2\u2028")); }),
            "team[1].id: robot id \"r2\\u2028\" contains U+2028, a control character");
  EXPECT_EQ(error_of([] { parse_scenario(scenario_with_id("r\U000E0041")); }),
            "team[1].id: robot id \"r\\udb40\\udc41\" contains U+E0041, an invisible format character");
  // Visible characters, inner spaces and other scripts are ids like any other.
  // Ids are compared as written: a decomposed accent and a letter-case twin are rejected.
  EXPECT_EQ(error_of([] { parse_scenario(scenario_with_id("re\u0301")); }),
            "team[1].id: robot id \"re\\u0301\" contains U+0301, a combining mark (write the precomposed character)");
  EXPECT_EQ(error_of([] { parse_scenario(scenario_with_id("R1")); }),
            "team[1].id: robot id \"R1\" differs from team[0].id \"r1\" only in letter case (look-alike ids are rejected)");
  for (const char* ok : {"robot 2", "R2", "r\u00e9", "\u30ed\u30dc\u30c3\u30c8"})
    EXPECT_EQ(parse_scenario(scenario_with_id(ok)).team[1].id, ok);
  // The separators of the fault and order flags: every id that loads can be named there.
  for (const char* bad : {"c@1", "d:e", "a,b", "@", "r1,"})
    EXPECT_NE(robot_id_problem(bad).find("a separator of the fault and order flags"), std::string::npos) << bad;
  for (const char* ok : {"r-1", "r.1", "r_1", "r~1", "r+1", "r=1"}) EXPECT_EQ(robot_id_problem(ok), "") << ok;
  EXPECT_EQ(robot_id_problem(""), "robot id must not be empty");
  EXPECT_EQ(robot_id_problem("r\xff"), "robot id \"r\\xFF\" is not valid UTF-8");
  EXPECT_EQ(robot_id_problem("r\xc0\xb1"), "robot id \"r\\xC0\\xB1\" is not valid UTF-8");  // overlong
  // A long id is cut in the message.
  const std::string why = robot_id_problem(std::string(10000, 'a') + " ");
  EXPECT_LT(why.size(), 200u);
  EXPECT_NE(why.find("\u2026"), std::string::npos);
}

// --- large and deep teams -------------------------------------------------------------------

using testing::Chain;
using testing::relay_chain;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The recursive cycle check overflowed the stack on a 100 000-robot chain, and find_robot's
// linear search made reading it quadratic (47 s). 20 000 robots keep this fast under
// sanitizers; experiments/asymtre check of 100 000 robots is measured in a release build.
TEST(HostileInput, LongRelayChainReadsAndChecksQuickly) {
  constexpr int kRobots = 20000;
  const Chain c = relay_chain(kRobots);
  const Problem problem(c.scenario);
  const std::string text = testing::relay_chain_solution_text(kRobots);
  const auto t0 = std::chrono::steady_clock::now();
  const TeamSolution read = parse_solution(c.scenario, text);
  ASSERT_EQ(read, c.solution);
  const Evaluation ev = evaluate(problem, read);
  const double elapsed = seconds_since(t0);
  ASSERT_TRUE(ev.valid) << ev.violations.front().message;
  EXPECT_TRUE(ev.success);
  ASSERT_EQ(ev.coalition_size.size(), 1u);
  EXPECT_EQ(ev.coalition_size[0], kRobots);
  EXPECT_LT(elapsed, 10.0);  // quadratic reading took minutes at this size
}

TEST(HostileInput, LongCycleIsReportedOnceAndCut) {
  constexpr int kRobots = 20000;
  const Chain c = relay_chain(kRobots, /*closed=*/true);  // r20000 helps r1: one cycle of every robot
  const Evaluation ev = evaluate(Problem(c.scenario), c.solution);
  ASSERT_FALSE(ev.valid);
  int cycles = 0;
  for (const Violation& v : ev.violations) {
    if (v.kind != violation::kCycle) continue;
    ++cycles;
    EXPECT_EQ(v.robot, 0);
    EXPECT_EQ(v.message,
              "r1: depends on itself: r1 -> r2 -> r3 -> r4 -> r5 -> r6 -> r7 -> r8 -> \u2026 (19984 more) \u2026 -> "
              "r19993 -> r19994 -> r19995 -> r19996 -> r19997 -> r19998 -> r19999 -> r20000 -> r1");
  }
  EXPECT_EQ(cycles, 1);
}

TEST(HostileInput, ShortCycleIsListedWhole) {
  const Chain c = relay_chain(3, /*closed=*/true);
  const Evaluation ev = evaluate(Problem(c.scenario), c.solution);
  ASSERT_FALSE(ev.valid);
  bool found = false;
  for (const Violation& v : ev.violations)
    if (v.kind == violation::kCycle) {
      found = true;
      EXPECT_EQ(v.message, "r1: depends on itself: r1 -> r2 -> r3 -> r1");
    }
  EXPECT_TRUE(found);
}

TEST(HostileInput, FindRobotIsAHashLookupThatFollowsTheTeam) {
  constexpr int kRobots = 20000;
  Scenario s = relay_chain(kRobots).scenario;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < kRobots; ++i) ASSERT_EQ(s.find_robot("r" + std::to_string(i + 1)), i);
  EXPECT_LT(seconds_since(t0), 5.0);  // linear search: 2e8 string comparisons
  EXPECT_EQ(s.find_robot("r0"), -1);
  EXPECT_EQ(s.find_robot(""), -1);
  // Copies compare equal and answer alike; the cache is not part of the value.
  const Scenario copy = s;
  EXPECT_EQ(copy, s);
  EXPECT_EQ(copy.find_robot("r77"), 76);
  // A team changed after a lookup is still answered exactly.
  s.team[76].id = "renamed";
  EXPECT_EQ(s.find_robot("r77"), -1);
  EXPECT_EQ(s.find_robot("renamed"), 76);
  std::swap(s.team[0].id, s.team[1].id);
  EXPECT_EQ(s.find_robot("r1"), 1);
  EXPECT_EQ(s.find_robot("r2"), 0);
  s.team.push_back(Robot{"late", 0, {}, {}, {}});
  EXPECT_EQ(s.find_robot("late"), kRobots);
  EXPECT_NE(copy, s);
  Scenario assigned;
  assigned = s;
  EXPECT_EQ(assigned.find_robot("late"), kRobots);
}

// --- validator messages ---------------------------------------------------------------------

TEST(HostileInput, UnknownProviderIsNamed) {
  const Scenario s = parse_scenario(transport_simple_json());
  const Problem problem(s);
  const std::string sol = R"({"robots": {
      "r1": {"activate": ["PS1", "PS2", "MS1"], "receive": []},
      "r2": {"activate": ["PS2", "MS1"], "receive": [{"info": "F1", "sent": "F2", "via": "CS1", "from": "r9"}]},
      "r3": {"activate": ["PS2", "MS1"], "receive": [{"info": "F1", "sent": "F2", "via": "CS1", "from": null}]},
      "r4": null, "r5": {"activate": ["PS1", "PS2", "MS1"], "receive": []}}})";
  const Evaluation ev = evaluate(problem, parse_solution(s, sol));
  std::vector<std::string> messages;
  for (const Violation& v : ev.violations)
    if (v.kind == violation::kUnknownProvider) messages.push_back(v.message);
  ASSERT_EQ(messages.size(), 2u);
  EXPECT_EQ(messages[0], "r2: receives F1 from an unknown robot \"r9\"");
  EXPECT_EQ(messages[1], "r3: receives F1 from no robot (no provider given)");
}

// One robot type whose schemas can form a cycle (PS_a needs Y from PS_b, PS_b needs X from
// PS_a) or simply lack an input.
Scenario loop_scenario() {
  ScenarioBuilder b("loop");
  b.info("X")
      .info("Y")
      .info("Z")
      .info("M")
      .ps("PS_a", {}, {{"Y"}}, {"X"}, 1, 0.9)
      .ps("PS_b", {}, {{"X"}, {"Z"}}, {"Y"}, 1, 0.9)
      .ps("PS_z", {}, {{}}, {"Z"}, 1, 0.9)
      .ms("MS", {}, {{"X", "Y"}}, {"M"}, 0, 0.9)
      .type("T", {}, {"PS_a", "PS_b", "PS_z", "MS"})
      .task({"MS"});
  return b.robot("r1", "T").build();
}

std::vector<std::string> missing_input_messages(const Problem& problem, std::vector<std::string> activate) {
  const Scenario& s = problem.scenario();
  Assignment a;
  for (const auto& n : activate) a.activate.push_back(s.find_schema(n));
  std::sort(a.activate.begin(), a.activate.end());
  TeamSolution t = TeamSolution::all_failed(1);
  t.robots[0] = a;
  std::vector<std::string> out;
  for (const Violation& v : evaluate(problem, t).violations)
    if (v.kind == violation::kMissingInput) out.push_back(v.message);
  return out;
}

TEST(HostileInput, MissingInputIsNotCalledACycle) {
  const Problem problem(loop_scenario());
  // PS_a and PS_b feed each other: a cycle; MS waits on both.
  EXPECT_EQ(missing_input_messages(problem, {"PS_a", "PS_b", "MS"}),
            (std::vector<std::string>{"r1: PS_a has no input alternative satisfied without a cycle",
                                      "r1: PS_b has no input alternative satisfied without a cycle",
                                      "r1: MS has no input alternative satisfied without a cycle"}));
  // Nothing produces Y: missing, not a cycle; PS_a (needs Y) and MS are missing it too.
  EXPECT_EQ(missing_input_messages(problem, {"PS_a", "MS"}),
            (std::vector<std::string>{
                "r1: PS_a is missing input Y: not received and not produced by an activated schema whose inputs are met",
                "r1: MS is missing inputs X, Y: not received and not produced by an activated schema whose inputs are met"}));
  EXPECT_EQ(missing_input_messages(problem, {"PS_b", "MS"}),
            (std::vector<std::string>{
                "r1: PS_b is missing inputs {X} or {Z} (one of its alternatives): not received and not produced by an "
                "activated schema whose inputs are met",
                "r1: MS is missing inputs X, Y: not received and not produced by an activated schema whose inputs are met"}));
  // With Z, the fixpoint satisfies everything.
  EXPECT_TRUE(missing_input_messages(problem, {"PS_a", "PS_b", "PS_z", "MS"}).empty());
}

TEST(HostileInput, LongUnknownKeysAreCutInTheMessage) {
  nlohmann::json j = to_json(parse_scenario(transport_simple_json()));
  j[std::string(100'000, 'k')] = 1;
  const std::string why = error_of([&] { parse_scenario(j.dump()); });
  EXPECT_LT(why.size(), 120u) << why.substr(0, 200);
  EXPECT_NE(why.find("\u2026: unknown key"), std::string::npos) << why.substr(0, 200);
}

}  // namespace
}  // namespace asymtre::core

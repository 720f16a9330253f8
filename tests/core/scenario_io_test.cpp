#include "asymtre/core/scenario_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "asymtre/core/builtin_scenarios.hpp"
#include "tests/core/scenario_equal.hpp"

namespace asymtre::core {
namespace {

using json = nlohmann::json;

const std::string kTransportPath = std::string(ASYMTRE_SOURCE_DIR) + "/experiments/scenarios/transport_simple.json";

// The message of the InputError `f` throws ("" when it throws nothing).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::vector<std::string> names_of_info(const Scenario& s, const std::vector<InfoId>& ids) {
  std::vector<std::string> out;
  for (InfoId i : ids) out.push_back(s.information[static_cast<std::size_t>(i)].name);
  return out;
}

json transport() { return json::parse(transport_simple_json()); }

// ---------------------------------------------------------------------------------------------
// The transport scenario

TEST(ScenarioIo, TransportLoadsWithExpectedIdsAndContents) {
  const Scenario s = load_scenario(kTransportPath);
  EXPECT_EQ(s.name, "transport-simple");
  ASSERT_EQ(s.information.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(s.information[static_cast<std::size_t>(i)].name, "F" + std::to_string(i + 1));
  EXPECT_FALSE(s.information[0].relational);
  EXPECT_TRUE(s.information[1].relational);
  EXPECT_TRUE(s.information[2].relational);
  EXPECT_FALSE(s.information[3].relational);
  EXPECT_EQ(s.information[0].description, "own global position");
  EXPECT_EQ(s.sensors, (std::vector<std::string>{"camera", "comm", "laser"}));

  // Schema ids in key order: CS1 MS1 PS1 PS2 PS3 PS4 PS5.
  const std::vector<std::string> order = {"CS1", "MS1", "PS1", "PS2", "PS3", "PS4", "PS5"};
  ASSERT_EQ(s.schemas.size(), order.size());
  for (std::size_t i = 0; i < order.size(); ++i) EXPECT_EQ(s.schemas[i].name, order[i]);

  const Schema& ps1 = s.schemas[static_cast<std::size_t>(s.find_schema("PS1"))];
  EXPECT_EQ(ps1.kind, SchemaKind::kPS);
  EXPECT_EQ(ps1.sensors, (std::vector<SensorId>{s.find_sensor("laser")}));
  EXPECT_EQ(ps1.inputs, (std::vector<std::vector<InfoId>>{{}}));
  EXPECT_EQ(names_of_info(s, ps1.outputs), (std::vector<std::string>{"F1"}));
  EXPECT_EQ(ps1.cost, (Quantity{3.0, "high"}));
  EXPECT_EQ(ps1.probability, (Quantity{0.9, "high"}));

  const Schema& ps2 = s.schemas[static_cast<std::size_t>(s.find_schema("PS2"))];
  EXPECT_TRUE(ps2.sensors.empty());
  EXPECT_EQ(names_of_info(s, ps2.outputs), (std::vector<std::string>{"F4"}));
  EXPECT_EQ(ps2.cost, (Quantity{0.0, "none"}));
  EXPECT_EQ(ps2.probability, (Quantity{1.0, "none"}));

  const Schema& ps4 = s.schemas[static_cast<std::size_t>(s.find_schema("PS4"))];
  ASSERT_EQ(ps4.inputs.size(), 1u);
  EXPECT_EQ(names_of_info(s, ps4.inputs[0]), (std::vector<std::string>{"F2", "F3"}));
  EXPECT_EQ(names_of_info(s, ps4.outputs), (std::vector<std::string>{"F1"}));  // DESIGN: F1, not F4
  EXPECT_EQ(ps4.cost.value, 2.0);
  EXPECT_EQ(ps4.probability.value, 0.7);

  const Schema& ps5 = s.schemas[static_cast<std::size_t>(s.find_schema("PS5"))];
  EXPECT_EQ(names_of_info(s, ps5.inputs[0]), (std::vector<std::string>{"F1", "F3"}));
  EXPECT_EQ(names_of_info(s, ps5.outputs), (std::vector<std::string>{"F2"}));

  const Schema& cs1 = s.schemas[static_cast<std::size_t>(s.find_schema("CS1"))];
  EXPECT_EQ(cs1.kind, SchemaKind::kCS);
  EXPECT_TRUE(cs1.inputs.empty());
  EXPECT_TRUE(cs1.outputs.empty());
  const InfoId f1 = s.find_information("F1"), f2 = s.find_information("F2");
  EXPECT_EQ(cs1.transfers, (std::vector<std::pair<InfoId, InfoId>>{{f1, f2}, {f2, f1}}));
  EXPECT_EQ(cs1.sensors, (std::vector<SensorId>{s.find_sensor("comm")}));
  EXPECT_EQ(cs1.cost.value, 1.0);
  EXPECT_EQ(cs1.probability.value, 0.9);

  const Schema& ms1 = s.schemas[static_cast<std::size_t>(s.find_schema("MS1"))];
  EXPECT_EQ(ms1.kind, SchemaKind::kMS);
  EXPECT_EQ(names_of_info(s, ms1.inputs[0]), (std::vector<std::string>{"F1", "F4"}));
  EXPECT_EQ(names_of_info(s, ms1.outputs), (std::vector<std::string>{"F5"}));

  ASSERT_EQ(s.robot_types.size(), 4u);
  const RobotType& t4 = s.robot_types[static_cast<std::size_t>(s.find_type("IV"))];
  EXPECT_EQ(t4.sensors, (std::vector<SensorId>{0, 1, 2}));
  EXPECT_EQ(t4.schemas.size(), 7u);
  const RobotType& t2 = s.robot_types[static_cast<std::size_t>(s.find_type("II"))];
  EXPECT_EQ(t2.sensors, (std::vector<SensorId>{s.find_sensor("comm")}));
  EXPECT_EQ(t2.schemas, (std::vector<SchemaId>{s.find_schema("CS1"), s.find_schema("MS1"), s.find_schema("PS2")}));

  ASSERT_EQ(s.team.size(), 5u);
  const std::vector<std::string> types = {"I", "II", "II", "III", "IV"};
  for (std::size_t r = 0; r < 5; ++r) {
    EXPECT_EQ(s.team[r].id, "r" + std::to_string(r + 1));
    EXPECT_EQ(s.robot_types[static_cast<std::size_t>(s.team[r].type)].name, types[r]);
    EXPECT_TRUE(s.team[r].start && s.team[r].goal);
    EXPECT_TRUE(s.team[r].overrides.empty());
  }
  EXPECT_EQ(s.task, (std::vector<SchemaId>{s.find_schema("MS1")}));
  EXPECT_EQ(s.parameters.w, 0.5);
  EXPECT_EQ(s.parameters.max_to_help, 2);
  EXPECT_FALSE(s.parameters.max_coalition_size.has_value());
  EXPECT_EQ(s.parameters.coalition_penalty, 0.05);
  EXPECT_EQ(s.parameters.timeouts, Timeouts{});
  EXPECT_EQ(s.levels, Levels::defaults());
}

TEST(ScenarioIo, EmbeddedTransportEqualsFile) {
  // The file adds a "world" (map and motion options of the execution check, compare/world.hpp);
  // the builtin is the paper's model only, so teams generated from it carry no map.
  Scenario file = load_scenario(kTransportPath);
  ASSERT_TRUE(file.world);
  file.world.reset();
  EXPECT_TRUE(test_support::same_scenario(parse_scenario(transport_simple_json()), file));
  nlohmann::json text = parse_json_text(read_text_file(kTransportPath));
  text.erase("world");
  EXPECT_EQ(text, parse_json_text(transport_simple_json()));
}

// ---------------------------------------------------------------------------------------------
// Round trips

TEST(ScenarioIo, RoundTripTransport) {
  const Scenario s = parse_scenario(transport_simple_json());
  const json j = to_json(s);
  EXPECT_TRUE(test_support::same_scenario(scenario_from_json(j), s));
  EXPECT_TRUE(test_support::same_scenario(parse_scenario(j.dump(2)), s));
  EXPECT_EQ(to_json(scenario_from_json(j)), j);
  // Level names survive the trip.
  EXPECT_EQ(j["schemas"]["PS1"]["cost"], "high");
}

TEST(ScenarioIo, RoundTripWithOverridesNumbersAndCustomLevels) {
  json j = transport();
  j["levels"] = {{"cost", {{"cheap", 0.25}, {"dear", 7.5}}}, {"probability", {{"sure", 1.0}, {"maybe", 0.33}}}};
  for (auto& [name, sc] : j["schemas"].items()) {
    sc["cost"] = "cheap";
    sc["probability"] = 0.8;
  }
  j["schemas"]["PS1"]["cost"] = 2.125;
  j["schemas"]["PS3"]["probability"] = "maybe";
  j["team"][4]["overrides"] = {{"PS1", {{"cost", "dear"}}}, {"PS3", {{"probability", 0.123456789}}}};
  j["team"][1].erase("start");
  j["parameters"]["max_coalition_size"] = 3;
  j["parameters"]["timeouts"] = {{"reply", 0.5}};
  j["information"]["F9"] = {{"description", "spare \"quoted\" \u00e9"}};
  const Scenario s = scenario_from_json(j);
  EXPECT_EQ(s.parameters.max_coalition_size, 3);
  EXPECT_EQ(s.parameters.timeouts.reply, 0.5);
  EXPECT_EQ(s.parameters.timeouts.confirmation, 4.0);
  EXPECT_FALSE(s.team[1].start.has_value());
  const RobotIdx r5 = s.find_robot("r5");
  EXPECT_EQ(s.cost(r5, s.find_schema("PS1")), 7.5);
  EXPECT_EQ(s.cost(0, s.find_schema("PS1")), 2.125);
  EXPECT_EQ(s.probability(r5, s.find_schema("PS3")), 0.123456789);
  EXPECT_EQ(s.probability(0, s.find_schema("PS3")), 0.33);
  EXPECT_EQ(s.team[4].overrides.at(s.find_schema("PS1")).cost, (Quantity{7.5, "dear"}));
  EXPECT_FALSE(s.team[4].overrides.at(s.find_schema("PS1")).probability.has_value());
  EXPECT_TRUE(test_support::same_scenario(scenario_from_json(to_json(s)), s));
  EXPECT_TRUE(test_support::same_scenario(parse_scenario(to_json(s).dump()), s));
}

TEST(ScenarioIo, DefaultsWhenOptionalKeysAreAbsent) {
  json j = transport();
  j.erase("levels");
  j["parameters"].erase("timeouts");
  j["parameters"].erase("coalition_penalty");
  j["parameters"].erase("max_coalition_size");
  for (auto& [name, info] : j["information"].items()) info = json::object();
  const Scenario s = scenario_from_json(j);
  EXPECT_EQ(s.levels, Levels::defaults());
  EXPECT_EQ(s.parameters.timeouts, Timeouts{});
  EXPECT_EQ(s.parameters.coalition_penalty, 0.0);
  EXPECT_FALSE(s.parameters.max_coalition_size.has_value());
  EXPECT_FALSE(s.information[1].relational);
  EXPECT_TRUE(test_support::same_scenario(scenario_from_json(to_json(s)), s));
}

TEST(ScenarioIo, IntegralFloatsAreIntegers) {
  json j = transport();
  j["parameters"]["max_to_help"] = 2.0;
  EXPECT_EQ(scenario_from_json(j).parameters.max_to_help, 2);
  j["parameters"]["max_to_help"] = 1e300;
  EXPECT_EQ(error_of([&] { scenario_from_json(j); }), "parameters.max_to_help: expected an integer, got 1e+300");
  j["parameters"]["max_to_help"] = 4294967296LL;
  EXPECT_EQ(error_of([&] { scenario_from_json(j); }), "parameters.max_to_help: integer out of range, got 4294967296");
}

TEST(ScenarioIo, AlternativesAreSortedAndDuplicatesRejected) {
  json j = transport();
  j["schemas"]["MS1"]["inputs"] = json::parse(R"([["F4", "F1"], ["F2", "F4"]])");
  const Scenario s = scenario_from_json(j);
  const auto& in = s.schemas[static_cast<std::size_t>(s.find_schema("MS1"))].inputs;
  EXPECT_EQ(in, (std::vector<std::vector<InfoId>>{{0, 3}, {1, 3}}));
  j["schemas"]["MS1"]["inputs"] = json::parse(R"([["F4", "F1"], ["F1", "F4"]])");
  EXPECT_EQ(error_of([&] { scenario_from_json(j); }), "schemas.MS1.inputs[1]: duplicate alternative (same as inputs[0])");
  j["schemas"]["MS1"]["inputs"] = json::parse(R"([["F1", "F1"]])");
  EXPECT_EQ(error_of([&] { scenario_from_json(j); }), "schemas.MS1.inputs[0][1]: duplicate information type \"F1\"");
}

// ---------------------------------------------------------------------------------------------
// Rejections that cannot be written as a corpus file

TEST(ScenarioIo, NonFiniteNumbersBuiltInCodeAreRejected) {
  json j = transport();
  j["parameters"]["w"] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(error_of([&] { scenario_from_json(j); }), "parameters.w: must be a finite number, got inf");
  j = transport();
  j["schemas"]["PS1"]["cost"] = std::nan("");
  EXPECT_EQ(error_of([&] { scenario_from_json(j); }), "schemas.PS1.cost: must be a finite number, got nan");
  j = transport();
  j["team"][0]["start"] = {1.0, -std::numeric_limits<double>::infinity()};
  EXPECT_EQ(error_of([&] { scenario_from_json(j); }), "team[0].start[1]: must be a finite number, got -inf");
}

// The timeouts take the range of the methods' timeout flags: a reply timeout that rounds to no
// simulator tick once passed validate and failed only in solve (exit 3).
TEST(ScenarioIo, TimeoutsAreRangeCheckedAtLoad) {
  json j = transport();
  j["parameters"]["timeouts"]["reply"] = 4e-7;
  EXPECT_EQ(error_of([&] { scenario_from_json(j); }), "parameters.timeouts.reply: must be in [0.001, 1e6] seconds, got 4e-07");
  j = transport();
  j["parameters"]["timeouts"]["confirmation"] = 0;
  EXPECT_EQ(error_of([&] { scenario_from_json(j); }), "parameters.timeouts.confirmation: must be in [0.001, 1e6] seconds, got 0");
  j = transport();
  j["parameters"]["timeouts"]["request_window"] = 2e6;
  EXPECT_EQ(error_of([&] { scenario_from_json(j); }), "parameters.timeouts.request_window: must be in [0.001, 1e6] seconds, got 2000000.0");
  j = transport();
  j["parameters"]["timeouts"] = {{"reply", 0.001}, {"request_window", 1e6}, {"confirmation", 4}};
  EXPECT_EQ(scenario_from_json(j).parameters.timeouts.reply, 0.001);
}

TEST(ScenarioIo, MixedProducersAreNotMotorOnly) {
  // F5 produced by a PS as well as the MS: Table I allows the PS output to feed a schema.
  json j = transport();
  j["schemas"]["PS6"] =
      json::parse(R"({"kind": "PS", "sensors": ["laser"], "inputs": [[]], "outputs": ["F5"], "cost": 1, "probability": 0.5})");
  j["schemas"]["PS7"] =
      json::parse(R"({"kind": "PS", "sensors": [], "inputs": [["F5"]], "outputs": ["F4"], "cost": 1, "probability": 0.5})");
  EXPECT_NO_THROW(scenario_from_json(j));
  // A CS that receives F5 also makes it non-motor-only.
  j = transport();
  j["schemas"]["CS1"]["transfers"]["F4"] = "F5";
  j["schemas"]["CS2"] =
      json::parse(R"({"kind": "CS", "sensors": ["comm"], "transfers": {"F5": "F5"}, "cost": "low", "probability": "high"})");
  EXPECT_NO_THROW(scenario_from_json(j));
}

TEST(ScenarioIo, OddKeysAreQuotedInPaths) {
  json j = transport();
  j["schemas"]["PS1"]["a.b"] = 1;
  EXPECT_EQ(error_of([&] { scenario_from_json(j); }), "schemas.PS1[\"a.b\"]: unknown key");
  j = transport();
  j["information"][""] = json::object();
  EXPECT_EQ(error_of([&] { scenario_from_json(j); }), "information[\"\"]: name must not be empty");
}

TEST(ScenarioIo, SyntaxErrorsGiveLineAndColumn) {
  EXPECT_EQ(error_of([] { parse_scenario("{\n  \"a\": ,}"); }),
            "line 2, column 8: syntax error while parsing value - unexpected ','; expected '[', '{', or a literal");
  EXPECT_EQ(error_of([] { parse_scenario("\n\n"); }),
            "line 3, column 1: syntax error while parsing value - unexpected end of input; expected '[', '{', or a literal");
  EXPECT_EQ(error_of([] { parse_scenario("{\"team\": [{\"id\": 1, \"id\": 2}]}"); }), "team[0].id: duplicate key");
  EXPECT_EQ(error_of([] { parse_scenario("{\"x\": [[], [0, {\"k\": 1, \"k\": 1}]]}"); }), "x[1][1].k: duplicate key");
  EXPECT_EQ(error_of([] { parse_scenario("[1, 2] x"); }).rfind("line 1, column 8: ", 0), 0u);
}

TEST(ScenarioIo, SensorsAreTheSortedUnionOfSchemaAndTypeSensors) {
  json j = transport();
  j["robot_types"]["II"]["sensors"].push_back("gps");  // on a type only
  j["schemas"]["PS3"]["sensors"].push_back("arm");     // on a schema only
  const Scenario s = scenario_from_json(j);
  EXPECT_EQ(s.sensors, (std::vector<std::string>{"arm", "camera", "comm", "gps", "laser"}));
  const RobotType& t2 = s.robot_types[static_cast<std::size_t>(s.find_type("II"))];
  EXPECT_EQ(t2.sensors, (std::vector<SensorId>{s.find_sensor("comm"), s.find_sensor("gps")}));
}

TEST(ScenarioIo, SixtyFourInformationTypesAreAccepted) {
  json j = transport();
  for (int i = 6; i <= 64; ++i) j["information"]["G" + std::to_string(100 + i)] = json::object();
  EXPECT_EQ(scenario_from_json(j).information.size(), 64u);
  j["information"]["G999"] = json::object();
  EXPECT_EQ(error_of([&] { scenario_from_json(j); }), "information: at most 64 information types are supported, got 65");
}

TEST(ScenarioIo, MissingFile) {
  EXPECT_EQ(error_of([] { load_scenario("/nonexistent/x.json"); }), "/nonexistent/x.json: cannot open");
}

// ---------------------------------------------------------------------------------------------
// Solutions

TeamSolution sample_solution(const Scenario& s) {
  TeamSolution sol = TeamSolution::all_failed(static_cast<int>(s.team.size()));
  const SchemaId ps1 = s.find_schema("PS1"), ps2 = s.find_schema("PS2"), ms1 = s.find_schema("MS1"), cs1 = s.find_schema("CS1");
  const InfoId f1 = s.find_information("F1"), f2 = s.find_information("F2");
  sol.robots[0] = Assignment{{ms1, ps1, ps2}, {}};
  sol.robots[1] = Assignment{{ms1, ps2}, {Receipt{ReceivedItem{f1, f2, cs1}, 4}}};
  sol.robots[3] = Assignment{{ms1, ps2}, {Receipt{ReceivedItem{f1, f2, cs1}, kNoRobot}}};
  return sol;
}

TEST(SolutionIo, RoundTrip) {
  const Scenario s = parse_scenario(transport_simple_json());
  const TeamSolution sol = sample_solution(s);
  const json j = to_json(s, sol);
  EXPECT_TRUE(j["robots"]["r3"].is_null());
  EXPECT_EQ(j["robots"]["r1"]["activate"], (json{"MS1", "PS1", "PS2"}));
  EXPECT_EQ(j["robots"]["r2"]["receive"][0], (json{{"info", "F1"}, {"sent", "F2"}, {"via", "CS1"}, {"from", "r5"}}));
  EXPECT_TRUE(j["robots"]["r4"]["receive"][0]["from"].is_null());
  EXPECT_EQ(solution_from_json(s, j), sol);
  EXPECT_EQ(parse_solution(s, j.dump()), sol);
}

TEST(SolutionIo, ParsesTheDesignExampleAndSortsActivations) {
  const Scenario s = parse_scenario(transport_simple_json());
  const TeamSolution sol = parse_solution(s, R"({"robots": {
      "r1": {"activate": ["PS1", "PS2", "MS1"], "receive": []},
      "r2": {"activate": ["PS2", "MS1"], "receive": [{"info": "F1", "sent": "F2", "via": "CS1", "from": "r4"}]},
      "r3": null, "r4": null, "r5": {"activate": ["MS1"], "receive": [{"info": "F1", "sent": "F2", "via": "CS1", "from": "r77"}]}}})");
  ASSERT_EQ(sol.robots.size(), 5u);
  ASSERT_TRUE(sol.robots[0].has_value());
  EXPECT_TRUE(std::is_sorted(sol.robots[0]->activate.begin(), sol.robots[0]->activate.end()));
  EXPECT_EQ(sol.robots[1]->receive[0].from, 3);
  EXPECT_FALSE(sol.robots[2].has_value());
  EXPECT_EQ(sol.robots[4]->receive[0].from, kNoRobot);  // unknown provider: the validator's business
}

TEST(SolutionIo, Rejections) {
  const Scenario s = parse_scenario(transport_simple_json());
  auto err = [&](const std::string& text) { return error_of([&] { parse_solution(s, text); }); };
  const std::string rest = R"("r2": null, "r3": null, "r4": null, "r5": null)";
  EXPECT_EQ(err(R"({"robots": {"r1": null, "r2": null, "r4": null, "r5": null}})"), "robots: missing robot \"r3\"");
  EXPECT_EQ(err(R"({"robots": {"r1": null, "r9": null, )" + rest + "}}"), "robots.r9: unknown robot \"r9\"");
  EXPECT_EQ(err(R"({"robots": {"r1": {"activate": ["PS9"], "receive": []}, )" + rest + "}}"),
            "robots.r1.activate[0]: unknown schema \"PS9\"");
  EXPECT_EQ(err(R"({"robots": {"r1": {"activate": ["PS1", "PS1"], "receive": []}, )" + rest + "}}"),
            "robots.r1.activate[1]: duplicate schema \"PS1\"");
  EXPECT_EQ(
      err(R"({"robots": {"r1": {"activate": [], "receive": [{"info": "F7", "sent": "F2", "via": "CS1", "from": "r2"}]}, )" + rest + "}}"),
      "robots.r1.receive[0].info: unknown information type \"F7\"");
  EXPECT_EQ(
      err(R"({"robots": {"r1": {"activate": [], "receive": [{"info": "F1", "sent": "F2", "via": "CS9", "from": "r2"}]}, )" + rest + "}}"),
      "robots.r1.receive[0].via: unknown schema \"CS9\"");
  EXPECT_EQ(err(R"({"robots": {"r1": {"activate": [], "receive": [{"info": "F1", "sent": "F2", "via": "CS1"}]}, )" + rest + "}}"),
            "robots.r1.receive[0].from: required key missing");
  EXPECT_EQ(
      err(R"({"robots": {"r1": {"activate": [], "receive": [{"info": "F1", "sent": "F2", "via": "CS1", "from": 3}]}, )" + rest + "}}"),
      "robots.r1.receive[0].from: expected a string, got number");
  EXPECT_EQ(err(R"({"robots": {"r1": {"activate": []}, )" + rest + "}}"), "robots.r1.receive: required key missing");
  EXPECT_EQ(err(R"({"robots": {"r1": {"activate": [], "receive": [], "why": 1}, )" + rest + "}}"), "robots.r1.why: unknown key");
  EXPECT_EQ(err(R"({"robots": {"r1": true, )" + rest + "}}"), "robots.r1: expected an object, got boolean");
  EXPECT_EQ(err(R"({"robots": [], "x": 1})"), "x: unknown key");
  EXPECT_EQ(err(R"({})"), "robots: required key missing");
  EXPECT_EQ(err(R"([])"), "(root): expected an object, got array");
  EXPECT_EQ(err(R"({"robots": {)"),
            "line 1, column 13: syntax error while parsing object key - unexpected end of input; expected string literal");
  EXPECT_EQ(error_of([&] { load_solution(s, "/nonexistent/sol.json"); }), "/nonexistent/sol.json: cannot open");
}

}  // namespace
}  // namespace asymtre::core

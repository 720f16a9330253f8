// A robot process's report (experiments/robot_report.hpp) written and read back.
#include "asymtre/experiments/robot_report.hpp"

#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "asymtre/core/problem.hpp"
#include "asymtre/core/scenario_io.hpp"

namespace {

using nlohmann::json;

std::string scenario_text() {
  std::ifstream in(std::string(ASYMTRE_SOURCE_DIR) + "/experiments/scenarios/transport_simple.json");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A robot's report read back: what is outside the scenario is rejected with its path.
class ReportTest : public ::testing::Test {
 protected:
  asymtre::core::Problem problem_{asymtre::core::parse_scenario(scenario_text())};
  json good() const {
    asymtre::experiments::RobotReport r;
    r.method = "central";
    r.robot = 2;
    r.belief = asymtre::distributed::Belief{};
    r.belief->own = asymtre::core::Assignment{{0}, {{{0, 1, 5}, 0}}};
    r.belief->provides.push_back({1, {0, 1, 5}});
    r.solved_at = 1.5;
    r.cpu_seconds = 0.25;
    return asymtre::experiments::to_json(r);
  }
};

TEST_F(ReportTest, RoundTrips) {
  const auto r = asymtre::experiments::robot_report_from_json(problem_, good(), "f.json");
  EXPECT_EQ(r.robot, 2);
  ASSERT_TRUE(r.belief && r.belief->own);
  EXPECT_EQ(r.belief->own->receive.at(0).from, 0);
  EXPECT_EQ(r.belief->provides.at(0).to, 1);
  EXPECT_EQ(r.solved_at, 1.5);
  EXPECT_EQ(r.cpu_seconds, 0.25);
  EXPECT_EQ(asymtre::experiments::to_json(r), good());
}

TEST_F(ReportTest, RejectsIdsOutsideTheScenario) {
  auto expect = [&](json j, const std::string& message) {
    try {
      asymtre::experiments::robot_report_from_json(problem_, j, "f.json");
      ADD_FAILURE() << "accepted: " << message;
    } catch (const asymtre::core::InputError& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
  };
  json j = good();
  j["robot"] = 5;
  expect(j, "f.json: robot: no robot 5 (the scenario has 5)");
  j = good();
  j["belief"]["own"]["receive"][0]["from"] = 9;
  expect(j, "f.json: belief.own.receive[0].from: no robot 9 (the scenario has 5)");
  j = good();
  j["belief"]["provides"][0]["via"] = 99;
  expect(j, "f.json: belief.provides[0].via: no schema 99 (the scenario has 7)");
  j = good();
  j["format"] = "other/2";
  expect(j, "f.json: format: \"other/2\" is not \"asymtre-robot/1\"");
  j = good();
  j["figures"]["messages"] = -1;
  expect(j, "f.json: figures.messages: must be >= 0, got -1");
  j = good();
  j["runtime"]["cpu_seconds"] = -0.5;
  expect(j, "f.json: runtime.cpu_seconds: must be >= 0, got -0.5");
}

}  // namespace

// The team as real processes: `asymtre team run` over Cyclone DDS on loopback (five
// asymtre-robot processes per run, judged by core), none of them alive after the command, and
// the bad input both programs reject.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/problem.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/experiments/process_group.hpp"
#include "tests/experiments/process_probe.hpp"

namespace {

namespace fs = std::filesystem;
using asymtre::experiments::ProcessGroup;
using asymtre::test::children_of;
using asymtre::test::process_exists;
using nlohmann::json;

const std::string kScenario = std::string(ASYMTRE_SOURCE_DIR) + "/experiments/scenarios/transport_simple.json";

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A run id for this test process, so that parallel ctest runs use different DDS domains (the
// team key keeps them apart anyway).
std::string run_id(int salt) { return std::to_string((::getpid() * 7 + salt) % 200 + 20); }

// Every test owns a process group: whatever it started is killed and reaped when the test ends,
// failed assertions included (ProcessGroup's destructor).
class Team : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::path(::testing::TempDir()) /
        ("asymtre_team_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    group_.kill_all();
    EXPECT_EQ(group_.running(), 0u);
    fs::remove_all(dir_);
  }

  struct Run {
    int code = -1;
    std::string out, err;
  };
  // Runs `program args` in the group, stdout and stderr to files; kills it after `timeout` s.
  Run run(const std::string& program, const std::vector<std::string>& args, double timeout = 150) {
    const fs::path out = dir_ / "stdout", err = dir_ / "stderr";
    std::vector<std::string> argv{"/bin/sh", "-c", "exec \"$0\" \"$@\" >" + out.string() + " 2>" + err.string(), program};
    argv.insert(argv.end(), args.begin(), args.end());
    const std::size_t i = group_.spawn(argv);
    Run r;
    if (group_.wait_all(timeout)) {
      const int st = *group_.status(i);
      r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    }
    r.out = read_file(out);
    r.err = read_file(err);
    return r;
  }
  Run cli(const std::vector<std::string>& args, double timeout = 150) { return run(ASYMTRE_CLI, args, timeout); }
  Run robot(const std::vector<std::string>& args) { return run(ASYMTRE_ROBOT, args, 30); }

  fs::path dir_;
  ProcessGroup group_;
};

// A team of five robot processes over DDS for each protocol: the team solution assembled from
// their reports is valid and solves every robot (the simple case has a full solution), every
// process exited 0 having discovered the whole team, and negotiation messages really flowed.
class TeamProtocol : public Team, public ::testing::WithParamInterface<std::string> {};

TEST_P(TeamProtocol, FiveProcessesOverDdsFormAValidTeam) {
  const Run r = cli({"team", "run", kScenario, "--method", GetParam(), "--transport", "dds", "--clock-rate", "4", "--run", run_id(1),
                     "--deadline", "60", "--json"});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const json j = json::parse(r.out);
  ASSERT_EQ(j.size(), 1u);
  const json& t = j[0];
  EXPECT_EQ(t["method"], GetParam());
  EXPECT_EQ(t["transport"], "dds");
  EXPECT_TRUE(t["valid"].get<bool>());
  EXPECT_EQ(t["solved"], 5);
  EXPECT_TRUE(t["success"].get<bool>());
  EXPECT_TRUE(t["problems"].empty()) << t["problems"].dump();
  ASSERT_EQ(t["robots"].size(), 5u);
  for (const json& rb : t["robots"]) {
    EXPECT_EQ(rb["reason"], "team idle") << rb.dump();
    EXPECT_FALSE(rb["solved_at"].is_null()) << rb.dump();
    EXPECT_GT(rb["messages"].get<std::uint64_t>(), 0u) << rb.dump();
    EXPECT_GT(rb["cpu_seconds"].get<double>(), 0.0) << rb.dump();
    EXPECT_LE(rb["cpu_seconds"].get<double>(), t["cpu_seconds_per_robot"]["max"].get<double>()) << rb.dump();
  }
  EXPECT_GT(t["messages"].get<std::uint64_t>(), 20u);
  // The paper's messages are small: a few bytes of payload each.
  EXPECT_GT(t["bytes_per_message"].get<double>(), 2.0);
  EXPECT_LT(t["bytes_per_message"].get<double>(), 40.0);
  EXPECT_GT(t["wall_to_solution"].get<double>(), 0.0);
  EXPECT_LT(t["wall_to_solution"].get<double>(), t["wall_seconds"].get<double>());
}

INSTANTIATE_TEST_SUITE_P(Protocols, TeamProtocol, ::testing::Values("asymtre-d", "central", "central-fallback", "replicated"),
                         [](const auto& p) {
                           std::string n = p.param;
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

// SIGKILL of a helper process during execution (r5 provides F1 to r2 and r3): the survivors
// detect it (their streams stop; DDS liveliness reports the lost process too), negotiate again
// and every survivor is solved in the team judged by core, as on the simulator.
class TeamKill : public Team, public ::testing::WithParamInterface<std::string> {};

TEST_P(TeamKill, SurvivorsRecoverFromAKilledHelper) {
  const Run r = cli({"team", "run", kScenario, "--method", GetParam(), "--clock-rate", "4", "--run", run_id(3), "--deadline", "60",
                     "--kill", "r5@3", "--json"});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const json t = json::parse(r.out).at(0);
  EXPECT_TRUE(t["valid"].get<bool>());
  EXPECT_EQ(t["solved"], 4);
  EXPECT_TRUE(t["solution"]["robots"]["r5"].is_null());
  for (const char* survivor : {"r1", "r2", "r3", "r4"}) EXPECT_FALSE(t["solution"]["robots"][survivor].is_null()) << survivor;
  ASSERT_EQ(t["robots"].size(), 4u);  // the killed robot reports nothing
  int detected = 0;
  for (const json& p : t["problems"]) detected += p.get<std::string>().find("lost r5's liveliness") != std::string::npos;
  EXPECT_GE(detected, 1) << t["problems"].dump();
  // Nobody else's liveliness was lost: the others all ended in order.
  for (const json& p : t["problems"]) {
    const std::string line = p.get<std::string>();
    if (line.find("liveliness") != std::string::npos) {
      EXPECT_NE(line.find("lost r5's"), std::string::npos) << line;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Protocols, TeamKill, ::testing::Values("asymtre-d", "replicated"), [](const auto& p) {
  std::string n = p.param;
  for (char& c : n)
    if (c == '-') c = '_';
  return n;
});

// The simulator's side of the same report: same method, same judgement, virtual time.
TEST_F(Team, SimTransportReportsTheSimulatorsRun) {
  const Run r = cli({"team", "run", kScenario, "--method", "central", "--transport", "sim", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["transport"], "sim");
  EXPECT_EQ(j[0]["solved"], 5);
  EXPECT_TRUE(j[0]["valid"].get<bool>());
  EXPECT_GT(j[0]["messages"].get<std::uint64_t>(), 0u);
  EXPECT_FALSE(j[0].contains("robots"));
}

TEST_F(Team, PrintCommandsPrintsOneLinePerRobotAndLaunchesNothing) {
  const Run r = cli({"team", "run", kScenario, "--method", "asymtre-d", "--run", "7", "--print-commands", "--out", (dir_ / "rep").string(),
                     "--param", "execution=false", "--param", "start_gap=0.2"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  std::set<std::string> robots;
  int count = 0;
  while (std::getline(lines, line)) {
    ++count;
    EXPECT_NE(line.find("asymtre-robot --scenario " + kScenario), std::string::npos) << line;
    EXPECT_NE(line.find("--method asymtre-d --run 7 --team-key "), std::string::npos) << line;
    // The method's parameters reach every robot as given.
    EXPECT_NE(line.find(" --param execution=false --param start_gap=0.2"), std::string::npos) << line;
    const auto at = line.find("--robot ");
    ASSERT_NE(at, std::string::npos);
    robots.insert(line.substr(at + 8, 1));
  }
  EXPECT_EQ(count, 5);
  EXPECT_EQ(robots, (std::set<std::string>{"0", "1", "2", "3", "4"}));
  EXPECT_FALSE(fs::exists(dir_ / "rep"));
}

// Ctrl-C of the command: the robots it launched are killed and reaped, none outlives it.
TEST_F(Team, InterruptKillsEveryRobotProcess) {
  const std::size_t i =
      group_.spawn({ASYMTRE_CLI, "team", "run", kScenario, "--method", "central", "--run", run_id(2), "--deadline", "60"});
  const pid_t cli_pid = group_.pid(i);
  std::vector<pid_t> robots;
  for (int k = 0; k < 200 && robots.size() < 5; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    robots = children_of(cli_pid);
  }
  ASSERT_EQ(robots.size(), 5u);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(::kill(cli_pid, SIGINT), 0);
  ASSERT_TRUE(group_.wait_all(20));
  const int st = *group_.status(i);
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 130);
  for (pid_t p : robots) EXPECT_FALSE(process_exists(p)) << "robot process " << p << " outlived the command";
}

// Bad input: exit 2, the message names the flag (or file) and what is wrong.
struct BadInput {
  std::vector<std::string> args;
  std::string message;
};

void PrintTo(const BadInput& b, std::ostream* os) {
  for (const std::string& a : b.args) *os << a << " ";
}

class TeamBadInput : public Team, public ::testing::WithParamInterface<BadInput> {};

TEST_P(TeamBadInput, ExitsTwoNamingTheFlag) {
  std::vector<std::string> args{"team", "run"};
  for (const std::string& a : GetParam().args) args.push_back(a == "SCENARIO" ? kScenario : a);
  const Run r = cli(args, 30);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(GetParam().message), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

INSTANTIATE_TEST_SUITE_P(
    Flags, TeamBadInput,
    ::testing::Values(
        BadInput{{"SCENARIO", "--run", "233"}, "--run: must be an integer in [0, 232], got \"233\""},
        BadInput{{"SCENARIO", "--run", "-1"}, "--run: must be an integer in [0, 232], got \"-1\""},
        BadInput{{"SCENARIO", "--seed", "x"}, "--seed: must be an integer in [0, 18446744073709551615], got \"x\""},
        BadInput{{"SCENARIO", "--deadline", "0.5"}, "--deadline: must be a number in [1.0, 3600.0], got \"0.5\""},
        BadInput{{"SCENARIO", "--clock-rate", "50"}, "--clock-rate: must be a number in [0.1, 20.0], got \"50\""},
        BadInput{{"SCENARIO", "--discovery-timeout", "nan"}, "--discovery-timeout: must be a number in [0.5, 600.0], got \"nan\""},
        BadInput{{"SCENARIO", "--method", "exact"}, "--method: \"exact\" is not one of asymtre-d, central, replicated, central-fallback"},
        BadInput{{"SCENARIO", "--param", "loss=2"}, "--param loss: must be in [0.0, 1.0], got 2"},
        BadInput{{"SCENARIO", "--method", "central", "--param", "bogus=1"}, "--param bogus: unknown parameter"},
        BadInput{{"SCENARIO", "--param", "novalue"}, "--param: expected KEY=VALUE, got \"novalue\""},
        BadInput{{"SCENARIO", "--transport", "udp"}, "--transport: \"udp\" is neither dds nor sim"},
        BadInput{{"SCENARIO", "--kill", "r9@3"}, "--kill: \"r9\" is not a robot of the scenario"},
        BadInput{{"SCENARIO", "--kill", "r5"}, "--kill: \"r5\" is not ROBOT@SECONDS"},
        BadInput{{"SCENARIO", "--kill", "r5@-1"}, "--kill: must be a number in [0.0, 3600.0], got \"-1\""},
        BadInput{{"-"}, "scenario: - (stdin) cannot reach n robot processes"}, BadInput{{"no-such-file.json"}, "no-such-file.json"}));

class RobotBadInput : public Team, public ::testing::WithParamInterface<BadInput> {};

TEST_P(RobotBadInput, ExitsTwoNamingTheFlag) {
  std::vector<std::string> args;
  for (const std::string& a : GetParam().args) args.push_back(a == "SCENARIO" ? kScenario : a == "OUT" ? (dir_ / "r.json").string() : a);
  const Run r = robot(args);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("asymtre-robot: " + GetParam().message), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "r.json"));
}

INSTANTIATE_TEST_SUITE_P(
    Flags, RobotBadInput,
    ::testing::Values(
        BadInput{{"--robot", "0", "--out", "OUT"}, "--scenario: required"},
        BadInput{{"--scenario", "SCENARIO", "--out", "OUT"}, "--robot: required"},
        BadInput{{"--scenario", "SCENARIO", "--robot", "0"}, "--out: required"},
        BadInput{{"--scenario", "SCENARIO", "--robot", "r9", "--out", "OUT"},
                 "--robot: \"r9\" is neither a robot of the scenario (r1, r2, r3, r4, r5) nor an index in [0, 4]"},
        BadInput{{"--scenario", "SCENARIO", "--robot", "5", "--out", "OUT"}, "--robot: \"5\" is neither"},
        BadInput{{"--scenario", "SCENARIO", "--robot", "0", "--out", "OUT", "--run", "300"},
                 "--run: must be an integer in [0, 232], got \"300\""},
        BadInput{{"--scenario", "SCENARIO", "--robot", "0", "--out", "OUT", "--deadline", "4000"},
                 "--deadline: must be a number in [1.0, 3600.0], got \"4000\""},
        BadInput{{"--scenario", "SCENARIO", "--robot", "0", "--out", "OUT", "--lease", "0"},
                 "--lease: must be a number in [0.1, 60.0], got \"0\""},
        BadInput{{"--scenario", "SCENARIO", "--robot", "0", "--out", "OUT", "--team-key", "4294967296"},
                 "--team-key: must be an integer in [0, 4294967295], got \"4294967296\""},
        BadInput{{"--scenario", "SCENARIO", "--robot", "0", "--out", "OUT", "--method", "exact"}, "--method: \"exact\" is not one of"},
        BadInput{{"--scenario", "SCENARIO", "--robot", "0", "--out", "OUT", "--frobnicate", "1"}, "unknown flag --frobnicate"},
        BadInput{{"--scenario", "SCENARIO", "--robot", "0", "--out", "OUT", "--param", "reply_backoff=5"},
                 "--param reply_backoff: must be shorter than the reply timeout"},
        BadInput{{"--scenario", "SCENARIO", "--robot", "0", "--out", "OUT", "--method", "central", "--param", "station_node=true"},
                 "--param station_node: not on a team of robot processes"},
        BadInput{{"--scenario", "SCENARIO", "--robot", "0", "--out"}, "--out: needs a value"},
        BadInput{{"--scenario", "SCENARIO", "--robot", "0", "--out", "OUT", "--reliable", "maybe"},
                 "--reliable: must be yes or no, got \"maybe\""},
        BadInput{{"--scenario", "nope.json", "--robot", "0", "--out", "OUT"}, "nope.json"}));

}  // namespace

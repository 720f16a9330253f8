// The fault schedule description: its JSON form (a scenario's "faults" section, an experiment's)
// and the CLI forms, every rejection with its path.
#include "asymtre/core/fault_schedule.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <vector>

#include "asymtre/core/scenario_io.hpp"
#include "tests/core/fixtures.hpp"

namespace asymtre::core {
namespace {

using nlohmann::json;

// r1 (I), r2, r3 (II), r4 (III), r5 (IV).
const Scenario& team() {
  static const Scenario s = testing::transport_simple();
  return s;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(FaultSchedule, ParsesEveryKindByName) {
  const json j = json::parse(R"({
    "burst": {"p_enter_bad": 0.1, "p_leave_bad": 0.5, "loss_bad": 0.9},
    "latency_spikes": [{"at": 1, "duration": 0.5, "extra": 0.2}],
    "partitions": [{"robots": ["r1", "r2"], "at": 2, "heal_at": 4}],
    "deaths": [{"robot": "r5", "at": 3, "revive_after": 2}, {"robot": "r4", "at": "after_confirm", "delay": 0.5}],
    "sensor_failures": [{"robot": "r5", "sensor": "camera", "at": "during_execution"}],
    "base_death": {"at": "mid_negotiation"}})");
  const FaultSchedule f = parse_fault_schedule(j, team(), "faults");
  ASSERT_TRUE(f.burst);
  EXPECT_DOUBLE_EQ(f.burst->loss_bad, 0.9);
  EXPECT_DOUBLE_EQ(f.burst->loss_good, 0.0);
  EXPECT_DOUBLE_EQ(f.burst->mean_burst(), 2.0);
  EXPECT_DOUBLE_EQ(f.burst->stationary_loss(), 0.9 * 0.1 / 0.6);
  ASSERT_EQ(f.partitions.size(), 1u);
  EXPECT_EQ(f.partitions[0].robots, (std::vector<RobotIdx>{0, 1}));
  ASSERT_EQ(f.deaths.size(), 2u);
  EXPECT_EQ(f.deaths[0].robot, 4);
  EXPECT_FALSE(f.deaths[0].when.moment);
  EXPECT_EQ(f.deaths[1].when.to_string(), "after_confirm+0.5");
  ASSERT_EQ(f.sensor_failures.size(), 1u);
  EXPECT_EQ(team().sensors[static_cast<std::size_t>(f.sensor_failures[0].sensor)], "camera");
  EXPECT_EQ(f.base_death->to_string(), "mid_negotiation");
  // Round trip through the named form.
  EXPECT_EQ(parse_fault_schedule(f.to_json(team()), team(), "faults").to_json(team()), f.to_json(team()));
}

TEST(FaultSchedule, RejectsWithPaths) {
  auto err = [](const char* text) { return error_of([&] { parse_fault_schedule(json::parse(text), team(), "faults"); }); };
  EXPECT_EQ(err(R"({"deaths": [{"robot": "r9", "at": 1}]})"), "faults.deaths[0].robot: unknown robot 'r9'");
  EXPECT_EQ(err(R"({"deaths": [{"robot": "r1", "at": "later"}]})"),
            "faults.deaths[0].at: 'later' is neither seconds nor a moment (before_negotiation, mid_negotiation, after_confirm, "
            "during_execution)");
  EXPECT_EQ(err(R"({"deaths": [{"robot": "r1", "at": -1}]})"), "faults.deaths[0].at: -1.0 is not in [0, 1e6] seconds");
  EXPECT_EQ(err(R"({"deaths": [{"robot": "r1", "at": 1, "delay": 2}]})"), "faults.deaths[0].delay: only with a moment in at");
  EXPECT_EQ(err(R"({"deaths": [{"robot": "r1", "at": 1, "revive_after": 0}]})"),
            "faults.deaths[0].revive_after: 0.0 is not in (0, 1e6] seconds");
  EXPECT_EQ(err(R"({"sensor_failures": [{"robot": "r2", "sensor": "camera", "at": 1}]})"),
            "faults.sensor_failures[0].sensor: robot 'r2' has no sensor 'camera'");
  EXPECT_EQ(err(R"({"partitions": [{"robots": ["r1", "r1"], "at": 1}]})"), "faults.partitions[0].robots[1]: robot named twice");
  EXPECT_EQ(err(R"({"partitions": [{"robots": ["r1"], "at": 3, "heal_at": 2}]})"),
            "faults.partitions[0].heal_at: 2.0 must be after at (3.0)");
  EXPECT_EQ(err(R"({"burst": {"p_enter_bad": 1.5, "p_leave_bad": 0.5}})"), "faults.burst.p_enter_bad: 1.5 is not in [0, 1]");
  EXPECT_EQ(err(R"({"burst": {"p_leave_bad": 0.5}})"), "faults.burst.p_enter_bad: missing");
  EXPECT_EQ(err(R"({"latency_spikes": [{"at": 1, "duration": 0, "extra": 1}]})"),
            "faults.latency_spikes[0].duration: 0.0 is not in (0, 1e6] seconds");
  EXPECT_EQ(err(R"({"deaths": {}})"), "faults.deaths: must be an array");
  EXPECT_EQ(err(R"({"death": []})"), "faults: unknown key 'death'");
  EXPECT_EQ(err(R"([])"), "faults: must be an object");
}

// A schedule's size is bounded before its entries are read (a 900 000-death schedule under the
// input cap once took 3.8 GB), and the same limit holds for schedules built from flags.
TEST(FaultSchedule, EntriesAreBounded) {
  json deaths = json::array();
  for (std::size_t i = 0; i < kMaxFaultEntries; ++i) deaths.push_back({{"robot", "r1"}, {"at", 1.0 + static_cast<double>(i)}});
  json j{{"deaths", deaths}};
  EXPECT_EQ(parse_fault_schedule(j, team(), "faults").deaths.size(), kMaxFaultEntries);
  j["sensor_failures"] = json::array({{{"robot", "r5"}, {"sensor", "camera"}, {"at", 0.5}}});
  EXPECT_EQ(error_of([&] { parse_fault_schedule(j, team(), "points[3].faults"); }),
            "points[3].faults: 10001 entries (latency_spikes + partitions + deaths + sensor_failures) exceed the limit of 10000");
  FaultSchedule f;
  f.spikes.assign(kMaxFaultEntries + 1, LatencySpike{1.0, 1.0, 0.1});
  EXPECT_EQ(f.validate(5), "faults: 10001 entries (latency_spikes + partitions + deaths + sensor_failures) exceed the limit of 10000");
}

TEST(FaultSchedule, CliForms) {
  const RobotDeath k = parse_kill("r5@after_confirm+0.25~3", team(), "--kill");
  EXPECT_EQ(k.robot, 4);
  EXPECT_EQ(k.when.to_string(), "after_confirm+0.25");
  EXPECT_EQ(k.revive_after, 3.0);
  EXPECT_EQ(parse_kill("r1@3", team(), "--kill").when.seconds, 3.0);
  EXPECT_EQ(parse_when("executing", "--kill-base").moment, Moment::kExecuting);
  const SensorFailure s = parse_sensor_fail("r4:camera@2.5", team(), "--sensor-fail");
  EXPECT_EQ(s.robot, 3);
  EXPECT_EQ(s.when.seconds, 2.5);
  const Partition p = parse_partition("r1,r4@1-2", team(), "--partition");
  EXPECT_EQ(p.robots, (std::vector<RobotIdx>{0, 3}));
  EXPECT_EQ(p.heal_at, 2.0);
  const LatencySpike sp = parse_spike("1+0.5:0.2", "--spike");
  EXPECT_EQ(sp.duration, 0.5);
  EXPECT_EQ(parse_burst("0.05,0.25,0.8", "--burst").loss_bad, 0.8);

  EXPECT_EQ(error_of([] { parse_kill("r5", team(), "--kill"); }), "--kill: 'r5' is not ROBOT@WHEN[~REVIVE_AFTER]");
  EXPECT_EQ(error_of([] { parse_kill("x@1", team(), "--kill"); }), "--kill: unknown robot 'x'");
  EXPECT_EQ(
      error_of([] { parse_kill("r1@soon", team(), "--kill"); }),
      "--kill: 'soon' is neither seconds nor MOMENT[+SECONDS] (before_negotiation, mid_negotiation, after_confirm, during_execution)");
  EXPECT_EQ(error_of([] { parse_kill("r1@nan", team(), "--kill"); }),
            "--kill: 'nan' is neither seconds nor MOMENT[+SECONDS] (before_negotiation, mid_negotiation, after_confirm, during_execution)");
  EXPECT_EQ(error_of([] { parse_kill("r1@1e7", team(), "--kill"); }), "--kill: 10000000.0 is not in [0, 1e6] seconds");
  EXPECT_EQ(error_of([] { parse_sensor_fail("r2:laser@1", team(), "--sensor-fail"); }), "--sensor-fail: robot 'r2' has no sensor 'laser'");
  EXPECT_EQ(error_of([] { parse_partition("r1@2-1", team(), "--partition"); }), "--partition: heal_at: 1.0 must be after at (2.0)");
  EXPECT_EQ(error_of([] { parse_burst("0.1", "--burst"); }), "--burst: '0.1' is not P_ENTER_BAD,P_LEAVE_BAD[,LOSS_BAD[,LOSS_GOOD]]");
  EXPECT_EQ(error_of([] { parse_burst("0.1,2", "--burst"); }), "--burst: p_leave_bad: 2.0 is not in [0, 1]");
  EXPECT_EQ(error_of([] { parse_spike("1:2", "--spike"); }), "--spike: '1:2' is not AT+DURATION:EXTRA (seconds)");
}

}  // namespace
}  // namespace asymtre::core

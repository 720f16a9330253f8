// Fault schedules (DESIGN §4a: every method of a comparison runs under the same faults, struck at
// the protocol moments that matter). A schedule is data, read and checked once where it is
// written (a scenario's "faults" section when the scenario is loaded, an experiment file, a CLI
// flag); the simulator applies it (distributed/simulator.hpp SimulatorOptions::faults) and lists
// what it applied in its summary, so a report shows the faults each run actually met.
//
// What a schedule can hold, besides the uniform per-receiver loss of NetworkOptions:
//  - burst loss: a Gilbert–Elliott channel per directed link (two states, good and bad, each
//    with its own loss probability; before every message the link moves good->bad with
//    probability p_enter_bad and bad->good with p_leave_bad; mean burst = 1 / p_leave_bad);
//  - latency spikes: every copy sent in [at, at + duration) is delayed by `extra` seconds;
//  - partitions: from `at` until `heal_at` (or for ever) no message crosses between `robots` and
//    the rest of the team;
//  - robot deaths (and revivals), at a time or at a protocol moment (Moment) of that robot plus
//    a delay; a death during execution is a death at Moment::kExecuting (+ delay);
//  - sensor failures, at a time or a moment: the robot loses that sensor (Agent::on_sensor_failure)
//    and what it can produce changes;
//  - base-station death: the central protocol's base (a robot or the station node) dies; for
//    methods with no base station it is recorded as not applicable.
// A fault at a moment that never comes (the robot never marks it) is not applied, and the
// summary says so.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/core/ids.hpp"

namespace asymtre::core {

// Protocol moments an agent announces (distributed::Runtime::mark), so that a fault schedule can
// strike at the moment that matters (DESIGN §4a) whatever the method. Each agent maps its own
// protocol steps onto these; the runtime only forwards them (to faults, traces and figures).
enum class Moment : std::uint8_t {
  kStart,       // the robot begins taking part (marked by the runtime itself, before start())
  kFirstReply,  // mid-negotiation: right after the robot first answers another robot
                // (ASyMTRe-D: its first H1/H2; central/replicated: its first capability sent)
  kConfirmed,   // right after the robot's help is settled (ASyMTRe-D: it sent or received a
                // confirmation naming it; central/replicated: it holds its first plan)
  kExecuting,   // the execution phase began for it (its first stream message or, with
                // nothing to stream, the moment it starts executing its own schemas)
};
inline constexpr int kMoments = 4;
const char* to_string(Moment moment);

// "before_negotiation", "mid_negotiation", "after_confirm", "during_execution".
std::string_view moment_name(Moment moment);
std::optional<Moment> parse_moment(std::string_view name);  // the names above, nullopt else

// When a fault strikes: at `seconds`, or `seconds` after the robot first marks `moment`.
struct When {
  std::optional<Moment> moment;
  double seconds = 0.0;
  // "3.5", "after_confirm", "after_confirm+0.5"
  std::string to_string() const;
  friend bool operator==(const When&, const When&) = default;
};

struct BurstLoss {
  double p_enter_bad = 0.0;
  double p_leave_bad = 1.0;
  double loss_good = 0.0;
  double loss_bad = 1.0;
  double mean_burst() const { return p_leave_bad > 0.0 ? 1.0 / p_leave_bad : 0.0; }  // messages
  double stationary_loss() const;                                                    // long-run loss rate of one link
  friend bool operator==(const BurstLoss&, const BurstLoss&) = default;
};

struct LatencySpike {
  double at = 0.0;
  double duration = 0.0;
  double extra = 0.0;
  friend bool operator==(const LatencySpike&, const LatencySpike&) = default;
};

struct Partition {
  std::vector<RobotIdx> robots;  // one side; the rest of the team is the other
  double at = 0.0;
  std::optional<double> heal_at;
  friend bool operator==(const Partition&, const Partition&) = default;
};

struct RobotDeath {
  RobotIdx robot = 0;
  When when;
  std::optional<double> revive_after;  // seconds after the death
  friend bool operator==(const RobotDeath&, const RobotDeath&) = default;
};

struct SensorFailure {
  RobotIdx robot = 0;
  SensorId sensor = -1;  // scenario sensor id
  When when;
  friend bool operator==(const SensorFailure&, const SensorFailure&) = default;
};

// Entries (latency spikes, partitions, deaths, sensor failures) one schedule may hold: each
// becomes events and trace records of every run, so an allowed schedule stays within the run's
// memory bound (10 000 entries on 1000 robots: paper/MODEL.md "Bounded inputs").
inline constexpr std::size_t kMaxFaultEntries = 10'000;

struct FaultSchedule {
  std::optional<BurstLoss> burst;
  std::vector<LatencySpike> spikes;
  std::vector<Partition> partitions;
  std::vector<RobotDeath> deaths;
  std::vector<SensorFailure> sensor_failures;
  std::optional<When> base_death;

  bool empty() const;
  std::size_t entries() const { return spikes.size() + partitions.size() + deaths.size() + sensor_failures.size(); }
  // Empty when valid, else "faults.deaths[0].when: ..." (robot ids against the team size).
  std::string validate(int team_size) const;
  // The schedule with robot and sensor names (the JSON form parse_fault_schedule reads).
  nlohmann::json to_json(const Scenario& scenario) const;
  friend bool operator==(const FaultSchedule&, const FaultSchedule&) = default;
};

// Reads the "faults" object of a scenario or experiment file. Robots and sensors are named as in
// `scenario`. Throws core::InputError "PATH.field: problem" (path = where the object is, e.g.
// "faults" or "points[2].faults").
FaultSchedule parse_fault_schedule(const nlohmann::json& j, const Scenario& scenario, const std::string& path);

// CLI forms (throw core::InputError naming `flag`):
//  --kill ROBOT@WHEN[~REVIVE_AFTER]   --sensor-fail ROBOT:SENSOR@WHEN   --kill-base WHEN
//  --partition R1,R2,...@AT[-HEAL]    --spike AT+DURATION:EXTRA      --burst PENTER,PLEAVE[,LOSSBAD[,LOSSGOOD]]
When parse_when(std::string_view text, const std::string& flag);
RobotDeath parse_kill(std::string_view text, const Scenario& scenario, const std::string& flag);
SensorFailure parse_sensor_fail(std::string_view text, const Scenario& scenario, const std::string& flag);
Partition parse_partition(std::string_view text, const Scenario& scenario, const std::string& flag);
LatencySpike parse_spike(std::string_view text, const std::string& flag);
BurstLoss parse_burst(std::string_view text, const std::string& flag);

}  // namespace asymtre::core

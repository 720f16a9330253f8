// The scenario as data: information types, sensors, schemas, robot types, robots, task and
// parameters (DESIGN §2). Plain structs with dense integer ids; everything derived from them
// (potential solutions, utilities, services) lives in Model (core/problem.hpp).
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/core/fault_schedule.hpp"
#include "asymtre/core/ids.hpp"
#include "asymtre/core/world_section.hpp"

namespace asymtre::core {
// Information types are kept in 64-bit masks by the enumeration and the services.
inline constexpr int kMaxInformationTypes = 64;

enum class SchemaKind { kPS, kCS, kMS };

const char* to_string(SchemaKind kind);

struct InformationType {
  std::string name;
  std::string description;
  bool relational = false;  // about another robot (F2, F3): never reused across receivers
  friend bool operator==(const InformationType&, const InformationType&) = default;
};

// A cost or probability: its number and, when the scenario gave a level name, that name
// (kept so a scenario written back reads as the one that was loaded).
struct Quantity {
  double value = 0.0;
  std::string level;  // empty when given as a number
  friend bool operator==(const Quantity&, const Quantity&) = default;
};

struct Schema {
  std::string name;
  SchemaKind kind = SchemaKind::kPS;
  std::vector<SensorId> sensors;                     // sorted, unique
  std::vector<std::vector<InfoId>> inputs;           // OR of AND; {{}} = no inputs. Empty for CS.
  std::vector<InfoId> outputs;                       // PS and MS. Empty for CS.
  std::vector<std::pair<InfoId, InfoId>> transfers;  // CS only: (sent, received), sorted by sent
  Quantity cost;
  Quantity probability;
  friend bool operator==(const Schema&, const Schema&) = default;
};

struct RobotType {
  std::string name;
  std::vector<SensorId> sensors;  // sorted, unique
  std::vector<SchemaId> schemas;  // sorted, unique
  friend bool operator==(const RobotType&, const RobotType&) = default;
};

struct SchemaOverride {
  std::optional<Quantity> cost;
  std::optional<Quantity> probability;
  friend bool operator==(const SchemaOverride&, const SchemaOverride&) = default;
};

struct Robot {
  std::string id;
  TypeId type = 0;
  std::optional<std::pair<double, double>> start;  // for motion planning; unused by the model
  std::optional<std::pair<double, double>> goal;
  std::map<SchemaId, SchemaOverride> overrides;
  friend bool operator==(const Robot&, const Robot&) = default;
};

// Robot ids (paper/MODEL.md "Robot ids"): not empty, no leading or trailing whitespace, and no
// control characters (U+0000-U+001F, U+007F-U+009F), line or paragraph separators (U+2028,
// U+2029) or format characters (Unicode category Cf, e.g. U+200B zero-width space, U+FEFF)
// anywhere; valid UTF-8; and none of `@ , :` (the separators of the fault and order
// flags, --kill ROBOT@WHEN, --sensor-fail ROBOT:SENSOR@WHEN, --partition R1,R2@AT, --order
// R1,R2, so every id a scenario accepts can be named on the command line). Returns what is
// wrong with `id` ("" when it is a valid id), e.g. `robot id "r1\u200b" contains U+200B, a
// format character`.
std::string robot_id_problem(std::string_view id);

// Robot id -> index for Scenario::find_robot, built on first use. Not part of a scenario's
// value: a copy starts empty and every cache compares equal. Thread-safe. A lookup is checked
// against the team it is given, so a team changed after a lookup is still answered exactly
// (ids present: O(1); an absent id costs a scan of the team).
class RobotIdCache {
 public:
  RobotIdCache() = default;
  RobotIdCache(const RobotIdCache&) noexcept {}
  RobotIdCache(RobotIdCache&&) noexcept {}
  RobotIdCache& operator=(const RobotIdCache& other) noexcept;
  RobotIdCache& operator=(RobotIdCache&& other) noexcept;
  ~RobotIdCache() = default;
  friend bool operator==(const RobotIdCache&, const RobotIdCache&) { return true; }

  // Index of the first robot of `team` with this id, or -1.
  RobotIdx find(const std::vector<Robot>& team, const std::string& id) const;

 private:
  void clear() noexcept;
  void rebuild(const std::vector<Robot>& team) const;  // with mutex_ held

  mutable std::mutex mutex_;
  mutable std::unordered_map<std::string, RobotIdx> index_;
  mutable std::size_t built_for_ = 0;  // team size the index was built from
  mutable bool built_ = false;
};

// Every duration a user can type (scenario timeouts, method parameters, fault times) is at most
// kMaxSeconds (~11.6 days of virtual time); a timeout is at least kMinTimeout: below it a timer
// rounds to no time at all on the simulator's microsecond clock (and the method refuses it).
inline constexpr double kMaxSeconds = 1e6;
inline constexpr double kMinTimeout = 1e-3;

struct Timeouts {
  double reply = 0.75;           // Table III: finite waiting time t for replies
  double request_window = 10.0;  // Table III: repeat requests for this long, then report failure
  double confirmation = 4.0;     // Table III: a helper waits this long for a confirmation
  friend bool operator==(const Timeouts&, const Timeouts&) = default;
};

struct Parameters {
  double w = 0.5;                         // Eq. 2 weight of probability against cost
  int max_to_help = 2;                    // k: distinct receivers per provider
  std::optional<int> max_coalition_size;  // nullopt = unlimited
  double coalition_penalty = 0.0;         // lambda per extra coalition member
  Timeouts timeouts;
  friend bool operator==(const Parameters&, const Parameters&) = default;
};

struct Levels {
  std::map<std::string, double> cost;
  std::map<std::string, double> probability;
  // The documented default mapping (DESIGN §3), used when a scenario gives no "levels".
  static Levels defaults();
  friend bool operator==(const Levels&, const Levels&) = default;
};

struct Scenario {
  std::string name;
  Levels levels = Levels::defaults();
  std::vector<InformationType> information;
  std::vector<std::string> sensors;  // every sensor name used by a schema or a robot type
  std::vector<Schema> schemas;
  std::vector<RobotType> robot_types;
  std::vector<Robot> team;
  std::vector<SchemaId> task;  // motor schemas every robot must run
  Parameters parameters;
  // The optional "world" section (map, motion and sensing options, core/world_spec.hpp) and
  // "faults" section (core/fault_schedule.hpp), read and checked when the scenario is loaded, so
  // that a scenario `validate` accepts is one every command can run.
  WorldSection world;
  std::optional<FaultSchedule> faults;
  RobotIdCache robot_ids;  // find_robot's index; not part of the value

  // Lookups by name; -1 when absent.
  InfoId find_information(const std::string& name) const;
  SensorId find_sensor(const std::string& name) const;
  SchemaId find_schema(const std::string& name) const;
  TypeId find_type(const std::string& name) const;
  RobotIdx find_robot(const std::string& id) const;  // hash lookup (robot_ids)

  // Effective cost / probability of schema s on robot r (per-robot overrides applied).
  double cost(RobotIdx r, SchemaId s) const;
  double probability(RobotIdx r, SchemaId s) const;
  // True when robot r has schema s pre-programmed and all of its sensors.
  bool can_run(RobotIdx r, SchemaId s) const;

  friend bool operator==(const Scenario&, const Scenario&) = default;
};

}  // namespace asymtre::core

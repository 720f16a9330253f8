// The one validator and quality function every method's result goes through (DESIGN §2).
#pragma once

#include <string>
#include <vector>

#include "asymtre/core/solution.hpp"

namespace asymtre::core {

// Violation kinds, by the names reports and tests use.
namespace violation {
inline constexpr const char* kWrongSize = "wrong_size";                  // solution has != n robots
inline constexpr const char* kSchemaNotOnRobot = "schema_not_on_robot";  // not pre-programmed on r
inline constexpr const char* kSensorMissing = "sensor_missing";          // r lacks a schema's sensor
inline constexpr const char* kMissingInput = "missing_input";            // no input alternative satisfied
inline constexpr const char* kTaskNotCovered = "task_not_covered";       // a task MS not activated
inline constexpr const char* kCsUnavailable = "cs_unavailable";          // receiver cannot run the CS
inline constexpr const char* kBadTransfer = "bad_transfer";              // CS has no such transfer
inline constexpr const char* kNotMinimal = "not_minimal";                // feasible but not minimal
inline constexpr const char* kSelfSufficientReceives = "self_sufficient_receives";
inline constexpr const char* kUnknownProvider = "unknown_provider";
inline constexpr const char* kSelfProvider = "self_provider";
inline constexpr const char* kProviderCannotProduce = "provider_cannot_produce";
inline constexpr const char* kKExceeded = "k_exceeded";
inline constexpr const char* kCycle = "cycle";
inline constexpr const char* kCoalitionTooLarge = "coalition_too_large";
}  // namespace violation

struct Violation {
  std::string kind;
  RobotIdx robot = kNoRobot;
  std::string message;
};

struct Evaluation {
  bool valid = false;
  std::vector<Violation> violations;
  bool success = false;               // every robot solved (and valid)
  int solved = 0;                     // robots with a solution
  double quality = 0.0;               // team quality Q (0 when invalid)
  std::vector<double> robot_quality;  // Q_r
  std::vector<int> coalition;         // coalition index of each robot
  std::vector<int> coalition_size;    // size of each coalition
};

Evaluation evaluate(const Problem& problem, const TeamSolution& solution);

// "More robots solved first, then higher Q" (DESIGN §2); invalid solutions rank below valid
// ones. Qualities within kQualityTolerance are equal.
inline constexpr double kQualityTolerance = 1e-9;
int compare(const Evaluation& a, const Evaluation& b);  // >0: a better, <0: b better, 0: equal
inline bool better(const Evaluation& a, const Evaluation& b) { return compare(a, b) > 0; }

}  // namespace asymtre::core

#include "asymtre/core/builtin_scenarios.hpp"

namespace asymtre::core {

// Keep in sync with experiments/scenarios/transport_simple.json (builtin test compares them).
const std::string& transport_simple_json() {
  static const std::string text = R"json({
  "name": "transport-simple",
  "levels": {
    "cost": {"none": 0, "low": 1, "medium": 2, "high": 3},
    "probability": {"none": 1.0, "low": 0.5, "medium": 0.7, "high": 0.9}
  },
  "information": {
    "F1": {"description": "own global position"},
    "F2": {"description": "global position of another robot", "relational": true},
    "F3": {"description": "relative position of another robot", "relational": true},
    "F4": {"description": "goal position"},
    "F5": {"description": "motor commands"}
  },
  "schemas": {
    "PS1": {"kind": "PS", "sensors": ["laser"], "inputs": [[]], "outputs": ["F1"], "cost": "high", "probability": "high"},
    "PS2": {"kind": "PS", "sensors": [], "inputs": [[]], "outputs": ["F4"], "cost": "none", "probability": "none"},
    "PS3": {"kind": "PS", "sensors": ["camera"], "inputs": [[]], "outputs": ["F3"], "cost": "medium", "probability": "medium"},
    "PS4": {"kind": "PS", "sensors": ["camera"], "inputs": [["F2", "F3"]], "outputs": ["F1"], "cost": "medium", "probability": "medium"},
    "PS5": {"kind": "PS", "sensors": ["camera"], "inputs": [["F1", "F3"]], "outputs": ["F2"], "cost": "medium", "probability": "medium"},
    "CS1": {"kind": "CS", "sensors": ["comm"], "transfers": {"F1": "F2", "F2": "F1"}, "cost": "low", "probability": "high"},
    "MS1": {"kind": "MS", "sensors": [], "inputs": [["F1", "F4"]], "outputs": ["F5"], "cost": "none", "probability": "high"}
  },
  "robot_types": {
    "I": {"sensors": ["laser", "comm"], "schemas": ["PS1", "PS2", "CS1", "MS1"]},
    "II": {"sensors": ["comm"], "schemas": ["PS2", "CS1", "MS1"]},
    "III": {"sensors": ["camera", "comm"], "schemas": ["PS2", "PS3", "PS4", "PS5", "CS1", "MS1"]},
    "IV": {"sensors": ["laser", "camera", "comm"], "schemas": ["PS1", "PS2", "PS3", "PS4", "PS5", "CS1", "MS1"]}
  },
  "team": [
    {"id": "r1", "type": "I", "start": [1, 1], "goal": [9, 9]},
    {"id": "r2", "type": "II", "start": [1, 5], "goal": [9, 5]},
    {"id": "r3", "type": "II", "start": [1, 9], "goal": [9, 1]},
    {"id": "r4", "type": "III", "start": [5, 1], "goal": [5, 9]},
    {"id": "r5", "type": "IV", "start": [3, 3], "goal": [7, 7]}
  ],
  "task": ["MS1"],
  "parameters": {
    "w": 0.5,
    "max_to_help": 2,
    "max_coalition_size": null,
    "coalition_penalty": 0.05,
    "timeouts": {"reply": 0.75, "request_window": 10.0, "confirmation": 4.0}
  }
}
)json";
  return text;
}

const std::string& tracking_json() {
  static const std::string text = R"json({
  "name": "tracking",
  "information": {
    "P": {"description": "own global position"},
    "G": {"description": "global position of another robot", "relational": true},
    "R": {"description": "relative position of another robot", "relational": true},
    "T": {"description": "target position relative to the robot"},
    "W": {"description": "target global position"},
    "M": {"description": "follow commands"},
    "D": {"description": "target reports"}
  },
  "schemas": {
    "PSlaser": {"kind": "PS", "sensors": ["laser"], "inputs": [[]], "outputs": ["P"], "cost": "high", "probability": "high"},
    "PSgps": {"kind": "PS", "sensors": ["gps"], "inputs": [[]], "outputs": ["P"], "cost": "medium", "probability": "medium"},
    "PSseeT": {"kind": "PS", "sensors": ["camera"], "inputs": [[]], "outputs": ["T"], "cost": "medium", "probability": "medium"},
    "PSseeR": {"kind": "PS", "sensors": ["camera"], "inputs": [[]], "outputs": ["R"], "cost": "medium", "probability": "medium"},
    "PSlocal": {"kind": "PS", "sensors": ["camera"], "inputs": [["G", "R"]], "outputs": ["P"], "cost": "medium", "probability": "medium"},
    "PSguide": {"kind": "PS", "sensors": ["camera"], "inputs": [["P", "R"]], "outputs": ["G"], "cost": "medium", "probability": "medium"},
    "PSworld": {"kind": "PS", "sensors": [], "inputs": [["P", "T"]], "outputs": ["W"], "cost": "low", "probability": "high"},
    "PSrel": {"kind": "PS", "sensors": [], "inputs": [["P", "W"]], "outputs": ["T"], "cost": "low", "probability": "medium"},
    "CSpos": {"kind": "CS", "sensors": ["comm"], "transfers": {"P": "G", "G": "P"}, "cost": "low", "probability": "high"},
    "CStarget": {"kind": "CS", "sensors": ["comm"], "transfers": {"W": "W"}, "cost": "low", "probability": "high"},
    "MSfollow": {"kind": "MS", "sensors": [], "inputs": [["T"], ["P", "W"]], "outputs": ["M"], "cost": "none", "probability": "high"},
    "MSreport": {"kind": "MS", "sensors": ["comm"], "inputs": [["W"]], "outputs": ["D"], "cost": "low", "probability": "high"}
  },
  "robot_types": {
    "scout": {"sensors": ["laser", "camera", "comm"],
              "schemas": ["PSlaser", "PSseeT", "PSseeR", "PSlocal", "PSguide", "PSworld", "PSrel", "CSpos", "CStarget", "MSfollow", "MSreport"]},
    "tracker": {"sensors": ["gps", "camera", "comm"], "schemas": ["PSgps", "PSseeT", "PSworld", "PSrel", "CSpos", "CStarget", "MSfollow", "MSreport"]},
    "blind": {"sensors": ["gps", "comm"], "schemas": ["PSgps", "PSworld", "PSrel", "CSpos", "CStarget", "MSfollow", "MSreport"]},
    "eye": {"sensors": ["camera", "comm"],
            "schemas": ["PSseeT", "PSseeR", "PSlocal", "PSguide", "PSworld", "PSrel", "CSpos", "CStarget", "MSfollow", "MSreport"]},
    "bare": {"sensors": ["comm"], "schemas": ["PSworld", "PSrel", "CSpos", "CStarget", "MSfollow", "MSreport"]}
  },
  "team": [
    {"id": "r1", "type": "scout", "start": [1, 1], "goal": [9, 9]},
    {"id": "r2", "type": "tracker", "start": [1, 9], "goal": [9, 1]},
    {"id": "r3", "type": "blind", "start": [5, 1], "goal": [5, 9]},
    {"id": "r4", "type": "eye", "start": [1, 5], "goal": [9, 5]},
    {"id": "r5", "type": "bare", "start": [3, 3], "goal": [7, 7]},
    {"id": "r6", "type": "eye", "start": [7, 3], "goal": [3, 7]}
  ],
  "task": ["MSfollow", "MSreport"],
  "parameters": {
    "w": 0.5,
    "max_to_help": 2,
    "max_coalition_size": 3,
    "coalition_penalty": 0.05,
    "timeouts": {"reply": 0.75, "request_window": 10.0, "confirmation": 4.0}
  }
}
)json";
  return text;
}

}  // namespace asymtre::core

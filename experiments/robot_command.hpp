// `asymtre-robot`: one robot of a team in this process, on the DDS runtime (distributed/
// dds_runtime.hpp), running one protocol's agent built from its own knowledge only; at the end
// it writes its report (robot_report.hpp) durably and exits. The central methods' base station
// is robot 0, as in the simulator (CentralOptions::base): it runs in robot 0's process, so a
// team is always n processes. Exit 0 when the robot ran to its end (team idle or deadline),
// 2 for bad arguments or input (naming the flag or file), 3 for an internal error.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace asymtre::experiments {

// The protocols a robot process can run (compare's method ids).
const std::vector<std::string>& robot_methods();
std::string robot_method_list();  // "asymtre-d, central, ..." for messages

struct RobotCommandOptions {
  std::string scenario;  // --scenario FILE (or builtin:NAME)
  std::string robot;     // --robot ID: the scenario's robot id, or its index
  int run = 0;           // --run K: the run id, the DDS domain id, [0, 232]
  std::string method = "asymtre-d";
  std::string out;                  // --out FILE: the JSON report
  std::uint64_t seed = 1;           // --seed
  std::uint32_t team_key = 0;       // --team-key: the team's DDS partition, [0, 2^32-1]
  double deadline = 120.0;          // --deadline SEC: real seconds, [1, 3600]
  double clock_rate = 1.0;          // --clock-rate R: agent seconds per real second, [0.1, 20]
  double discovery_timeout = 10.0;  // --discovery-timeout SEC, [0.5, 600]
  double lease = 1.0;               // --lease SEC: liveliness lease, [0.1, 60]
  bool reliable = false;            // --reliable yes|no: negotiation frames on reliable DDS QoS
  std::vector<std::string> params;  // --param KEY=VALUE (repeatable): the method's parameters
};

// Parses the arguments (argv[0] is the program). Throws core::InputError naming the flag;
// returns false (after printing usage to `out`) for --help.
bool parse_robot_args(int argc, const char* const* argv, RobotCommandOptions& options, std::ostream& out);

// Runs the robot; its report goes to options.out. Throws core::InputError for bad input.
int run_robot(const RobotCommandOptions& options, std::ostream& err);

// The whole program: parse, run, map errors to exit codes.
int robot_main(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace asymtre::experiments

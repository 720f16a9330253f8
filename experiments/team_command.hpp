// `asymtre team run SCENARIO`: the team as real processes. For each method and transport:
//   dds  launches one asymtre-robot process per robot on this machine (a process group, reaped;
//        none outlives the command, on failure, timeout or Ctrl-C), or with --print-commands
//        prints their command lines to run elsewhere; reads back their reports, assembles the
//        team solution from their beliefs with the simulator's function (compare::judge_team)
//        and has core judge it;
//   sim  runs the same method on the simulator (compare::run_method) for the report beside it.
// Reports per run: valid, solved, quality, the coalitions, time to the team solution (wall and
// agent seconds for dds, virtual seconds for sim), messages, payload bytes.
// Exit: 0 every run valid, 1 a run invalid or a robot process failed, 2 bad input, 130 interrupted.
#pragma once

#include <memory>
#include <ostream>
#include <string>

namespace CLI {
class App;
}

namespace asymtre::experiments {

struct TeamCommand;

// Adds `team` (with its subcommand `run`) to `app`.
std::shared_ptr<TeamCommand> add_team_command(CLI::App& app);

// Runs it when parsed (its exit code), else -1. Throws core::InputError for bad input.
int run_team_command(const TeamCommand& command, std::ostream& out, std::ostream& err);

}  // namespace asymtre::experiments

// `asymtre experiment SPEC --out DIR`, `asymtre merge --out DIR SHARD_DIR...` and
// `asymtre report DIR...`: the subcommands of experiment specs (experiment_spec.hpp), their
// runner (experiment_runner.hpp) and reports (experiment_report.hpp). cli.cpp only registers them.
#pragma once

#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace asymtre::experiments {

struct ExperimentCommands;

// Adds the three subcommands to `app`; the returned object holds their parsed options.
std::shared_ptr<ExperimentCommands> add_experiment_commands(CLI::App& app);

// Runs whichever of them was parsed: its exit code, or -1 when none was. Throws
// core::InputError for bad input (the CLI's exit 2).
int run_experiment_commands(const ExperimentCommands& commands, const std::string& command_line, std::ostream& out, std::ostream& err);

const std::vector<std::string>& experiment_command_names();  // experiment, merge, report

}  // namespace asymtre::experiments

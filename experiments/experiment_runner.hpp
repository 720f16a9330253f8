// Runs an experiment spec: every trial (point x method x seed) through compare::run_method with
// the same compare::Trial for every method of a point and seed (DESIGN §4a), on all cores.
//
// Determinism: a trial's row depends only on the spec and its index (its seed, team, start
// order and network are drawn from streams derived from the trial seed), never on the thread
// that ran it or on the order trials finished in; rows are sorted by index before a report is
// made, so 1 thread and 8 threads give the same report (wall-clock fields, kept under "timing",
// excepted).
//
// Resumable: each finished trial is appended as one JSON line to DIR/trials.jsonl (sharded:
// DIR/trials.I-of-N.jsonl) and flushed; a rerun with the same spec skips the trials found there.
// A DIR holding another spec's results is refused.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/experiments/experiment_spec.hpp"

namespace asymtre::experiments {

struct RunOptions {
  std::string out_dir;
  int threads = 0;        // 0: every core (std::thread::hardware_concurrency)
  int shard = 0, shards = 1;
  std::string command_line;
};

struct RunOutcome {
  std::size_t total = 0;       // trials of this shard
  std::size_t resumed = 0;     // found finished in DIR
  std::size_t ran = 0;
  double seconds = 0.0;        // wall time of this run (pooled: from the pool's start to the member's last trial)
  bool report_written = false;
};

// FNV-1a of the spec as written and the loaded base scenario: the identity of a result set.
std::string spec_hash(const ExperimentSpec& spec);

// One trial's row (exposed for tests): {index, spec_hash, point, method, seed, n, status, ...,
// timing: {wall_seconds}}.
nlohmann::json run_trial_row(const ExperimentSpec& spec, std::size_t index);

// Throws core::InputError for an unusable DIR or a DIR of another spec.
RunOutcome run_experiment(const ExperimentSpec& spec, const RunOptions& options, std::ostream& err);

// Several specs (a suite's members) as one pool of `options.front().threads` threads: every
// trial of every member in one queue, largest teams first, and a member's report written (its
// figures drawn in parallel) as soon as its last trial is in, while the other threads run
// trials. One RunOptions per spec (its DIR and shard); rows as with run_experiment. `name` labels
// the progress line.
std::vector<RunOutcome> run_experiments(const std::vector<const ExperimentSpec*>& specs, const std::vector<RunOptions>& options,
                                        const std::string& name, std::ostream& err);

// Every row found in DIR's trials*.jsonl files (a truncated last line is skipped), by index.
std::vector<nlohmann::json> read_rows(const std::string& dir, const std::string& hash);

// Merges shard directories into `out`: same spec in each (else InputError naming the DIR),
// every trial present once; writes out/spec.json, out/trials.jsonl and the report.
void merge_results(const std::vector<std::string>& dirs, const std::string& out, const std::string& command_line,
                   std::ostream& err);

}  // namespace asymtre::experiments

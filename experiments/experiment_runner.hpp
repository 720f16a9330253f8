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
// DIR/trials.I-of-N.jsonl) with one write(2); a rerun with the same spec skips the trials found
// there. A DIR holding another spec's results is refused.
//
// Durable: one run per DIR (an advisory lock, durable_write.hpp DirLock; a second run
// exits 2 naming the holder's pid); free space checked before the first trial (statvfs: at
// least RunOptions::min_free_bytes, by default kFreeFloorBytes + kFreeBytesPerTrial per trial of
// the run, else exit 2 naming DIR); the first failed write stops the run (exit 2 naming the file
// and the OS error; no further trial starts). On resume a line that does not parse, lacks a
// required field (required_row_fields) or is a second, different row for a trial is set aside:
// appended to DIR/trials.rejected.jsonl as {"file", "line", "reason", "text"}, counted on stderr,
// its trial run again, and the file rewritten (temporary file and rename) with the good rows.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/compare/trial_runner.hpp"
#include "asymtre/experiments/experiment_spec.hpp"

namespace asymtre::experiments {

inline constexpr std::uint64_t kFreeFloorBytes = 1ull << 20;  // spec.json, CSVs, figures, slack
inline constexpr std::uint64_t kFreeBytesPerTrial = 4096;     // a row in trials.jsonl and report.json, a CSV line
inline constexpr const char* kRejectedFile = "trials.rejected.jsonl";

struct RunOptions {
  std::string out_dir;
  int threads = 0;  // 0: every core (std::thread::hardware_concurrency)
  int shard = 0, shards = 1;
  std::string command_line;
  std::optional<std::uint64_t> min_free_bytes = std::nullopt;  // free space DIR needs to start; default: the estimate above; 0: no check
};

struct RunOutcome {
  std::size_t total = 0;    // trials of this shard
  std::size_t resumed = 0;  // found finished in DIR
  std::size_t ran = 0;
  double seconds = 0.0;  // wall time of this run (pooled: from the pool's start to the member's last trial)
  bool report_written = false;
};

using compare::required_row_fields;
using compare::spec_hash;

// compare::run_trial's row as its JSONL line (compare/trial_row.hpp).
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

struct ScannedRow {
  nlohmann::json row;
  std::filesystem::path file;
  std::size_t line = 0;
  std::string text;  // the line as read
};
struct RejectedLine {
  std::filesystem::path file;
  std::size_t line = 0;
  std::string text, reason;
};
struct RowScan {
  std::vector<ScannedRow> rows;                  // good rows, by index, one per trial
  std::vector<RejectedLine> rejected;            // in file and line order
  std::set<std::filesystem::path> unterminated;  // files whose last line has no newline
};

// Every line of DIR's trials*.jsonl files (trials.rejected.jsonl excepted) for a spec of
// `trials` trials: the good rows and the lines set aside. A row of another spec is an InputError.
RowScan scan_rows(const std::string& dir, const std::string& hash, std::size_t trials);

// The good rows of scan_rows, by index.
std::vector<nlohmann::json> read_rows(const std::string& dir, const std::string& hash, std::size_t trials);

// Merges shard directories into `out`: same spec in each (else InputError naming the DIR),
// every trial present (two different rows for one trial: InputError naming both files; identical
// duplicates are fine); writes out/spec.json, out/trials.jsonl and the report under out's lock.
void merge_results(const std::vector<std::string>& dirs, const std::string& out, const std::string& command_line, std::ostream& err);

}  // namespace asymtre::experiments

// Reports of experiment runs: per-point aggregates (mean, std, 95 % Student-t CI over the seeds
// of one point — one point = one combination of swept values and one method, never pooled
// across an axis), the JSON report (schema version, provenance, rows, aggregates), CSV exports,
// gnuplot figures (SVG and PNG), and paper/REPORT.md from one or more result directories.
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/experiments/experiment_spec.hpp"

namespace asymtre::experiments {

inline constexpr int kExperimentReportSchema = 1;

// {commit, version, command, machine: {hostname, cores, os}, spec_hash, seeds, ...}.
nlohmann::json provenance(const ExperimentSpec& spec, const std::string& command_line);

// [{point: {axis: value}, method, trials, metrics: {name: {n, mean, stddev, ci95, ci95_lo, ci95_hi, min,
//   max}}, timing: {the wall-clock metrics, alike}}] in (point, method) order; rows with a null
// metric do not count for it.
nlohmann::json aggregate_rows(const ExperimentSpec& spec, const std::vector<nlohmann::json>& rows);

// Writes DIR/report.json, DIR/trials.csv, DIR/aggregates.csv and DIR/figures/NAME.{dat,gp,svg,png}
// (figures only when gnuplot is on PATH; said on `err` otherwise).
void write_report(const ExperimentSpec& spec, const std::vector<nlohmann::json>& rows, const std::string& dir,
                  const nlohmann::json& provenance, std::ostream& err);

// write_report in two steps, for a pool of threads: writes report.json and the CSVs now and
// returns one job per figure (its .dat/.gp files and gnuplot runs), which may run on any thread
// while `spec` lives.
std::vector<std::function<void()>> write_report_data(const ExperimentSpec& spec, const std::vector<nlohmann::json>& rows,
                                                     const std::string& dir, const nlohmann::json& provenance, std::ostream& err);

// paper/REPORT.md from result directories (each an experiment directory with report.json, or a
// directory of them); figures are copied next to the Markdown file (FIGDIR = OUTPUT's folder /
// figures). Throws core::InputError when a directory holds no report.
void write_paper_report(const std::vector<std::string>& dirs, const std::string& output, std::ostream& err);

}  // namespace asymtre::experiments

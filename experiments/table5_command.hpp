// `asymtre table5`: the paper's Table V measured through the one trial runner. The default run is
// the suite experiments/table5.json (its three member specs are compiled into the binary):
//   table5_protocols   every robot protocol x n x fault, 10 seeds (start offsets, jitter and
//                      start order drawn per seed), the reference optimum per team for the gap;
//   table5_complexity  the searches' operations against n (first solution, branch and bound,
//                      exhaustive orderings within a stated budget);
//   table5_m           operations against m (potential solutions per robot) at n = 20.
// Results go to DIR/<member> as for `asymtre experiment` (resumable, durable); the Markdown table
// is made from the rows (render_table5) at one stated n, and the JSON report carries every n.
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/experiments/experiment_spec.hpp"

namespace asymtre::experiments {

struct Table5CommandOptions {
  std::optional<int> n_min, n_max, n_step;  // override the specs' n axis (multiples of 5)
  std::vector<std::uint64_t> seeds;         // override the seeds of table5_protocols and table5_variants (default: 1..10)
  int threads = 2;
  std::optional<std::int64_t> exact_budget;  // reference and exact node budget (default 2000000)
  bool heterogeneous = false;                // random teams of the paper's types, a new team per seed
  std::optional<int> report_n;               // the n the Markdown table states (default 20, else the largest swept n below it)
  std::string out_dir = "results/table5";
  std::string output = "results/table5.json";  // "-" = no file
  bool json = false;                           // print the report instead of the Markdown table
  std::string command_line;
};

// The member specs' JSON as compiled in (experiments/table5_*.json), in suite order.
const std::vector<std::pair<std::string, std::string>>& table5_spec_texts();

// The three specs with the options' overrides applied. Throws core::InputError naming the flag.
std::vector<ExperimentSpec> table5_specs(const Table5CommandOptions& options);

struct Table5Report {
  std::string markdown;
  nlohmann::json json;
};
// Table V from the rows of the three specs (table5_specs order), stated at n = report_n.
Table5Report render_table5(const std::vector<ExperimentSpec>& specs, const std::vector<std::vector<nlohmann::json>>& rows,
                           std::optional<int> report_n);

// Throws core::InputError naming the flag for bad options or an unwritable output.
int run_table5_command(const Table5CommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace asymtre::experiments

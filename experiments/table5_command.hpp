// `asymtre table5`: measures the paper's Table V (compare/table5.hpp), prints the Markdown
// table on stdout and writes the JSON report (default results/table5.json).
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace asymtre::experiments {

struct Table5CommandOptions {
  int n_min = 5, n_max = 50, n_step = 5;
  std::vector<std::uint64_t> seeds{1, 2, 3};
  int threads = 2;
  std::int64_t exact_budget = 2'000'000;
  bool heterogeneous = false;  // random teams of the paper's types with jitter (compare/table5.hpp)
  std::string output = "results/table5.json";  // "-" = no file
  bool json = false;                           // print the report instead of the Markdown table
  std::string command_line;
};

// Throws core::InputError naming the flag for bad options or an unwritable output.
int run_table5_command(const Table5CommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace asymtre::experiments

#include "asymtre/experiments/table5_command.hpp"

#include <filesystem>
#include <optional>

#include "asymtre/compare/table5.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/experiments/durable_write.hpp"
#include "asymtre/experiments/progress.hpp"

#ifndef ASYMTRE_VERSION
#define ASYMTRE_VERSION "unknown"
#endif

namespace asymtre::experiments {

int run_table5_command(const Table5CommandOptions& o, std::ostream& out, std::ostream& err) {
  compare::Table5Options t;
  t.n_min = o.n_min;
  t.n_max = o.n_max;
  t.n_step = o.n_step;
  t.seeds = o.seeds;
  t.threads = o.threads;
  t.exact_node_budget = o.exact_budget;
  t.heterogeneous = o.heterogeneous;
  if (auto e = t.validate(); !e.empty()) throw core::InputError(e);
  std::optional<Progress> progress;
  t.progress = [&](std::size_t done, std::size_t total) {
    if (!progress) progress.emplace(err, "asymtre table5", total);
    progress->set(done, total);
  };
  compare::Provenance prov;
  prov.git_commit = compare::git_commit(ASYMTRE_SOURCE_DIR);
  prov.version = ASYMTRE_VERSION;
  prov.command = o.command_line;
  const compare::Table5Result r = compare::run_table5(t, prov);
  if (!o.output.empty() && o.output != "-") {
    const std::filesystem::path path(o.output);
    std::error_code ec;
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
    write_file_durably(path, r.report.dump(2) + "\n", "--output");
    err << "table5: " << r.harness.rows.size() << " trials written to " << o.output << "\n";
  }
  if (o.json) out << r.report.dump(2) << "\n";
  else out << r.markdown;
  return 0;
}

}  // namespace asymtre::experiments

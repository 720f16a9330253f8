#include "asymtre/experiments/experiment_command.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>

#include "asymtre/core/scenario_io.hpp"
#include "asymtre/experiments/experiment_report.hpp"
#include "asymtre/experiments/experiment_runner.hpp"
#include "asymtre/experiments/experiment_spec.hpp"

namespace asymtre::experiments {

struct ExperimentCommands {
  CLI::App* experiment = nullptr;
  CLI::App* merge = nullptr;
  CLI::App* report = nullptr;
  std::string spec, out, shard;
  int threads = 0;
  std::optional<std::uint64_t> min_free_mib;
  std::vector<std::string> dirs;
  std::string merge_out, report_out = "paper/REPORT.md";
};

const std::vector<std::string>& experiment_command_names() {
  static const std::vector<std::string> names{"experiment", "merge", "report"};
  return names;
}

std::shared_ptr<ExperimentCommands> add_experiment_commands(CLI::App& app) {
  auto c = std::make_shared<ExperimentCommands>();
  c->experiment = app.add_subcommand(
      "experiment",
      "Run an experiment spec (experiments/*.json; a suite such as experiments/reproduce_all.json runs each member into DIR/NAME): "
      "trials in parallel, resumable, results and report in DIR");
  c->experiment->add_option("spec", c->spec, "Experiment spec JSON file")->required();
  c->experiment->add_option("--out", c->out, "Result directory (created; a rerun resumes the trials found there)")->required();
  c->experiment->add_option("--threads", c->threads, "Trials in parallel, in [1, 256] (default: every core; results do not depend on it)")
      ->check(CLI::Range(1, 256));
  c->experiment->add_option("--shard", c->shard, "Run only shard I of N (trials with index % N == I), written to DIR/trials.I-of-N.jsonl");
  c->experiment
      ->add_option("--min-free-mib", c->min_free_mib,
                   "Refuse to start (exit 2) when DIR has less free space, MiB in [0, 1048576] (default: 1 MiB + 4 KiB per "
                   "trial; 0: no check)")
      ->check(CLI::Range(std::uint64_t{0}, std::uint64_t{1} << 20));
  c->experiment->footer(
      "Every trial is bounded by its method's budgets (simulations: budget_ms 60 s, max_events 1e8; search/exact: budget_ms 10 s).\n"
      "Files in DIR: spec.json, trials.jsonl (one row per finished trial), report.json, trials.csv, aggregates.csv, figures/;\n"
      "trials.rejected.jsonl (lines of trials.jsonl set aside on resume: torn, or lacking a field; their trials run again);\n"
      ".asymtre.lock (one run per DIR: a second exits 2 naming the first's pid). Every file but trials.jsonl is written to a\n"
      "temporary file and renamed; a failed write (a full disk) stops the run with exit 2 naming the file.");
  c->merge = app.add_subcommand("merge", "Combine the shard directories of one spec into one result directory and write its report");
  c->merge->add_option("dirs", c->dirs, "Shard result directories")->required();
  c->merge->add_option("--out", c->merge_out, "Merged result directory")->required();
  c->report = app.add_subcommand("report", "Write the reproduction report (Markdown with figures) from result directories");
  c->report->add_option("dirs", c->dirs, "Result directories (an experiment's DIR, or a suite's DIR holding several)")->required();
  c->report->add_option("-o,--output", c->report_out,
                        "Markdown file (default paper/REPORT.md; figures are copied to its folder's figures/)");
  return c;
}

namespace {

std::pair<int, int> parse_shard(const std::string& s) {
  const auto slash = s.find('/');
  auto bad = [&] { throw core::InputError("--shard: \"" + s + "\" must be I/N with 0 <= I < N <= 100000"); };
  if (slash == std::string::npos || slash == 0 || slash + 1 == s.size()) bad();
  const std::string a = s.substr(0, slash), b = s.substr(slash + 1);
  if (a.size() > 6 || b.size() > 6 || a.find_first_not_of("0123456789") != std::string::npos ||
      b.find_first_not_of("0123456789") != std::string::npos)
    bad();
  const int i = std::stoi(a), n = std::stoi(b);
  if (n < 1 || n > 100000 || i >= n) bad();
  return {i, n};
}

}  // namespace

int run_experiment_commands(const ExperimentCommands& c, const std::string& command_line, std::ostream& out, std::ostream& err) {
  if (c.experiment->parsed()) {
    RunOptions o;
    o.out_dir = c.out;
    o.threads = c.threads;
    o.command_line = command_line;
    if (c.min_free_mib) o.min_free_bytes = *c.min_free_mib << 20;
    if (!c.shard.empty()) std::tie(o.shard, o.shards) = parse_shard(c.shard);
    const nlohmann::json j = load_spec_json(c.spec);
    std::vector<std::string> specs{c.spec};
    const bool suite = is_suite(j);
    if (suite) specs = suite_members(j, c.spec);
    std::vector<ExperimentSpec> parsed;
    for (const auto& s : specs) parsed.push_back(load_experiment_spec(s));  // every member checked before any runs
    for (std::size_t a = 0; a < parsed.size(); ++a)
      for (std::size_t b = 0; b < a; ++b)
        if (suite && parsed[a].name == parsed[b].name)
          throw core::InputError(c.spec + ": suite: " + specs[b] + " and " + specs[a] + " are both named \"" + parsed[a].name +
                                 "\" (their results would share " + (std::filesystem::path(c.out) / parsed[a].name).string() + ")");
    std::vector<const ExperimentSpec*> members;
    std::vector<RunOptions> options;
    for (const auto& s : parsed) {
      members.push_back(&s);
      options.push_back(o);
      if (suite) options.back().out_dir = (std::filesystem::path(c.out) / s.name).string();
    }
    // A suite's members share one pool, so one member's tail overlaps the next one's trials.
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<RunOutcome> done =
        run_experiments(members, options, suite ? j.value("name", std::string("suite")) : parsed.front().name, err);
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (std::size_t k = 0; k < parsed.size(); ++k)
      out << parsed[k].name << ": " << done[k].total << " trials (" << done[k].resumed << " resumed, " << done[k].ran << " run), done at "
          << done[k].seconds << " s -> " << options[k].out_dir << "\n";
    if (suite) out << "suite: " << parsed.size() << " experiments in " << total << " s\n";
    return 0;
  }
  if (c.merge->parsed()) {
    merge_results(c.dirs, c.merge_out, command_line, err);
    out << "merged " << c.dirs.size() << " directories -> " << c.merge_out << "\n";
    return 0;
  }
  if (c.report->parsed()) {
    write_paper_report(c.dirs, c.report_out, err);
    out << "report -> " << c.report_out << "\n";
    return 0;
  }
  return -1;
}

}  // namespace asymtre::experiments

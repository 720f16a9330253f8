#include "asymtre/experiments/experiment_runner.hpp"

#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <set>
#include <sstream>
#include <thread>

#include "asymtre/compare/method.hpp"
#include "asymtre/compare/trial_runner.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/random.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/faults.hpp"
#include "asymtre/distributed/network.hpp"
#include "asymtre/distributed/trace.hpp"
#include "asymtre/experiments/durable_write.hpp"
#include "asymtre/experiments/experiment_report.hpp"
#include "asymtre/experiments/progress.hpp"

#ifndef ASYMTRE_VERSION
#define ASYMTRE_VERSION "unknown"
#endif
#ifndef ASYMTRE_SOURCE_DIR
#define ASYMTRE_SOURCE_DIR ""
#endif

namespace asymtre::experiments {

namespace fs = std::filesystem;
using nlohmann::json;

json run_trial_row(const ExperimentSpec& spec, std::size_t index) { return compare::run_trial(spec, index).to_json(); }

namespace {

// What a row says, without its wall-clock figures: two runs of one trial agree on it.
json row_result(const json& row) {
  json r = row;
  r.erase("timing");
  return r;
}

}  // namespace

RowScan scan_rows(const std::string& dir, const std::string& hash, std::size_t trials) {
  RowScan scan;
  std::map<std::size_t, std::size_t> by_index;  // index -> scan.rows position
  std::error_code ec;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("trials", 0) == 0 && e.path().extension() == ".jsonl" && name != kRejectedFile) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::string line;
    std::size_t lineno = 0;
    while (std::getline(in, line)) {
      ++lineno;
      if (line.empty()) continue;
      auto reject = [&](std::string why) { scan.rejected.push_back({f, lineno, std::move(line), std::move(why)}); };
      if (in.eof()) scan.unterminated.insert(f);  // the last line has no newline: cut by an interruption
      json row = json::parse(line, nullptr, false);
      if (row.is_discarded() || !row.is_object()) {
        reject("not a JSON object (a torn or damaged line)");
        continue;
      }
      if (row.contains("spec_hash") && row["spec_hash"] != hash)
        throw core::InputError(f.string() + ": line " + std::to_string(lineno) + ": a trial of another spec (spec_hash " +
                               row["spec_hash"].dump() + ", this spec " + hash + "); use another --out directory");
      std::string missing;
      for (const auto& k : required_row_fields())
        if (!row.contains(k)) missing += (missing.empty() ? "" : ", ") + k;
      if (!missing.empty()) {
        reject("missing " + missing);
        continue;
      }
      if (!row["index"].is_number_unsigned() || row["index"].get<std::size_t>() >= trials) {
        reject("index " + row["index"].dump() + " is not a trial of this spec (0 to " + std::to_string(trials) + " - 1)");
        continue;
      }
      const std::size_t index = row["index"].get<std::size_t>();
      if (const auto it = by_index.find(index); it != by_index.end()) {
        if (row_result(scan.rows[it->second].row) != row_result(row))
          reject("a second, different row for trial " + std::to_string(index) + " (the first: " + scan.rows[it->second].file.string() +
                 " line " + std::to_string(scan.rows[it->second].line) + ")");
        continue;  // an identical duplicate (a trial run twice) is dropped
      }
      by_index.emplace(index, scan.rows.size());
      scan.rows.push_back({std::move(row), f, lineno, std::move(line)});
    }
  }
  std::sort(scan.rows.begin(), scan.rows.end(),
            [](const ScannedRow& a, const ScannedRow& b) { return a.row["index"].get<std::size_t>() < b.row["index"].get<std::size_t>(); });
  return scan;
}

std::vector<json> read_rows(const std::string& dir, const std::string& hash, std::size_t trials) {
  std::vector<json> out;
  for (auto& r : scan_rows(dir, hash, trials).rows) out.push_back(std::move(r.row));
  return out;
}

namespace {

void write_text(const fs::path& path, const std::string& text) { write_file_durably(path, text, "--out"); }

void prepare_dir(const std::string& dir, const std::string& what) {
  if (dir.empty()) throw core::InputError(what + ": empty directory name");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw core::InputError(what + ": " + dir + ": cannot create the directory");
}

json spec_record(const ExperimentSpec& spec) {
  return {{"schema", kExperimentSchema}, {"spec_hash", spec_hash(spec)}, {"source", spec.source}, {"spec", spec.raw}};
}

}  // namespace

namespace {

// Relative cost of a trial, for the order trials are handed out in: the largest teams first
// (a simulated negotiation grows at least with n^2 messages), so the last trials of a run are
// small ones and the threads finish together instead of one waiting on a long tail.
std::size_t trial_size(const ExperimentSpec& spec, std::size_t index) {
  const std::size_t p = index / spec.seed_slots() / spec.methods.size();
  const std::vector<json> point = spec.point(p);
  if (const json* nv = compare::axis_value(spec, point, "n")) return static_cast<std::size_t>(nv->get<std::int64_t>());
  return spec.n > 0 ? static_cast<std::size_t>(spec.n) : spec.base.team.size();
}

// One member of a pooled run: its directory, trials to run, sink and what is left of it.
struct Member {
  const ExperimentSpec* spec = nullptr;
  RunOptions options;
  std::string hash, file;
  std::optional<DirLock> lock;  // held for the whole run: one writer per DIR
  std::optional<AppendFile> sink;
  std::mutex sink_mu;
  std::size_t written = 0;  // rows in DIR (resumed and appended; guarded by sink_mu)
  std::size_t left = 0;     // trials still running or queued (guarded by the pool's mutex)
  RunOutcome outcome;
};

// Lines of a scan that are no row of this spec are moved out of the way: appended to
// DIR/trials.rejected.jsonl, and each file holding one (or ending without a newline) rewritten
// with its good rows, in their order, through a temporary file and rename.
void set_aside(const RowScan& scan, const fs::path& dir, const std::string& name, std::ostream& err) {
  if (scan.rejected.empty() && scan.unterminated.empty()) return;
  std::set<fs::path> files = scan.unterminated;
  if (!scan.rejected.empty()) {
    AppendFile rejected(dir / kRejectedFile, "--out");
    std::map<std::string, std::size_t> reasons;
    for (const RejectedLine& r : scan.rejected) {
      files.insert(r.file);
      const json entry = {{"file", r.file.filename().string()}, {"line", r.line}, {"reason", r.reason}, {"text", r.text}};
      rejected.append(entry.dump(-1, ' ', false, json::error_handler_t::replace) + "\n");
      ++reasons[r.reason.substr(0, r.reason.find(" ("))];
    }
    rejected.close();
    err << name << ": " << scan.rejected.size() << " line" << (scan.rejected.size() == 1 ? "" : "s") << " of " << dir.string()
        << " set aside in " << (dir / kRejectedFile).string() << " (";
    std::size_t k = 0;
    for (const auto& [why, count] : reasons) err << (k++ ? "; " : "") << count << " " << why;
    err << "); their trials run again\n";
  }
  std::map<fs::path, std::vector<const ScannedRow*>> keep;
  for (const ScannedRow& r : scan.rows) keep[r.file].push_back(&r);
  for (const fs::path& f : files) {
    auto rows = keep[f];
    std::sort(rows.begin(), rows.end(), [](const ScannedRow* a, const ScannedRow* b) { return a->line < b->line; });
    std::string text;
    for (const ScannedRow* r : rows) text += r->text + "\n";
    write_file_durably(f, text, "--out");
  }
}

void open_member(Member& m, std::vector<std::pair<std::size_t, std::size_t>>& todo, std::size_t member, std::ostream& err) {
  const ExperimentSpec& spec = *m.spec;
  const RunOptions& o = m.options;
  prepare_dir(o.out_dir, "--out");
  m.lock.emplace(o.out_dir, "--out");
  m.hash = spec_hash(spec);
  const fs::path dir(o.out_dir);
  const fs::path spec_file = dir / "spec.json";
  if (fs::exists(spec_file)) {
    const json old = json::parse(std::ifstream(spec_file), nullptr, false);
    if (old.is_discarded() || !old.contains("spec_hash") || old["spec_hash"] != m.hash)
      throw core::InputError("--out: " + o.out_dir + " holds results of another spec (" + spec_file.string() +
                             "); use another directory or remove it");
  } else {
    write_text(spec_file, spec_record(spec).dump(2) + "\n");
  }
  m.file = o.shards == 1 ? "trials.jsonl" : "trials." + std::to_string(o.shard) + "-of-" + std::to_string(o.shards) + ".jsonl";
  std::set<std::size_t> done;
  const RowScan scan = scan_rows(o.out_dir, m.hash, spec.trials());
  for (const ScannedRow& r : scan.rows) done.insert(r.row["index"].get<std::size_t>());
  set_aside(scan, dir, spec.name, err);
  for (std::size_t i = 0; i < spec.trials(); ++i) {
    if (i % static_cast<std::size_t>(o.shards) != static_cast<std::size_t>(o.shard)) continue;
    ++m.outcome.total;
    if (done.count(i)) {
      ++m.outcome.resumed;
    } else {
      todo.emplace_back(member, i);
      ++m.left;
    }
  }
  m.written = m.outcome.resumed;
  if (m.outcome.resumed)
    err << spec.name << ": " << m.outcome.resumed << " of " << m.outcome.total << " trials already in " << o.out_dir << ", resuming\n";
  m.sink.emplace(dir / m.file, "--out");
}

// What DIR must have free before the first trial (RunOptions::min_free_bytes).
std::uint64_t space_needed(const Member& m) {
  if (m.options.min_free_bytes) return *m.options.min_free_bytes;
  return kFreeFloorBytes + kFreeBytesPerTrial * m.outcome.total;
}

// Members sharing a file system need their sum there; refused before any trial runs.
void check_free_space(const std::vector<std::unique_ptr<Member>>& members) {
  std::map<unsigned long, std::pair<std::uint64_t, const Member*>> need;  // f_fsid -> (bytes, first member)
  for (const auto& m : members) {
    struct statvfs s {};
    const unsigned long id = ::statvfs(m->options.out_dir.c_str(), &s) == 0 ? s.f_fsid : 0;
    auto& [bytes, first] = need[id];
    bytes += space_needed(*m);
    if (!first) first = m.get();
  }
  for (const auto& [id, v] : need) {
    const auto [bytes, m] = v;
    const std::uint64_t free = free_bytes(m->options.out_dir);
    if (bytes == 0 || free >= bytes) continue;
    auto kib = [](std::uint64_t b) { return std::to_string((b + 1023) / 1024) + " KiB"; };
    throw WriteError("--out: " + m->options.out_dir + ": " + kib(free) + " free, this run needs about " + kib(bytes) + " (" +
                     (m->options.min_free_bytes ? "--min-free-mib"
                                                : std::to_string(kFreeFloorBytes >> 20) + " MiB + " +
                                                      std::to_string(kFreeBytesPerTrial / 1024) + " KiB per trial") +
                     "); free some space, use another directory, or lower --min-free-mib (0: no check)");
  }
}

}  // namespace

std::vector<RunOutcome> run_experiments(const std::vector<const ExperimentSpec*>& specs, const std::vector<RunOptions>& options,
                                        const std::string& name, std::ostream& err) {
  if (specs.size() != options.size()) throw std::invalid_argument("run_experiments: one RunOptions per spec");
  std::vector<std::unique_ptr<Member>> members;
  std::vector<std::pair<std::size_t, std::size_t>> todo;  // (member, trial index)
  for (std::size_t k = 0; k < specs.size(); ++k) {
    members.push_back(std::make_unique<Member>());
    members.back()->spec = specs[k];
    members.back()->options = options[k];
    open_member(*members.back(), todo, k, err);
  }
  check_free_space(members);
  // Largest first; among equal sizes the members with more trials first (their reports, the
  // largest, are then written while the others' trials run), then (member, index) order. The
  // order trials run in changes no row.
  std::vector<std::size_t> size(todo.size());
  for (std::size_t k = 0; k < todo.size(); ++k) size[k] = trial_size(*specs[todo[k].first], todo[k].second);
  std::vector<std::size_t> order(todo.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (size[a] != size[b]) return size[a] > size[b];
    return specs[todo[a].first]->trials() > specs[todo[b].first]->trials();
  });

  std::size_t total = 0, resumed = 0;
  for (const auto& m : members) {
    total += m->outcome.total;
    resumed += m->outcome.resumed;
  }
  const int requested = options.empty() ? 0 : options.front().threads;
  int threads = requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t next = 0;                    // next entry of `order` (guarded by mu)
  std::size_t running = 0;                 // trials and report jobs being run (guarded by mu)
  std::deque<std::function<void()>> jobs;  // report work, taken before trials (guarded by mu)
  bool failed = false;
  std::exception_ptr error;
  std::mutex mu;
  std::condition_variable wake;
  Progress progress(err, name, total, resumed);

  // The finisher of a member's last trial writes its report data and queues its figures, which
  // any thread then draws while the others go on with trials.
  auto finish = [&](Member& m) {
    m.sink->close();
    m.outcome.ran = m.outcome.total - m.outcome.resumed;
    m.outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (m.options.shards > 1) {
      std::lock_guard<std::mutex> lock(mu);
      err << m.spec->name << ": shard " << m.options.shard << "/" << m.options.shards << " done (" << m.outcome.total << " trials in "
          << (fs::path(m.options.out_dir) / m.file).string() << "); combine the shards with `asymtre merge --out DIR SHARD_DIR...`\n";
      return;
    }
    const std::vector<json> rows = read_rows(m.options.out_dir, m.hash, m.spec->trials());
    json prov = provenance(*m.spec, m.options.command_line);
    prov["threads"] = threads;
    prov["run_seconds"] = m.outcome.seconds;
    if (members.size() > 1) prov["pool"] = name;  // run_seconds: from the pool's start to this member's last trial
    std::ostringstream notes;
    std::vector<std::function<void()>> figures = write_report_data(*m.spec, rows, m.options.out_dir, prov, notes);
    m.outcome.report_written = true;
    std::lock_guard<std::mutex> lock(mu);
    err << notes.str();
    for (auto& f : figures) jobs.push_back(std::move(f));
    wake.notify_all();
  };

  auto work = [&] {
    std::unique_lock<std::mutex> lock(mu);
    for (;;) {
      if (failed) return;
      std::function<void()> job;
      std::size_t k = 0;
      if (!jobs.empty()) {
        job = std::move(jobs.front());
        jobs.pop_front();
      } else if (next < order.size()) {
        k = order[next++];
      } else if (running == 0) {
        wake.notify_all();
        return;  // no trial left, no report work queued and none on its way
      } else {
        wake.wait(lock);
        continue;
      }
      ++running;
      lock.unlock();
      try {
        if (job) {
          job();
          lock.lock();
        } else {
          Member& m = *members[todo[k].first];
          const std::string line = run_trial_row(*m.spec, todo[k].second).dump() + "\n";
          {
            std::lock_guard<std::mutex> sl(m.sink_mu);
            m.sink->append(line);  // a failed write throws: the pool stops, no trial starts after it
            ++m.written;
          }
          lock.lock();
          progress.tick();
          if (--m.left == 0) {
            lock.unlock();
            finish(m);
            lock.lock();
          }
        }
      } catch (...) {
        if (!lock.owns_lock()) lock.lock();
        if (!failed) error = std::current_exception();
        failed = true;
      }
      --running;
      wake.notify_all();
    }
  };
  // Members with nothing left to run (all resumed) are reported first, on this thread.
  for (auto& m : members)
    if (m->left == 0) finish(*m);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) {
    try {
      std::rethrow_exception(error);
    } catch (const WriteError& e) {
      std::string kept;
      for (const auto& m : members) {
        std::lock_guard<std::mutex> sl(m->sink_mu);
        kept += (kept.empty() ? "" : ", ") + std::to_string(m->written) + " of " + std::to_string(m->outcome.total) + " in " +
                (fs::path(m->options.out_dir) / m->file).string();
      }
      throw WriteError(std::string(e.what()) + "\n" + name + ": stopped at the first failed write; trials kept: " + kept +
                       " (a rerun with the same --out resumes)");
    } catch (const core::InputError&) {
      throw;  // bad input found while running: exit 2 as it is
    } catch (const std::exception& e) {
      throw std::runtime_error(name + ": a trial failed: " + e.what());
    }
  }
  std::vector<RunOutcome> out;
  for (const auto& m : members) out.push_back(m->outcome);
  return out;
}

RunOutcome run_experiment(const ExperimentSpec& spec, const RunOptions& o, std::ostream& err) {
  return run_experiments({&spec}, {o}, spec.name, err).front();
}

void merge_results(const std::vector<std::string>& dirs, const std::string& out, const std::string& command_line, std::ostream& err) {
  if (dirs.empty()) throw core::InputError("merge: no shard directories given");
  json record;
  for (const std::string& d : dirs) {
    const fs::path spec_file = fs::path(d) / "spec.json";
    const json r = json::parse(std::ifstream(spec_file), nullptr, false);
    if (r.is_discarded() || !r.contains("spec_hash") || !r.contains("spec") || !r.contains("source") || !r["source"].is_string())
      throw core::InputError(d + ": no readable spec.json (not an experiment directory)");
    if (record.is_null()) record = r;
    else if (r["spec_hash"] != record["spec_hash"])
      throw core::InputError(d + ": results of another spec (spec_hash " + r["spec_hash"].dump() + ", " + dirs.front() + " has " +
                             record["spec_hash"].dump() + ")");
  }
  const ExperimentSpec spec = parse_experiment_spec(record["spec"], record["source"].get<std::string>());
  if (spec_hash(spec) != record["spec_hash"])
    throw core::InputError(dirs.front() + ": spec.json does not match this build's reading of the spec (spec_hash differs)");
  // One row per trial: a trial found twice must say the same in both places (its wall-clock
  // "timing" aside), else the shards disagree and neither is taken.
  std::map<std::size_t, ScannedRow> rows;
  for (const std::string& d : dirs) {
    RowScan scan = scan_rows(d, record["spec_hash"].get<std::string>(), spec.trials());
    for (const RejectedLine& r : scan.rejected) {
      if (r.reason.rfind("a second, different row", 0) == 0)
        throw core::InputError("merge: " + r.file.string() + " line " + std::to_string(r.line) + ": " + r.reason +
                               "; remove the wrong one");
      err << "merge: " << r.file.string() << " line " << r.line << ": " << r.reason << " (not used)\n";
    }
    for (ScannedRow& row : scan.rows) {
      const std::size_t i = row.row["index"].get<std::size_t>();
      const auto it = rows.find(i);
      if (it == rows.end()) {
        rows.emplace(i, std::move(row));
      } else if (row_result(it->second.row) != row_result(row.row)) {
        throw core::InputError("merge: two different rows for trial " + std::to_string(i) + ": " + it->second.file.string() + " line " +
                               std::to_string(it->second.line) + " and " + row.file.string() + " line " + std::to_string(row.line) +
                               "; remove the wrong one");
      }
    }
  }
  std::size_t missing = 0, first_missing = 0;
  for (std::size_t i = 0; i < spec.trials(); ++i)
    if (!rows.count(i) && missing++ == 0) first_missing = i;
  if (missing)
    throw core::InputError("merge: " + std::to_string(missing) + " of " + std::to_string(spec.trials()) + " trials missing (first: index " +
                           std::to_string(first_missing) + "); run the missing shards first");
  prepare_dir(out, "--out");
  const DirLock lock(out, "--out");
  write_text(fs::path(out) / "spec.json", record.dump(2) + "\n");
  std::string lines;
  std::vector<json> all;
  for (auto& [i, r] : rows) {
    lines += r.row.dump() + "\n";
    all.push_back(std::move(r.row));
  }
  write_text(fs::path(out) / "trials.jsonl", lines);
  json prov = provenance(spec, command_line);
  prov["merged_from"] = dirs;
  write_report(spec, all, out, prov, err);
}

}  // namespace asymtre::experiments

#include "asymtre/experiments/experiment_runner.hpp"

#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <numeric>
#include <set>
#include <sstream>
#include <thread>

#include "asymtre/compare/harness.hpp"
#include "asymtre/compare/method.hpp"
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

namespace {

// Stream ids of the draws a spec adds to a trial (core::derive_seed's first path element).
constexpr std::uint64_t kTeamStream = 0x7465616d;    // "team": a random team per seed
constexpr std::uint64_t kOrderStream = 0x6f726472;   // "ordr": the asymtre-d start order

std::uint64_t fnv1a(const std::string& s, std::uint64_t h = 1469598103934665603ULL) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

// The k-th permutation of 0..n-1 in lexicographic order (the order std::next_permutation walks).
std::vector<core::RobotIdx> kth_permutation(std::size_t n, std::size_t k) {
  std::vector<core::RobotIdx> pool(n);
  std::iota(pool.begin(), pool.end(), 0);
  std::vector<std::size_t> fact(n + 1, 1);
  for (std::size_t i = 1; i <= n; ++i) fact[i] = fact[i - 1] * i;
  std::vector<core::RobotIdx> out;
  for (std::size_t i = n; i > 0; --i) {
    const std::size_t q = k / fact[i - 1];
    k %= fact[i - 1];
    out.push_back(pool[q]);
    pool.erase(pool.begin() + static_cast<std::ptrdiff_t>(q));
  }
  return out;
}

// Rank-step figures of asymtre-d from the typed trace: for every complex request round, the
// time from the request's send to the last complex reply addressed to the requester that the
// requester received (the observed delay spread v of Eq. 3).
struct ReplySpread {
  std::map<std::pair<int, std::uint32_t>, std::pair<distributed::Time, distributed::Time>> rounds;  // (robot, request) -> (sent, last reply)
  void operator()(const distributed::TraceEvent& e) {
    const auto* m = std::get_if<distributed::wire::Message>(&e.message);
    if (!m) return;
    if (e.event == distributed::TraceKind::Send) {
      if (const auto* rq = std::get_if<distributed::wire::ComplexRequest>(m)) rounds[{e.from, rq->request_id}] = {e.time, -1};
    } else if (e.event == distributed::TraceKind::Deliver) {
      if (const auto* rp = std::get_if<distributed::wire::ComplexReply>(m)) {
        if (rp->to != e.to) return;
        auto it = rounds.find({rp->to, rp->request_id});
        if (it != rounds.end()) it->second.second = std::max(it->second.second, e.time);
      }
    }
  }
  // Mean over rounds that got a reply, seconds; -1 when none.
  std::pair<double, std::size_t> mean() const {
    double sum = 0;
    std::size_t k = 0;
    for (const auto& [key, v] : rounds)
      if (v.second >= 0) {
        sum += distributed::to_seconds(v.second - v.first);
        ++k;
      }
    return {k ? sum / static_cast<double>(k) : -1.0, k};
  }
};

const json* axis_value(const ExperimentSpec& spec, const std::vector<json>& point, const std::string& name) {
  for (std::size_t i = 0; i < spec.sweep.size(); ++i)
    if (spec.sweep[i].name == name) return &point[i];
  return nullptr;
}

// The value of a team/scenario/network key at a point: the swept value, else the fixed one.
const json* setting(const ExperimentSpec& spec, const std::vector<json>& point, const std::string& name, const json& fixed) {
  if (const json* v = axis_value(spec, point, name)) return v;
  return fixed.contains(name) ? &fixed[name] : nullptr;
}

core::Scenario make_scenario(const ExperimentSpec& spec, const std::vector<json>& point, std::uint64_t seed) {
  core::Scenario s = spec.base;
  const json* nv = axis_value(spec, point, "n");
  const int n = nv ? static_cast<int>(nv->get<std::int64_t>()) : spec.n;
  const int base_n = static_cast<int>(spec.base.team.size());
  if (spec.team_kind == "copies") {
    s = core::replicate_team(spec.base, n / base_n);
  } else if (spec.team_kind == "random") {
    core::RandomTeamOptions o;
    o.n = n;
    for (const auto& [type, w] : spec.mix.items()) o.type_weights[type] = w.get<double>();
    o.seed = core::derive_seed(seed, {kTeamStream});
    const json* cj = axis_value(spec, point, "cost_jitter");
    const json* pj = axis_value(spec, point, "probability_jitter");
    o.cost_jitter = cj ? cj->get<double>() : spec.cost_jitter;
    o.probability_jitter = pj ? pj->get<double>() : spec.probability_jitter;
    s = core::random_team(spec.base, o);
  }
  core::Parameters& p = s.parameters;
  for (const std::string key : {"k", "w", "lambda", "max_coalition_size", "reply_timeout", "request_window", "confirmation_timeout"}) {
    const json* v = setting(spec, point, key, spec.parameters);
    if (!v) continue;
    if (key == "k") p.max_to_help = static_cast<int>(v->get<std::int64_t>());
    else if (key == "w") p.w = v->get<double>();
    else if (key == "lambda") p.coalition_penalty = v->get<double>();
    else if (key == "max_coalition_size") p.max_coalition_size = v->is_null() ? std::nullopt : std::optional<int>(v->get<int>());
    else if (key == "reply_timeout") p.timeouts.reply = v->get<double>();
    else if (key == "request_window") p.timeouts.request_window = v->get<double>();
    else p.timeouts.confirmation = v->get<double>();
  }
  return s;
}

distributed::NetworkOptions make_network(const ExperimentSpec& spec, const std::vector<json>& point) {
  const json* model = setting(spec, point, "model", spec.network);
  distributed::NetworkOptions net = distributed::timing_model(model ? model->get<std::string>() : "ideal");
  auto num = [&](const char* key) -> std::optional<double> {
    const json* v = setting(spec, point, key, spec.network);
    return v ? std::optional<double>(v->get<double>()) : std::nullopt;
  };
  if (auto v = num("jitter_us"); v && *v > 0) net.jitter = distributed::Jitter::uniform(static_cast<distributed::Time>(std::llround(*v)));
  if (auto v = num("loss")) net.loss_probability = *v;
  if (auto v = num("bandwidth_bps")) net.bandwidth_bps = *v;
  if (auto v = num("start_offset_max")) net.start_offset_max = distributed::seconds(*v);
  if (auto v = num("cpu_message_us")) net.cpu.per_message = static_cast<distributed::Time>(std::llround(*v));
  if (auto v = num("cpu_utility_us")) net.cpu.per_utility = static_cast<distributed::Time>(std::llround(*v));
  if (auto v = num("processing_us")) net.processing_delay = static_cast<distributed::Time>(std::llround(*v));
  return net;
}

json number_or_null(double v, bool ok) { return ok ? json(v) : json(nullptr); }

json optional_number(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

// The resilience figures of a row (experiment_spec.hpp): survivors, quality against the trial's
// fault-free twin, recovery read from the belief timeline, and the retransmission policy used.
void resilience(json& row, const compare::Method& method, const core::Problem& problem, const json& params, const compare::Trial& trial,
                const compare::Result& r) {
  const std::vector<char>& alive = r.summary.alive;
  const int survivors = alive.empty() ? problem.size() : static_cast<int>(std::count(alive.begin(), alive.end(), 1));
  row["survivors"] = survivors;
  row["survivors_solved_fraction"] = survivors > 0 ? static_cast<double>(r.evaluation.solved) / survivors : 0.0;
  row["survivors_success"] = survivors > 0 && r.evaluation.solved == survivors ? 1 : 0;
  const double loss = params.contains("loss") ? params["loss"].get<double>() : trial.network.loss_probability;
  const bool faulted = !trial.faults.empty() || loss > 0.0;
  json retained = nullptr;
  if (faulted) {
    compare::Trial twin = trial;
    twin.faults = {};
    twin.network.loss_probability = 0.0;
    twin.trace = nullptr;
    twin.timeline_period = 0.0;
    json p = params;
    p.erase("loss");
    // The twin is the same for every fault value of a point: run once per (spec, method, seed,
    // other axes). Deterministic, so which thread fills the cache does not matter.
    json key = row["point"];
    key.erase("faults");
    key.erase("loss");
    const std::string id = row["spec_hash"].dump() + "|" + row["method"].dump() + "|" + row["seed"].dump() + "|" + key.dump();
    static std::mutex mu;
    static std::map<std::string, double> cache;
    std::optional<double> q0;
    {
      std::lock_guard<std::mutex> lock(mu);
      if (auto it = cache.find(id); it != cache.end()) q0 = it->second;
    }
    if (!q0) {
      q0 = compare::run_method(method, problem, p, twin).evaluation.quality;
      std::lock_guard<std::mutex> lock(mu);
      cache.emplace(id, *q0);
    }
    row["quality_fault_free"] = *q0;
    if (*q0 > 0.0) retained = r.evaluation.quality / *q0;
  }
  row["quality_retained"] = retained;
  const distributed::BeliefTimeline& t = r.summary.timeline;
  // Recovery counts from the last fault of the schedule (several deaths or sensor failures
  // strike at their own moments; in between the team may be whole for a while).
  const std::optional<double> fault = r.summary.last_fault_at;
  row["fault_at"] = optional_number(r.summary.fault_at);
  row["last_fault_at"] = optional_number(fault);
  row["all_solved_at"] = t.empty() ? json(nullptr) : optional_number(t.all_solved_from(0.0));
  json recovery = nullptr, recovered = nullptr, settle = nullptr;
  if (fault && !t.empty()) {
    const auto back = t.all_solved_from(*fault);
    recovered = back ? 1 : 0;
    if (back) recovery = *back - *fault;
    if (const auto st = t.settled_after(*fault)) settle = *st - *fault;
  }
  row["recovery_time"] = recovery;
  row["recovered"] = recovered;
  row["settle_time"] = settle;
  const json& d = r.summary.details;
  row["retransmission"] = d.contains("retransmission") ? d["retransmission"] : json(nullptr);
}

}  // namespace

std::string spec_hash(const ExperimentSpec& spec) {
  const std::uint64_t h = fnv1a(core::to_json(spec.base).dump(), fnv1a(spec.raw.dump()));
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

json run_trial_row(const ExperimentSpec& spec, std::size_t index) {
  const std::size_t S = spec.seed_slots(), M = spec.methods.size();
  const std::size_t slot = index % S, m = (index / S) % M, p = index / S / M;
  const std::vector<json> point = spec.point(p);
  const std::uint64_t seed = spec.order == "permutations" ? spec.seeds.front() + slot : spec.seeds[slot];
  const SpecMethod& sm = spec.methods[m];
  const compare::Method& method = *compare::builtin_methods().find(sm.method);

  const core::Problem problem(make_scenario(spec, point, seed));
  compare::Trial trial;
  trial.seed = seed;
  trial.network = make_network(spec, point);
  trial.retransmission = spec.retransmission;
  trial.timeline_period = spec.timeline_period;

  json params = sm.params;
  json axes = json::object();
  if (!spec.faults.is_null()) trial.faults = distributed::parse_fault_schedule(spec.faults, problem.scenario(), "faults");
  for (std::size_t i = 0; i < spec.sweep.size(); ++i) {
    if (spec.sweep[i].target == AxisTarget::Faults) {
      trial.faults = distributed::parse_fault_schedule(point[i]["faults"], problem.scenario(), "faults");
      axes["faults"] = point[i]["name"];
      continue;
    }
    axes[spec.sweep[i].name] = point[i];
    if (spec.sweep[i].target == AxisTarget::Method && method.params().find(spec.sweep[i].name)) params[spec.sweep[i].name] = point[i];
  }
  // The start order (asymtre-d's robot priority), drawn per seed.
  if (method.params().find("order") && !params.contains("order") && spec.order != "identity") {
    std::vector<core::RobotIdx> order;
    const std::size_t n = static_cast<std::size_t>(problem.size());
    if (spec.order == "permutations") {
      order = kth_permutation(n, slot);
    } else {
      order.resize(n);
      std::iota(order.begin(), order.end(), 0);
      core::Rng rng(core::derive_seed(seed, {kOrderStream}));
      for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    }
    std::string text;
    for (core::RobotIdx r : order) text += (text.empty() ? "" : ",") + problem.scenario().team[static_cast<std::size_t>(r)].id;
    params["order"] = text;
  }
  if (method.params().find("start_gap") && !params.contains("start_gap")) params["start_gap"] = spec.start_gap;

  auto spread = std::make_shared<ReplySpread>();
  if (sm.method == "asymtre-d") trial.trace = [spread](const distributed::TraceEvent& e) { (*spread)(e); };

  const auto t0 = std::chrono::steady_clock::now();
  const compare::Result r = compare::run_method(method, problem, params, trial);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const compare::Figures& f = r.summary.figures;
  const auto [v, rounds] = spread->mean();
  const bool has_rank = r.summary.details.contains("rank_messages_per_round");
  json row;
  row["index"] = index;
  row["point"] = axes;
  row["method"] = sm.label;
  row["seed"] = seed;
  row["n"] = problem.size();
  row["status"] = compare::to_string(r.status);
  row["valid"] = r.evaluation.valid ? 1 : 0;
  row["success"] = r.evaluation.success ? 1 : 0;
  row["solved"] = r.evaluation.solved;
  row["solved_fraction"] = static_cast<double>(r.evaluation.solved) / std::max(1, problem.size());
  row["quality"] = r.evaluation.quality;
  row["belief_mismatch"] = r.belief_mismatch();
  row["invariant_violations"] = r.invariant_violations.size();  // "nothing lost" (compare/invariants.hpp)
  row["time_to_solution"] = f.time_to_solution;
  row["messages"] = f.messages;
  row["bytes"] = f.bytes;
  row["operations"] = f.operations;
  row["mean_message_size"] = number_or_null(f.messages ? static_cast<double>(f.bytes) / static_cast<double>(f.messages) : 0.0, f.messages > 0);
  row["rank_messages"] = number_or_null(has_rank ? r.summary.details["rank_messages_per_round"].get<double>() : 0.0, has_rank);
  row["reply_spread"] = number_or_null(v, rounds > 0);
  row["reply_rounds"] = rounds;
  // Network figures of the simulated methods (null for the others): broadcast copies lost in
  // 802.11b collisions, the virtual time of the last event (receive and medium queues drain
  // after the last send), how many different team solutions the replicated robots hold, and how
// often a planner's node presumed another silent (execution phase).
  const json& d = r.summary.details;
  const json* net = d.contains("network") && d["network"].is_object() ? &d["network"] : nullptr;
  row["collisions"] = net && net->contains("collision_drops") ? (*net)["collision_drops"] : json(nullptr);
  row["final_time"] = net && net->contains("final_time") ? (*net)["final_time"] : json(nullptr);
  row["distinct_solutions"] = d.contains("distinct_solutions") ? d["distinct_solutions"] : json(nullptr);
  row["detections"] = d.contains("detections") ? d["detections"] : json(nullptr);  // planners: robots presumed silent
  if (params.contains("order")) row["order"] = params["order"];
  row["spec_hash"] = spec_hash(spec);
  resilience(row, method, problem, params, trial, r);
  row["timing"] = {{"wall_seconds", wall}, {"cpu_seconds", f.cpu_seconds}};
  row["spec_hash"] = spec_hash(spec);
  return row;
}

const std::vector<std::string>& required_row_fields() {
  static const std::vector<std::string> fields{
      "index", "point", "method", "seed", "n", "status", "valid", "success", "solved", "solved_fraction", "quality",
      "belief_mismatch", "invariant_violations", "time_to_solution", "messages", "bytes", "operations", "mean_message_size",
      "rank_messages", "reply_spread", "reply_rounds", "collisions", "final_time", "distinct_solutions", "detections", "spec_hash",
      "survivors", "survivors_solved_fraction", "survivors_success", "quality_retained", "fault_at", "last_fault_at",
      "all_solved_at", "recovery_time", "recovered", "settle_time", "retransmission", "timing"};
  return fields;
}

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
  if (const json* nv = axis_value(spec, point, "n")) return static_cast<std::size_t>(nv->get<std::int64_t>());
  return spec.n > 0 ? static_cast<std::size_t>(spec.n) : spec.base.team.size();
}

// One member of a pooled run: its directory, trials to run, sink and what is left of it.
struct Member {
  const ExperimentSpec* spec = nullptr;
  RunOptions options;
  std::string hash, file;
  std::optional<DirLock> lock;    // held for the whole run: one writer per DIR
  std::optional<AppendFile> sink;
  std::mutex sink_mu;
  std::size_t written = 0;        // rows in DIR (resumed and appended; guarded by sink_mu)
  std::size_t left = 0;  // trials still running or queued (guarded by the pool's mutex)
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
                     (m->options.min_free_bytes ? "--min-free-mib" : std::to_string(kFreeFloorBytes >> 20) + " MiB + " +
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
  std::size_t next = 0;      // next entry of `order` (guarded by mu)
  std::size_t running = 0;   // trials and report jobs being run (guarded by mu)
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
        throw core::InputError("merge: " + r.file.string() + " line " + std::to_string(r.line) + ": " + r.reason + "; remove the wrong one");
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
    throw core::InputError("merge: " + std::to_string(missing) + " of " + std::to_string(spec.trials()) +
                           " trials missing (first: index " + std::to_string(first_missing) + "); run the missing shards first");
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

#include "asymtre/distributed/replicated_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace asymtre::distributed {

std::string ReplicatedOptions::validate() const {
  auto bad = [](const char* f, double v, bool zero_ok) {
    return !std::isfinite(v) || v < 0.0 || (!zero_ok && v == 0.0)
               ? std::string(f) + ": " + std::to_string(v) + (zero_ok ? " must be finite and >= 0" : " must be finite and > 0")
               : std::string();
  };
  for (auto e : {bad("seconds_per_operation", seconds_per_operation, true), bad("collect_window", collect_window, true),
                 bad("announce_gap", announce_gap, false), bad("digest_interval", digest_interval, false)})
    if (!e.empty()) return e;
  if (announce_repeats < 1) return "announce_repeats: " + std::to_string(announce_repeats) + " must be >= 1";
  if (consistency_rounds < 0) return "consistency_rounds: " + std::to_string(consistency_rounds) + " must be >= 0";
  if (auto e = search.validate(); !e.empty()) return "search: " + e;
  return "";
}

namespace {

struct ReplShared {
  const core::Problem* problem = nullptr;
  ReplicatedOptions options;
  int n = 0;
  Time change_at = kForever;
  TeamTruth truth;
  std::vector<NodeStats> stats;
  std::vector<std::optional<core::TeamSolution>> beliefs;
  PlanCache cache;
  std::uint64_t consistency_messages = 0, consistency_bytes = 0;
};

class ReplicatedRobot final : public Agent {
 public:
  ReplicatedRobot(ReplShared& sh, RobotId self) : sh_(sh), self_(self) {
    const auto* c = sh_.truth.before.find(self);
    cap_ = c ? *c : *sh_.truth.after.find(self);
  }

  void start(Runtime& rt) override {
    rt_ = &rt;
    kb_.update(cap_);
    expected_ = sh_.truth.before.present();
    announce(cap_);
    if (joiner()) return;  // a joiner plans when the team answers
    if (sh_.options.consistency_rounds > 0) {
      rt_->schedule(seconds(sh_.options.collect_window), [this] { digest_round(0); });
    } else {
      rt_->schedule(seconds(sh_.options.collect_window), [this] {
        if (plans_ == 0) plan();
      });
      if (kb_.present() >= expected_) plan();
    }
  }
  void on_revive(Runtime& rt) override {
    rt_ = &rt;  // keeps its knowledge and plan; re-announces itself
    announce(cap_);
  }

  void on_message(RobotId from, std::span<const std::uint8_t> bytes) override {
    const std::optional<capwire::Message> msg = receive_capability(bytes, sh_.stats[static_cast<std::size_t>(self_)]);
    if (!msg) return;
    const capwire::Message* m = &*msg;
    if (const auto* c = std::get_if<capwire::Capability>(m)) {
      const bool was_known = kb_.find(c->robot) != nullptr;
      if (!kb_.update(*c)) return;
      // A robot we never heard of, announcing itself after the start: a joiner. Tell it who we are.
      const bool i_joined = sh_.options.change && sh_.options.change->kind == TeamChangeKind::Join &&
                            sh_.options.change->robot == self_;
      if (!was_known && c->robot == from && rt_->now() >= sh_.change_at && !i_joined) send(from, cap_, false);
      if (plans_ > 0 || (rounds_done() && kb_.present() >= expected_) || joiner()) plan();
    } else if (const auto* d = std::get_if<capwire::Digest>(m)) {
      const auto wanted = kb_.newer_in(*d);
      if (!wanted.empty()) send(from, capwire::CapabilityRequest{wanted}, true);
    } else if (const auto* q = std::get_if<capwire::CapabilityRequest>(m)) {
      for (RobotId who : q->robots)
        if (const auto* held = kb_.find(who)) send(from, *held, true);
    }
  }

  void change() {
    if (!rt_) return;
    const auto* c = sh_.truth.after.find(self_);
    if (!c) return;
    cap_ = *c;
    kb_.update(cap_);
    announce(cap_);
    if (cap_.departed) {
      sh_.beliefs[static_cast<std::size_t>(self_)].reset();
      return;
    }
    plan();
  }

 private:
  NodeStats& stats() { return sh_.stats[static_cast<std::size_t>(self_)]; }
  bool joiner() const {
    return sh_.options.change && sh_.options.change->kind == TeamChangeKind::Join && sh_.options.change->robot == self_ &&
           plans_ == 0 && kb_.size() <= 1;
  }
  bool rounds_done() const { return sh_.options.consistency_rounds == 0 || rounds_finished_; }

  void send(RobotId to, const capwire::Message& m, bool consistency) {
    NodeStats& st = stats();
    const auto before = st.bytes[capwire::kind_index(capwire::kind_of(m))];
    detail::send_counted(*rt_, to, m, st, sh_.change_at);
    if (consistency) {
      ++sh_.consistency_messages;
      sh_.consistency_bytes += st.bytes[capwire::kind_index(capwire::kind_of(m))] - before;
    }
  }

  void announce(const capwire::Capability& c) {
    send(kBroadcast, c, false);
    for (int i = 1; i < sh_.options.announce_repeats; ++i)
      rt_->schedule(seconds(sh_.options.announce_gap * i), [this, c] { send(kBroadcast, c, false); });
  }

  void digest_round(int round) {
    send(kBroadcast, kb_.digest(), true);
    if (round + 1 < sh_.options.consistency_rounds) {
      rt_->schedule(seconds(sh_.options.digest_interval), [this, round] { digest_round(round + 1); });
    } else {
      // Give the last requests time to be answered, then plan.
      rt_->schedule(seconds(sh_.options.digest_interval), [this] {
        rounds_finished_ = true;
        if (plans_ == 0) plan();
      });
    }
  }

  void plan() {
    ++plans_;
    if (computing_) {
      dirty_ = true;
      return;
    }
    computing_ = true;
    dirty_ = false;
    const PlanOutcome out = plan_from_knowledge(sh_.problem->scenario(), kb_, sh_.n, sh_.options.search,
                                                sh_.options.share_identical_searches ? &sh_.cache : nullptr);
    NodeStats& st = stats();
    ++st.plans;
    st.operations += static_cast<std::uint64_t>(out.operations);
    st.cpu_seconds += out.cpu_seconds;
    if (rt_->now() >= sh_.change_at) {
      st.maintenance_operations += static_cast<std::uint64_t>(out.operations);
      ++st.maintenance_plans;
    }
    const Time delay = seconds(static_cast<double>(out.operations) * sh_.options.seconds_per_operation);
    rt_->schedule(delay, [this, sol = out.solution] {
      computing_ = false;
      if (!cap_.departed) sh_.beliefs[static_cast<std::size_t>(self_)] = sol;
      stats().plan_at = to_seconds(rt_->now());
      if (dirty_) plan();
    });
  }

  ReplShared& sh_;
  RobotId self_;
  Runtime* rt_ = nullptr;
  capwire::Capability cap_;
  KnowledgeBase kb_;
  std::size_t expected_ = 0;
  int plans_ = 0;
  bool computing_ = false, dirty_ = false, rounds_finished_ = false;
};

}  // namespace

PlanningResult run_replicated(const core::Problem& problem, const ReplicatedOptions& options,
                              const SimulatorOptions& sim_options, const TraceHook& trace) {
  const int n = problem.size();
  if (auto e = options.validate(); !e.empty()) throw std::invalid_argument("replicated options: " + e);
  if (options.change) {
    if (auto e = options.change->validate(problem.scenario()); !e.empty())
      throw std::invalid_argument("replicated options: " + e);
  }
  ReplShared sh;
  sh.problem = &problem;
  sh.options = options;
  sh.n = n;
  sh.change_at = detail::change_time(options.change);
  sh.truth = team_truth(problem.scenario(), options.change);
  sh.stats.assign(static_cast<std::size_t>(n), {});
  sh.beliefs.assign(static_cast<std::size_t>(n), std::nullopt);

  SimulatorOptions so = sim_options;
  if (options.change && options.change->kind == TeamChangeKind::Join)
    so.network.outages.push_back({options.change->robot, 0, sh.change_at});
  Simulator sim(so);
  if (trace) sim.set_trace(trace);
  std::vector<ReplicatedRobot*> robots;
  for (int r = 0; r < n; ++r) robots.push_back(&sim.emplace_agent<ReplicatedRobot>(sh, r));
  if (options.change && options.change->kind != TeamChangeKind::Join) {
    const RobotId who = options.change->robot;
    sim.events().schedule_at(sh.change_at, [&sim, &robots, who] {
      if (sim.alive(who)) robots[static_cast<std::size_t>(who)]->change();
    });
  }
  sim.run();
  sim.stop();

  PlanningResult result;
  result.method = "replicated";
  result.seed = sim_options.seed;
  result.nodes = sh.stats;
  result.consistency_messages = sh.consistency_messages;
  result.consistency_bytes = sh.consistency_bytes;
  detail::finish(result, problem, options.change, sh.beliefs, sim);

  // Disagreement among the robots that are alive and still in the team.
  std::vector<std::pair<core::TeamSolution, int>> groups;
  int voters = 0;
  for (int r = 0; r < n; ++r) {
    if (!sim.alive(r)) continue;
    if (options.change && options.change->kind == TeamChangeKind::Leave && options.change->robot == r) continue;
    const auto& b = sh.beliefs[static_cast<std::size_t>(r)];
    ++voters;
    const core::TeamSolution held = b ? *b : core::TeamSolution{};
    auto it = std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == held; });
    if (it == groups.end()) groups.emplace_back(held, 1);
    else ++it->second;
  }
  int majority = 0;
  for (const auto& [k, count] : groups) majority = std::max(majority, count);
  result.distinct_solutions = static_cast<int>(groups.size());
  result.agreement = groups.size() <= 1;
  result.disagreeing_robots = voters - majority;
  return result;
}

}  // namespace asymtre::distributed

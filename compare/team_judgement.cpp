#include "asymtre/compare/team_judgement.hpp"

#include <algorithm>
#include <map>
#include <set>

#include "asymtre/distributed/knowledge_base.hpp"
#include "asymtre/distributed/robot_knowledge.hpp"

namespace asymtre::compare {

namespace capwire = distributed::capwire;
using distributed::AppliedFault;
using distributed::Belief;
using distributed::capability_of;
using distributed::KnowledgeBase;
using distributed::KnownProblem;
using distributed::lift;
using distributed::pose_problem;
using distributed::Provision;
using distributed::RobotId;
using distributed::TeamChange;
using distributed::TeamChangeKind;

TeamAssembly assemble_team(const core::Problem& truth, const std::vector<std::optional<Belief>>& beliefs) {
  const int n = truth.size();
  TeamAssembly out;
  out.solution = core::TeamSolution::all_failed(n);
  auto belief = [&](int r) -> const Belief* {
    if (r < 0 || r >= n || static_cast<std::size_t>(r) >= beliefs.size() || !beliefs[static_cast<std::size_t>(r)]) return nullptr;
    return &*beliefs[static_cast<std::size_t>(r)];
  };
  std::vector<int> choice(static_cast<std::size_t>(n), -1);  // potential-solution index in the assembly
  for (int r = 0; r < n; ++r) {
    const Belief* b = belief(r);
    if (b && b->waiting) out.waiting.push_back(r);
    if (!b || !b->own) continue;
    out.believed_solved.push_back(r);
    // What it believes it runs must be something it can run now (a sensor it lost, a schema it
    // no longer has): else it is failed, and a mismatch.
    const int k = core::find_potential(truth, r, *b->own);
    if (k < 0) continue;
    out.solution.robots[static_cast<std::size_t>(r)] = b->own;
    choice[static_cast<std::size_t>(r)] = k;
  }
  // Information flows only from providers that send it and can make it: drop receivers whose
  // items do not arrive until nothing changes (at most n rounds: every round fails a robot).
  for (bool changed = true; changed;) {
    changed = false;
    for (int r = 0; r < n; ++r) {
      auto& a = out.solution.robots[static_cast<std::size_t>(r)];
      if (!a) continue;
      const bool arrives = std::all_of(a->receive.begin(), a->receive.end(), [&](const core::Receipt& rc) {
        const Belief* p = belief(rc.from);
        if (!p || rc.from == r) return false;
        if (std::find(p->provides.begin(), p->provides.end(), Provision{r, rc.item}) == p->provides.end()) return false;
        const int item = truth.find_item(rc.item);
        return item >= 0 && truth.service(rc.from, choice[static_cast<std::size_t>(rc.from)], item).has_value();
      });
      if (arrives) continue;
      a.reset();
      choice[static_cast<std::size_t>(r)] = -1;
      changed = true;
    }
  }
  for (core::RobotIdx r : out.believed_solved)
    if (!out.solution.robots[static_cast<std::size_t>(r)]) out.mismatched.push_back(r);
  out.evaluation = core::evaluate(truth, out.solution);
  return out;
}

namespace {
// A belief in team indices -> the sub-problem's indices (robots outside it dropped).
Belief restrict_to(const std::map<RobotId, int>& sub, const Belief& b) {
  auto map = [&](RobotId r) {
    auto it = sub.find(r);
    return it == sub.end() ? core::kNoRobot : it->second;
  };
  Belief out;
  out.waiting = b.waiting;
  if (b.own) {
    out.own = b.own;
    for (auto& rc : out.own->receive) rc.from = map(rc.from);
  }
  for (const auto& p : b.provides)
    if (map(p.to) != core::kNoRobot) out.provides.push_back({map(p.to), p.item});
  return out;
}
}  // namespace

TeamAssembly judge_team(const core::Problem& problem, const std::vector<std::optional<Belief>>& beliefs,
                        const std::optional<TeamChange>& change, const std::vector<AppliedFault>& faults) {
  const core::Scenario& sc = problem.scenario();
  const int n = problem.size();
  std::map<RobotId, std::set<std::uint32_t>> lost;
  if (change && change->kind == TeamChangeKind::kSensorLoss) lost[change->robot].insert(static_cast<std::uint32_t>(change->sensor));
  for (const AppliedFault& f : faults)
    if (f.kind == AppliedFault::Kind::kSensorFailure && f.sensor >= 0 && f.robot >= 0 && f.robot < n)
      lost[f.robot].insert(static_cast<std::uint32_t>(f.sensor));
  const bool leave = change && change->kind == TeamChangeKind::kLeave;
  if (lost.empty() && !leave) return assemble_team(problem, beliefs);
  KnowledgeBase kb;
  for (int r = 0; r < n; ++r) {
    capwire::Capability c = capability_of(sc, r);
    if (const auto it = lost.find(r); it != lost.end()) std::erase_if(c.sensors, [&](std::uint32_t x) { return it->second.count(x) != 0; });
    if (leave && change->robot == r) c.departed = true;
    kb.update(c);
  }
  const KnownProblem after = pose_problem(sc, kb, problem.c_max());
  TeamAssembly out;
  if (!after.problem) {
    out.solution = core::TeamSolution::all_failed(n);
    out.evaluation = core::evaluate(problem, out.solution);
    return out;
  }
  std::map<RobotId, int> sub;
  for (std::size_t i = 0; i < after.robots.size(); ++i) sub[after.robots[i]] = static_cast<int>(i);
  std::vector<std::optional<Belief>> sub_beliefs;
  for (RobotId r : after.robots) {
    const auto& b = beliefs[static_cast<std::size_t>(r)];
    sub_beliefs.push_back(b ? std::optional<Belief>(restrict_to(sub, *b)) : std::nullopt);
  }
  out = assemble_team(*after.problem, sub_beliefs);
  out.solution = lift(after, out.solution, n);
  for (auto& r : out.believed_solved) r = after.robots[static_cast<std::size_t>(r)];
  for (auto& r : out.mismatched) r = after.robots[static_cast<std::size_t>(r)];
  for (auto& r : out.waiting) r = after.robots[static_cast<std::size_t>(r)];
  return out;
}

TeamReport team_report(const distributed::NegotiationResult& r) {
  TeamReport out;
  out.beliefs = r.beliefs;
  out.change = r.change;
  out.faults = r.network.faults;
  if (r.sequential)
    for (const auto& w : r.sequential->waves) out.waves.push_back({w.time, w.beliefs});
  out.recovery_from = r.fault_at;
  out.in_team = r.in_team;
  for (const distributed::AgentStats& a : r.robots) out.solved_at.push_back(a.solved_at);
  return out;
}

TeamReport team_report(const distributed::PlanningResult& r) {
  TeamReport out;
  out.beliefs = r.beliefs;
  out.change = r.change;
  out.faults = r.network.faults;
  // A live robot that holds no plan at the end is left waiting unless it reported failure.
  for (int x : r.without_plan)
    if (std::find(r.failed_explicitly.begin(), r.failed_explicitly.end(), x) == r.failed_explicitly.end()) out.holding_nothing.push_back(x);
  return out;
}

TeamJudgement judge(const core::Problem& problem, const TeamReport& report) {
  const int n = problem.size();
  TeamJudgement j;
  j.team = judge_team(problem, report.beliefs, report.change, report.faults);
  j.reported_waiting = j.team.waiting;
  for (core::RobotIdx x : report.holding_nothing)
    if (std::find(j.team.waiting.begin(), j.team.waiting.end(), x) == j.team.waiting.end()) j.team.waiting.push_back(x);
  const auto solved_at = [&report](std::size_t r) { return r < report.solved_at.size() ? report.solved_at[r] : std::nullopt; };
  if (!report.waves.empty()) {
    TeamJudgement::Sequential seq;
    std::vector<char> served(static_cast<std::size_t>(n), 0);
    seq.all_valid = true;
    for (const TeamReport::Wave& wave : report.waves) {
      TeamAssembly a = assemble_team(problem, wave.beliefs);
      const bool first = seq.waves.empty();
      if (first) j.team.mismatched = a.mismatched;
      TeamJudgement::Wave w{wave.time, std::move(a.solution), std::move(a.evaluation)};
      seq.all_valid = seq.all_valid && w.evaluation.valid;
      for (int r = 0; r < n; ++r) {
        if (!w.solution.robots[static_cast<std::size_t>(r)] || served[static_cast<std::size_t>(r)]) continue;
        served[static_cast<std::size_t>(r)] = 1;
        if (!first) seq.solved_later.emplace_back(r, solved_at(static_cast<std::size_t>(r)).value_or(0.0));
      }
      seq.waves.push_back(std::move(w));
    }
    seq.all_served = std::all_of(served.begin(), served.end(), [](char c) { return c != 0; });
    j.team.solution = seq.waves.front().solution;
    j.team.evaluation = seq.waves.front().evaluation;
    j.sequential = std::move(seq);
  }
  if (report.recovery_from || !report.in_team.empty()) {
    TeamJudgement::Recovery rec;
    rec.fault_at = report.recovery_from;
    const auto in_team = [&](int r) {
      return static_cast<std::size_t>(r) < report.in_team.size() && report.in_team[static_cast<std::size_t>(r)];
    };
    for (int r = 0; r < n; ++r) {
      if (!in_team(r)) continue;
      ++rec.survivors;
      if (j.team.solution.robots[static_cast<std::size_t>(r)]) ++rec.survivors_solved;
    }
    if (report.recovery_from && rec.survivors_solved == rec.survivors) {
      const double first = *report.recovery_from;
      double last = first;
      for (int r = 0; r < n; ++r)
        if (in_team(r)) last = std::max(last, solved_at(static_cast<std::size_t>(r)).value_or(first));
      rec.recovery_time = last - first;
    }
    j.recovery = rec;
  }
  return j;
}

nlohmann::json TeamJudgement::Sequential::to_json() const {
  nlohmann::json later = nlohmann::json::array();
  for (const auto& [r, t] : solved_later) later.push_back({{"robot", r}, {"at", t}});
  nlohmann::json w = nlohmann::json::array();
  for (const auto& x : waves)
    w.push_back({{"time", x.time}, {"valid", x.evaluation.valid}, {"solved", x.evaluation.solved}, {"quality", x.evaluation.quality}});
  return {{"waves", std::move(w)}, {"solved_later", std::move(later)}, {"all_served", all_served}, {"all_valid", all_valid}};
}

nlohmann::json TeamJudgement::Recovery::to_json() const {
  return {{"fault_at", fault_at ? nlohmann::json(*fault_at) : nlohmann::json(nullptr)},
          {"survivors", survivors},
          {"survivors_solved", survivors_solved},
          {"recovery_time", recovery_time ? nlohmann::json(*recovery_time) : nlohmann::json(nullptr)}};
}

std::optional<double> BeliefTimeline::all_solved_from(double from) const {
  for (const TimelineSample& s : samples)
    if (s.at >= from && s.live > 0 && s.solved == s.live) return s.at;
  return std::nullopt;
}

std::optional<double> BeliefTimeline::settled_after(double from) const {
  std::optional<double> last;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples[i].at < from) continue;
    if (!last) last = from;
    if (i > 0 && (samples[i].live != samples[i - 1].live || samples[i].solved != samples[i - 1].solved)) last = samples[i].at;
  }
  return last;
}

nlohmann::json BeliefTimeline::to_json() const {
  nlohmann::json s = nlohmann::json::array();
  for (const TimelineSample& x : samples) s.push_back({x.at, x.live, x.believe_solved, x.solved});
  return {{"period", period}, {"samples", std::move(s)}};
}

distributed::BeliefObserver timeline_judge(const core::Problem& problem, std::optional<TeamChange> change, double period,
                                           BeliefTimeline& out) {
  out.period = period;
  out.samples.clear();
  return [&problem, change, &out](const distributed::BeliefSnapshot& s) {
    const bool changed = change && s.at >= distributed::seconds(change->at);
    const TeamAssembly a = judge_team(problem, s.view.beliefs, changed ? change : std::nullopt, s.faults);
    TimelineSample x;
    x.at = distributed::to_seconds(s.at);
    for (std::size_t r = 0; r < s.view.live.size(); ++r) {
      if (!s.view.live[r]) continue;
      ++x.live;
      if (s.view.beliefs[r] && s.view.beliefs[r]->solved()) ++x.believe_solved;
      if (r < a.solution.robots.size() && a.solution.robots[r]) ++x.solved;
    }
    out.samples.push_back(x);
  };
}

}  // namespace asymtre::compare

#include "asymtre/core/validator.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "asymtre/core/coalition.hpp"

namespace asymtre::core {

namespace {

std::uint64_t bit(InfoId i) { return std::uint64_t{1} << i; }

// An id as written in a solution file, for messages: JSON-quoted, cut when long.
std::string shown_id(const std::string& id) {
  constexpr std::size_t kMax = 64;
  nlohmann::json j = id.size() > kMax ? id.substr(0, kMax) : id;
  std::string q = j.dump(-1, ' ', true, nlohmann::json::error_handler_t::replace);
  return id.size() > kMax ? q + "…" : q;
}

class Checker {
 public:
  Checker(const Problem& p, const TeamSolution& sol, Evaluation& ev) : p_(p), s_(p.scenario()), sol_(sol), ev_(ev) {}

  void run() {
    const int n = p_.size();
    if (static_cast<int>(sol_.robots.size()) != n) {
      add(violation::kWrongSize, kNoRobot,
          "solution lists " + std::to_string(sol_.robots.size()) + " robots, the team has " + std::to_string(n));
      return;
    }
    own_.assign(static_cast<std::size_t>(n), -1);
    for (RobotIdx r = 0; r < n; ++r)
      if (const auto& a = at(r)) own_[static_cast<std::size_t>(r)] = check_robot(r, *a);
    for (RobotIdx r = 0; r < n; ++r)
      if (const auto& a = at(r)) check_providers(r, *a);
    check_team();
  }

 private:
  const std::optional<Assignment>& at(RobotIdx r) const { return sol_.robots[static_cast<std::size_t>(r)]; }
  const std::string& id(RobotIdx r) const { return s_.team[static_cast<std::size_t>(r)].id; }
  const std::string& info(InfoId i) const { return s_.information[static_cast<std::size_t>(i)].name; }
  const Schema& schema(SchemaId c) const { return s_.schemas[static_cast<std::size_t>(c)]; }

  void add(const char* kind, RobotIdx r, std::string msg) {
    ev_.violations.push_back({kind, r, r == kNoRobot ? std::move(msg) : id(r) + ": " + msg});
  }

  // Checks r's own assignment; returns its potential-solution index or -1.
  int check_robot(RobotIdx r, const Assignment& a) {
    const RobotType& type = s_.robot_types[static_cast<std::size_t>(s_.team[static_cast<std::size_t>(r)].type)];
    bool ok = true;
    for (SchemaId c : a.activate) {
      const Schema& sc = schema(c);
      if (sc.kind == SchemaKind::kCS || !std::binary_search(type.schemas.begin(), type.schemas.end(), c)) {
        add(violation::kSchemaNotOnRobot, r,
            sc.kind == SchemaKind::kCS ? sc.name + " is a CS; transfers are listed under receive"
                                       : sc.name + " is not pre-programmed on type " + type.name);
        ok = false;
        continue;
      }
      for (SensorId e : sc.sensors)
        if (!std::binary_search(type.sensors.begin(), type.sensors.end(), e)) {
          add(violation::kSensorMissing, r, sc.name + " needs sensor " + s_.sensors[static_cast<std::size_t>(e)]);
          ok = false;
        }
    }
    std::uint64_t have = 0;  // received, then everything the fixpoint below makes available
    for (const Receipt& rc : a.receive) {
      const Schema& cs = schema(rc.item.via);
      const auto tr = std::make_pair(rc.item.sent, rc.item.info);
      if (cs.kind != SchemaKind::kCS || std::find(cs.transfers.begin(), cs.transfers.end(), tr) == cs.transfers.end()) {
        add(violation::kBadTransfer, r, cs.name + " does not transfer " + info(rc.item.sent) + " as " + info(rc.item.info));
        ok = false;
        continue;
      }
      if (!p_.can_run(r, rc.item.via)) {
        add(violation::kCsUnavailable, r, "cannot run " + cs.name + " to receive " + info(rc.item.info));
        ok = false;
      }
      have |= bit(rc.item.info);
    }
    if (!ok) return -1;
    // Fixpoint from the received items: every activation must become satisfiable.
    std::vector<SchemaId> pending = a.activate;
    bool progress = true;
    while (progress && !pending.empty()) {
      progress = false;
      for (auto it = pending.begin(); it != pending.end();) {
        const Schema& sc = schema(*it);
        const bool sat = std::any_of(sc.inputs.begin(), sc.inputs.end(), [&](const std::vector<InfoId>& alt) {
          return std::all_of(alt.begin(), alt.end(), [&](InfoId x) { return (have & bit(x)) != 0; });
        });
        if (sat) {
          for (InfoId x : sc.outputs) have |= bit(x);
          it = pending.erase(it);
          progress = true;
        } else {
          ++it;
        }
      }
    }
    report_unsatisfied(r, pending, have);
    for (SchemaId m : s_.task)
      if (std::find(a.activate.begin(), a.activate.end(), m) == a.activate.end()) {
        add(violation::kTaskNotCovered, r, "task motor schema " + schema(m).name + " is not activated");
        ok = false;
      }
    if (!pending.empty() || !ok) return -1;
    const int k = find_potential(p_, r, a);
    if (k < 0) {
      add(violation::kNotMinimal, r, "the activations and received items are not a minimal potential solution");
      return -1;
    }
    if (!a.receive.empty() && p_.self_sufficient(r))
      add(violation::kSelfSufficientReceives, r, "is self-sufficient but receives information");
    return k;
  }

  // Activated schemas the fixpoint could not satisfy (`have`: what it made available). One
  // whose every alternative lacks an input no pending schema produces is missing that input;
  // the others are left once those are removed repeatedly: they wait on each other (a cycle)
  // or on a cycle.
  void report_unsatisfied(RobotIdx r, const std::vector<SchemaId>& pending, std::uint64_t have) {
    if (pending.empty()) return;
    auto satisfiable = [&](SchemaId c, std::uint64_t avail) {
      const auto& alts = schema(c).inputs;
      return std::any_of(alts.begin(), alts.end(), [&](const std::vector<InfoId>& alt) {
        return std::all_of(alt.begin(), alt.end(), [&](InfoId x) { return (avail & bit(x)) != 0; });
      });
    };
    std::vector<SchemaId> waiting = pending;
    for (bool changed = true; changed;) {
      changed = false;
      std::uint64_t avail = have;
      for (SchemaId c : waiting)
        for (InfoId x : schema(c).outputs) avail |= bit(x);
      const auto end = std::remove_if(waiting.begin(), waiting.end(), [&](SchemaId c) { return !satisfiable(c, avail); });
      changed = end != waiting.end();
      waiting.erase(end, waiting.end());
    }
    for (SchemaId c : pending) {
      const Schema& sc = schema(c);
      if (std::find(waiting.begin(), waiting.end(), c) != waiting.end()) {
        add(violation::kMissingInput, r, sc.name + " has no input alternative satisfied without a cycle");
        continue;
      }
      // What each alternative lacks.
      std::vector<std::string> lacks;
      std::size_t missing_count = 0;
      for (const auto& alt : sc.inputs) {
        std::string l;
        for (InfoId x : alt)
          if ((have & bit(x)) == 0) {
            l += (l.empty() ? "" : ", ") + info(x);
            ++missing_count;
          }
        lacks.push_back(std::move(l));
      }
      std::string what;
      if (lacks.size() == 1) {
        what = (missing_count == 1 ? "input " : "inputs ") + lacks.front();
      } else {
        for (const auto& l : lacks) what += (what.empty() ? "{" : " or {") + l + "}";
        what = "inputs " + what + " (one of its alternatives)";
      }
      add(violation::kMissingInput, r,
          sc.name + " is missing " + what + ": not received and not produced by an activated schema whose inputs are met");
    }
  }

  void check_providers(RobotIdx r, const Assignment& a) {
    const int n = p_.size();
    for (std::size_t i = 0; i < a.receive.size(); ++i) {
      const Receipt& rc = a.receive[i];
      const int item = p_.find_item(rc.item);
      if (item < 0) continue;  // already reported as bad_transfer
      if (rc.from < 0 || rc.from >= n) {
        std::string who = "no robot (no provider given)";
        if (auto it = sol_.unknown_providers.find({r, i}); it != sol_.unknown_providers.end())
          who = "an unknown robot " + shown_id(it->second);
        else if (rc.from != kNoRobot) who = "an unknown robot (index " + std::to_string(rc.from) + ")";
        add(violation::kUnknownProvider, r, "receives " + info(rc.item.info) + " from " + who);
        continue;
      }
      if (rc.from == r) {
        add(violation::kSelfProvider, r, "lists itself as provider of " + info(rc.item.info));
        continue;
      }
      if (!service(rc.from, item)) {
        add(violation::kProviderCannotProduce, r,
            id(rc.from) + " cannot provide " + info(rc.item.sent) + " via " + schema(rc.item.via).name);
        continue;
      }
      edges_.emplace(rc.from, r);
    }
  }

  // The provider's service, from its own (possibly invalid or failed) assignment.
  std::optional<Service> service(RobotIdx from, int item) const {
    const int k = own_[static_cast<std::size_t>(from)];
    const auto& a = at(from);
    if (k >= 0 || !a) return p_.service(from, k, item);
    std::uint64_t have = 0;
    for (SchemaId c : a->activate)
      for (InfoId x : schema(c).outputs) have |= bit(x);
    for (const Receipt& rc : a->receive) have |= bit(rc.item.info);
    std::uint64_t reusable = 0;
    for (std::size_t x = 0; x < s_.information.size(); ++x)
      if (!s_.information[x].relational) reusable |= have & bit(static_cast<InfoId>(x));
    return p_.service_for(from, reusable, item);
  }

  void check_team() {
    const int n = p_.size();
    std::vector<std::vector<RobotIdx>> out(static_cast<std::size_t>(n));
    for (auto [from, to] : edges_) out[static_cast<std::size_t>(from)].push_back(to);
    for (RobotIdx p = 0; p < n; ++p) {
      const auto& receivers = out[static_cast<std::size_t>(p)];
      if (static_cast<int>(receivers.size()) > s_.parameters.max_to_help) {
        std::string list;
        for (RobotIdx r : receivers) list += (list.empty() ? "" : ", ") + id(r);
        add(violation::kKExceeded, p,
            "provides to " + std::to_string(receivers.size()) + " robots (" + list + "), max_to_help is " +
                std::to_string(s_.parameters.max_to_help));
      }
    }
    check_cycles(out);
    // Only edges whose provider can serve count, so a bad receipt adds no coalition violation.
    Coalitions comp = coalitions(n, edges_);
    ev_.coalition = std::move(comp.of);
    ev_.coalition_size = std::move(comp.size);
    if (const auto cap = s_.parameters.max_coalition_size) {
      std::vector<char> reported(ev_.coalition_size.size(), 0);
      for (int r = 0; r < n; ++r) {
        const int c = ev_.coalition[static_cast<std::size_t>(r)];
        if (ev_.coalition_size[static_cast<std::size_t>(c)] > *cap && !reported[static_cast<std::size_t>(c)]) {
          reported[static_cast<std::size_t>(c)] = 1;
          add(violation::kCoalitionTooLarge, r,
              "is in a coalition of " + std::to_string(ev_.coalition_size[static_cast<std::size_t>(c)]) +
                  " robots, max_coalition_size is " + std::to_string(*cap));
        }
      }
    }
  }

  // Depth-first search for back edges, iterative (a relay chain of n robots is n deep). Visits
  // robots and their receivers in the same order as the recursive search would.
  void check_cycles(const std::vector<std::vector<RobotIdx>>& out) {
    const std::size_t n = static_cast<std::size_t>(p_.size());
    std::vector<int> state(n, 0);                        // 0 new, 1 on the path, 2 done
    std::vector<std::size_t> depth(n, 0);                // position on the path while state 1
    std::vector<std::pair<RobotIdx, std::size_t>> path;  // robot, index of its next receiver
    for (RobotIdx root = 0; static_cast<std::size_t>(root) < n; ++root) {
      if (state[static_cast<std::size_t>(root)] != 0) continue;
      state[static_cast<std::size_t>(root)] = 1;
      path.emplace_back(root, 0);
      while (!path.empty()) {
        auto& [v, next] = path.back();
        const auto& receivers = out[static_cast<std::size_t>(v)];
        if (next == receivers.size()) {
          state[static_cast<std::size_t>(v)] = 2;
          path.pop_back();
          continue;
        }
        const RobotIdx w = receivers[next++];
        const auto wi = static_cast<std::size_t>(w);
        if (state[wi] == 1) {
          report_cycle(path, depth[wi]);
        } else if (state[wi] == 0) {
          state[wi] = 1;
          depth[wi] = path.size();
          path.emplace_back(w, 0);  // invalidates v and next; the loop re-reads them
        }
      }
    }
  }

  // The cycle path[from..] -> path[from]; a long one is shown by its ends.
  void report_cycle(const std::vector<std::pair<RobotIdx, std::size_t>>& path, std::size_t from) {
    constexpr std::size_t kShown = 8;  // robots shown at each end of a long cycle
    const std::size_t len = path.size() - from;
    std::string cyc;
    for (std::size_t k = from; k < path.size(); ++k) {
      if (len > 2 * kShown + 1 && k == from + kShown) {
        cyc += "… (" + std::to_string(len - 2 * kShown) + " more) … -> ";
        k = path.size() - kShown - 1;
        continue;
      }
      cyc += id(path[k].first) + " -> ";
    }
    add(violation::kCycle, path[from].first, "depends on itself: " + cyc + id(path[from].first));
  }

  const Problem& p_;
  const Scenario& s_;
  const TeamSolution& sol_;
  Evaluation& ev_;
  std::vector<int> own_;
  std::set<std::pair<RobotIdx, RobotIdx>> edges_;  // provider -> receiver, distinct
};

}  // namespace

Evaluation evaluate(const Problem& problem, const TeamSolution& solution) {
  Evaluation ev;
  Checker(problem, solution, ev).run();
  ev.valid = ev.violations.empty();
  if (!ev.valid) return ev;
  const int n = problem.size();
  ev.robot_quality.assign(static_cast<std::size_t>(n), 0.0);
  double total = 0.0;
  for (RobotIdx r = 0; r < n; ++r) {
    const auto& a = solution.robots[static_cast<std::size_t>(r)];
    if (!a) continue;
    ++ev.solved;
    const double q =
        robot_quality(problem, solution, r, ev.coalition_size[static_cast<std::size_t>(ev.coalition[static_cast<std::size_t>(r)])]);
    ev.robot_quality[static_cast<std::size_t>(r)] = q;
    total += q;
  }
  ev.quality = n > 0 ? total / n : 0.0;
  ev.success = ev.solved == n;
  return ev;
}

int compare(const Evaluation& a, const Evaluation& b) {
  if (a.valid != b.valid) return a.valid ? 1 : -1;
  if (a.solved != b.solved) return a.solved > b.solved ? 1 : -1;
  if (std::fabs(a.quality - b.quality) <= kQualityTolerance) return 0;
  return a.quality > b.quality ? 1 : -1;
}

}  // namespace asymtre::core

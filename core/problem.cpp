#include "asymtre/core/problem.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>

namespace asymtre::core {

namespace {

using SchemaSet = std::vector<SchemaId>;  // sorted
using ItemSet = std::vector<int>;         // sorted

// One way of obtaining some information: local activations plus received items.
struct Option {
  SchemaSet activate;
  ItemSet receive;
  friend auto operator<=>(const Option&, const Option&) = default;
};

template <class T>
std::vector<T> set_union(const std::vector<T>& a, const std::vector<T>& b) {
  std::vector<T> out;
  out.reserve(a.size() + b.size());
  std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

template <class T>
bool subset(const std::vector<T>& a, const std::vector<T>& b) {
  return std::includes(b.begin(), b.end(), a.begin(), a.end());
}

bool subset(const Option& a, const Option& b) { return subset(a.activate, b.activate) && subset(a.receive, b.receive); }

// Keeps only options no other option is contained in (duplicates collapse to one). A superset
// of another way of obtaining the same information can never be part of a minimal solution.
void keep_minimal(std::vector<Option>& opts) {
  std::sort(opts.begin(), opts.end());
  opts.erase(std::unique(opts.begin(), opts.end()), opts.end());
  std::vector<char> dominated(opts.size(), 0);
  for (std::size_t i = 0; i < opts.size(); ++i)
    for (std::size_t j = 0; j < opts.size() && !dominated[i]; ++j) dominated[i] = j != i && subset(opts[j], opts[i]);
  std::vector<Option> kept;
  for (std::size_t i = 0; i < opts.size(); ++i)
    if (!dominated[i]) kept.push_back(std::move(opts[i]));
  opts = std::move(kept);
}

// A product larger than this is not built: the enumeration stops with an error naming the robot
// type (Problem's constructor throws std::invalid_argument), so no input exhausts the machine.
constexpr std::size_t kMaxOptions = Problem::kMaxDerivations;

struct TooManyDerivations {};

std::vector<Option> product(const std::vector<Option>& a, const std::vector<Option>& b) {
  if (a.size() * b.size() > kMaxOptions) throw TooManyDerivations{};
  std::vector<Option> out;
  out.reserve(a.size() * b.size());
  for (const Option& x : a)
    for (const Option& y : b) out.push_back({set_union(x.activate, y.activate), set_union(x.receive, y.receive)});
  keep_minimal(out);
  return out;
}

std::uint64_t bit(InfoId i) { return std::uint64_t{1} << i; }

// Derivation trees over one robot's schemas. `path` holds the information types being derived
// on the way down, so no derivation depends on itself (acyclicity inside a robot).
//
// Memoised: the result for x depends on `path` only through path ∩ ({x} ∪ reach(x)), where
// reach(x) is every type a derivation of x can ask for (closure over the usable PS inputs), so
// shared sub-derivations (X_i ← X_{i+1}, X_{i+2}) are computed once: polynomial, not Fibonacci.
class Deriver {
 public:
  Deriver(const Scenario& s, std::vector<char> usable, std::vector<std::vector<int>> receivable_by_info, std::uint64_t reusable)
      : s_(s),
        usable_(std::move(usable)),
        receivable_(std::move(receivable_by_info)),
        reusable_(reusable),
        reach_(s.information.size(), 0) {
    // Direct inputs of the producers of each type, then the transitive closure.
    for (std::size_t si = 0; si < s_.schemas.size(); ++si) {
      const Schema& sc = s_.schemas[si];
      if (!usable_[si] || sc.kind != SchemaKind::kPS) continue;
      std::uint64_t in = 0;
      for (const auto& alt : sc.inputs)
        for (InfoId y : alt) in |= bit(y);
      for (InfoId x : sc.outputs) reach_[static_cast<std::size_t>(x)] |= in;
    }
    for (bool changed = true; changed;) {
      changed = false;
      for (std::size_t x = 0; x < reach_.size(); ++x) {
        std::uint64_t r = reach_[x];
        for (std::size_t y = 0; y < reach_.size(); ++y)
          if (reach_[x] & bit(static_cast<InfoId>(y))) r |= reach_[y];
        if (r != reach_[x]) {
          reach_[x] = r;
          changed = true;
        }
      }
    }
  }

  std::vector<Option> info(InfoId x, std::uint64_t path) const {
    if (path & bit(x)) return {};
    const auto key = std::make_pair(x, path & reach_[static_cast<std::size_t>(x)]);
    if (auto it = memo_.find(key); it != memo_.end()) return it->second;
    std::vector<Option> res = derive(x, path);
    memo_.emplace(key, res);
    return res;
  }

  std::vector<Option> all(const std::vector<InfoId>& need, std::uint64_t path) const {
    std::vector<Option> acc{Option{}};
    for (InfoId x : need) {
      acc = product(acc, info(x, path));
      if (acc.empty()) break;
    }
    return acc;
  }

 private:
  std::vector<Option> derive(InfoId x, std::uint64_t path) const {
    std::vector<Option> res;
    if (!s_.information[static_cast<std::size_t>(x)].relational && (reusable_ & bit(x))) return {Option{}};
    for (int item : receivable_[static_cast<std::size_t>(x)]) res.push_back({{}, {item}});
    for (std::size_t si = 0; si < s_.schemas.size(); ++si) {
      const Schema& sc = s_.schemas[si];
      if (!usable_[si] || sc.kind != SchemaKind::kPS) continue;
      if (std::find(sc.outputs.begin(), sc.outputs.end(), x) == sc.outputs.end()) continue;
      for (const auto& alt : sc.inputs)
        for (Option o : all(alt, path | bit(x))) {
          o.activate = set_union(o.activate, SchemaSet{static_cast<SchemaId>(si)});
          res.push_back(std::move(o));
          if (res.size() > kMaxOptions) throw TooManyDerivations{};
        }
    }
    keep_minimal(res);
    return res;
  }

  const Scenario& s_;
  std::vector<char> usable_;
  std::vector<std::vector<int>> receivable_;
  std::uint64_t reusable_;
  std::vector<std::uint64_t> reach_;  // per information type
  mutable std::map<std::pair<InfoId, std::uint64_t>, std::vector<Option>> memo_;
};

double sum_utility(const std::vector<double>& u, const SchemaSet& set) {
  double total = 0.0;
  for (SchemaId s : set) total += u[static_cast<std::size_t>(s)];
  return total;
}

}  // namespace

Problem::Problem(Scenario scenario, std::optional<double> c_max) : scenario_(std::move(scenario)) {
  const Scenario& s = scenario_;
  if (s.information.size() > static_cast<std::size_t>(kMaxInformationTypes))
    throw std::invalid_argument("information: more than 64 information types are not supported");
  const std::size_t n = s.team.size();
  if (c_max) {
    if (!std::isfinite(*c_max) || *c_max < 0.0) throw std::invalid_argument("c_max: must be finite and >= 0");
    c_max_ = *c_max;
  } else {
    for (std::size_t r = 0; r < n; ++r)
      for (SchemaId sc : s.robot_types[static_cast<std::size_t>(s.team[r].type)].schemas)
        c_max_ = std::max(c_max_, s.cost(static_cast<RobotIdx>(r), sc));
  }
  const double w = s.parameters.w;
  utility_.assign(n, std::vector<double>(s.schemas.size(), 0.0));
  can_run_.assign(n, std::vector<char>(s.schemas.size(), 0));
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t sc = 0; sc < s.schemas.size(); ++sc) {
      const auto ri = static_cast<RobotIdx>(r);
      const auto si = static_cast<SchemaId>(sc);
      const double cost_term = c_max_ > 0.0 ? s.cost(ri, si) / c_max_ : 0.0;
      utility_[r][sc] = std::max(0.0, w * s.probability(ri, si) - (1.0 - w) * cost_term);
      can_run_[r][sc] = s.can_run(ri, si) ? 1 : 0;
    }
  build_items();
  build_potential();
  build_classes();
  build_services();
}

double Problem::utility(RobotIdx r, SchemaId s) const { return utility_[static_cast<std::size_t>(r)][static_cast<std::size_t>(s)]; }

bool Problem::can_run(RobotIdx r, SchemaId s) const { return can_run_[static_cast<std::size_t>(r)][static_cast<std::size_t>(s)] != 0; }

void Problem::build_items() {
  for (std::size_t c = 0; c < scenario_.schemas.size(); ++c) {
    const Schema& sc = scenario_.schemas[c];
    if (sc.kind != SchemaKind::kCS) continue;
    for (auto [sent, received] : sc.transfers) items_.push_back({received, sent, static_cast<SchemaId>(c)});
  }
  std::sort(items_.begin(), items_.end());
}

int Problem::find_item(const ReceivedItem& item) const {
  auto it = std::lower_bound(items_.begin(), items_.end(), item);
  return it != items_.end() && *it == item ? static_cast<int>(it - items_.begin()) : -1;
}

void Problem::build_potential() {
  const Scenario& s = scenario_;
  potential_by_type_.assign(s.robot_types.size(), {});
  for (std::size_t t = 0; t < s.robot_types.size(); ++t) {
    const RobotType& type = s.robot_types[t];
    std::vector<char> usable(s.schemas.size(), 0);
    for (SchemaId sc : type.schemas) {
      const auto& sensors = s.schemas[static_cast<std::size_t>(sc)].sensors;
      usable[static_cast<std::size_t>(sc)] = std::includes(type.sensors.begin(), type.sensors.end(), sensors.begin(), sensors.end());
    }
    std::vector<std::vector<int>> receivable(s.information.size());
    for (std::size_t i = 0; i < items_.size(); ++i)
      if (usable[static_cast<std::size_t>(items_[i].via)])
        receivable[static_cast<std::size_t>(items_[i].info)].push_back(static_cast<int>(i));
    const Deriver d(s, usable, std::move(receivable), 0);

    // Every task MS must run; each takes one of its input alternatives.
    std::vector<Option> acc{Option{}};
    try {
      for (SchemaId m : s.task) {
        if (!usable[static_cast<std::size_t>(m)]) {
          acc.clear();
          break;
        }
        std::vector<Option> ways;
        for (const auto& alt : s.schemas[static_cast<std::size_t>(m)].inputs)
          for (Option o : d.all(alt, 0)) {
            o.activate = set_union(o.activate, SchemaSet{m});
            ways.push_back(std::move(o));
            if (ways.size() > kMaxOptions) throw TooManyDerivations{};
          }
        keep_minimal(ways);
        acc = product(acc, ways);
      }
    } catch (const TooManyDerivations&) {
      std::string robot;
      for (const Robot& r : s.team)
        if (r.type == static_cast<TypeId>(t)) {
          robot = " (robot " + r.id + ")";
          break;
        }
      throw std::invalid_argument("robot_types." + type.name + robot + ": its " + std::to_string(type.schemas.size()) +
                                  " schemas give more than " + std::to_string(kMaxOptions) +
                                  " candidate derivations of the task (the enumeration limit, paper/MODEL.md)");
    }

    auto& out = potential_by_type_[t];
    for (Option& o : acc) {
      PotentialSolution p{std::move(o.activate), std::move(o.receive), 0, 0};
      for (SchemaId sc : p.activate)
        for (InfoId x : s.schemas[static_cast<std::size_t>(sc)].outputs) p.info_mask |= bit(x);
      for (int item : p.receive) p.info_mask |= bit(items_[static_cast<std::size_t>(item)].info);
      for (std::size_t x = 0; x < s.information.size(); ++x)
        if (!s.information[x].relational) p.reusable_mask |= p.info_mask & bit(static_cast<InfoId>(x));
      out.push_back(std::move(p));
    }
    std::sort(out.begin(), out.end(), [](const PotentialSolution& a, const PotentialSolution& b) {
      if (a.receive.size() != b.receive.size()) return a.receive.size() < b.receive.size();
      return std::tie(a.activate, a.receive) < std::tie(b.activate, b.receive);
    });
  }

  const std::size_t n = s.team.size();
  local_utility_.assign(n, {});
  best_local_.assign(n, -1);
  for (std::size_t r = 0; r < n; ++r) {
    const auto& sols = potential(static_cast<RobotIdx>(r));
    for (std::size_t k = 0; k < sols.size(); ++k) {
      const double u = sum_utility(utility_[r], sols[k].activate);
      local_utility_[r].push_back(u);
      if (sols[k].local() && (best_local_[r] < 0 || u > local_utility_[r][static_cast<std::size_t>(best_local_[r])]))
        best_local_[r] = static_cast<int>(k);
    }
  }
}

const std::vector<PotentialSolution>& Problem::potential(RobotIdx r) const {
  return potential_by_type_[static_cast<std::size_t>(scenario_.team[static_cast<std::size_t>(r)].type)];
}

double Problem::local_utility(RobotIdx r, int solution) const {
  return local_utility_[static_cast<std::size_t>(r)][static_cast<std::size_t>(solution)];
}

bool Problem::self_sufficient(RobotIdx r) const { return best_local(r) >= 0; }

int Problem::best_local(RobotIdx r) const { return best_local_[static_cast<std::size_t>(r)]; }

void Problem::build_classes() {
  // Interchangeable robots: same type and the same effective cost and probability everywhere.
  std::map<std::pair<TypeId, std::vector<std::pair<double, double>>>, int> seen;
  const std::size_t n = scenario_.team.size();
  class_of_.assign(n, -1);
  for (std::size_t r = 0; r < n; ++r) {
    const auto ri = static_cast<RobotIdx>(r);
    std::vector<std::pair<double, double>> values;
    for (std::size_t sc = 0; sc < scenario_.schemas.size(); ++sc)
      values.emplace_back(scenario_.cost(ri, static_cast<SchemaId>(sc)), scenario_.probability(ri, static_cast<SchemaId>(sc)));
    auto key = std::make_pair(scenario_.team[r].type, std::move(values));
    auto [it, inserted] = seen.emplace(std::move(key), static_cast<int>(class_rep_.size()));
    if (inserted) {
      class_rep_.push_back(ri);
      class_size_.push_back(0);
    }
    class_of_[r] = it->second;
    ++class_size_[static_cast<std::size_t>(it->second)];
  }
}

std::optional<Service> Problem::service_for(RobotIdx p, std::uint64_t reusable, int item) const {
  const ReceivedItem& it = items_[static_cast<std::size_t>(item)];
  if (!can_run(p, it.via)) return std::nullopt;
  const Scenario& s = scenario_;
  const auto& u = utility_[static_cast<std::size_t>(p)];
  if (!s.information[static_cast<std::size_t>(it.sent)].relational && (reusable & bit(it.sent)))
    return Service{{it.via}, u[static_cast<std::size_t>(it.via)]};
  // Fresh local derivation: no received items, non-relational information p has is reused.
  std::vector<char> usable(s.schemas.size(), 0);
  for (std::size_t sc = 0; sc < s.schemas.size(); ++sc) usable[sc] = can_run_[static_cast<std::size_t>(p)][sc];
  const Deriver d(s, std::move(usable), std::vector<std::vector<int>>(s.information.size()), reusable);
  std::optional<Service> best;
  std::vector<Option> ways;
  try {
    ways = d.info(it.sent, 0);
  } catch (const TooManyDerivations&) {
    throw std::invalid_argument("team: robot " + s.team[static_cast<std::size_t>(p)].id + ": more than " + std::to_string(kMaxOptions) +
                                " candidate derivations of " + s.information[static_cast<std::size_t>(it.sent)].name +
                                " to provide (the enumeration limit, paper/MODEL.md)");
  }
  for (const Option& o : ways) {
    Service cand{set_union(o.activate, SchemaSet{it.via}), 0.0};
    cand.utility = sum_utility(u, cand.dedicated);
    // Highest utility; ties: fewer activations, then lexicographically smaller set.
    if (!best || cand.utility > best->utility + 1e-12 ||
        (cand.utility > best->utility - 1e-12 && (cand.dedicated.size() < best->dedicated.size() ||
                                                  (cand.dedicated.size() == best->dedicated.size() && cand.dedicated < best->dedicated))))
      best = std::move(cand);
  }
  return best;
}

void Problem::build_services() {
  services_.assign(class_rep_.size(), {});
  for (std::size_t c = 0; c < class_rep_.size(); ++c) {
    const RobotIdx p = class_rep_[c];
    const auto& sols = potential(p);
    auto& table = services_[c];
    table.assign(sols.size() + 1, std::vector<std::optional<Service>>(items_.size()));
    for (std::size_t k = 0; k <= sols.size(); ++k) {
      const std::uint64_t reusable = k == 0 ? 0 : sols[k - 1].reusable_mask;
      for (std::size_t i = 0; i < items_.size(); ++i) table[k][i] = service_for(p, reusable, static_cast<int>(i));
    }
  }
}

const std::optional<Service>& Problem::service(RobotIdx p, int own_solution, int item) const {
  assert(own_solution >= -1 && own_solution < static_cast<int>(potential(p).size()));
  return services_[static_cast<std::size_t>(robot_class(p))][static_cast<std::size_t>(own_solution + 1)][static_cast<std::size_t>(item)];
}

}  // namespace asymtre::core

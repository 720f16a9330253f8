#include "asymtre/distributed/knowledge_base.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace asymtre::distributed {

namespace {

std::uint64_t fnv1a(std::uint64_t h, std::span<const std::uint8_t> bytes) {
  for (std::uint8_t b : bytes) {
    h ^= b;
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace

capwire::Capability capability_of(const core::Scenario& scenario, core::RobotIdx r, std::uint32_t epoch) {
  return capability_of(scenario, scenario.team.at(static_cast<std::size_t>(r)), r, epoch);
}

capwire::Capability capability_of(const core::Scenario& library, const core::Robot& robot, RobotId id, std::uint32_t epoch) {
  const core::RobotType& type = library.robot_types.at(static_cast<std::size_t>(robot.type));
  capwire::Capability c;
  c.robot = id;
  c.epoch = epoch;
  for (auto s : type.sensors) c.sensors.push_back(static_cast<std::uint32_t>(s));
  for (auto s : type.schemas) c.schemas.push_back(static_cast<std::uint32_t>(s));
  for (const auto& [schema, o] : robot.overrides) {
    if (!o.cost && !o.probability) continue;
    capwire::Override w;
    w.schema = static_cast<std::uint32_t>(schema);
    if (o.cost) w.cost = o.cost->value;
    if (o.probability) w.probability = o.probability->value;
    c.overrides.push_back(w);
  }
  return c;
}

KnowledgeBase::KnowledgeBase(const KnowledgeBase& other) : entries_(other.entries_), digest_(other.digest_), present_(other.present_) {
  reindex();
}

KnowledgeBase& KnowledgeBase::operator=(const KnowledgeBase& other) {
  if (this == &other) return *this;
  entries_ = other.entries_;
  digest_ = other.digest_;
  present_ = other.present_;
  reindex();
  return *this;
}

void KnowledgeBase::reindex() {
  index_.clear();
  for (auto& [robot, c] : entries_)
    if (robot >= 0 && robot < kIndexed) {
      if (index_.size() <= static_cast<std::size_t>(robot)) index_.resize(static_cast<std::size_t>(robot) + 1, nullptr);
      index_[static_cast<std::size_t>(robot)] = &c;
    }
}

capwire::Capability* KnowledgeBase::slot(RobotId robot) const {
  if (robot >= 0 && robot < kIndexed)
    return static_cast<std::size_t>(robot) < index_.size() ? index_[static_cast<std::size_t>(robot)] : nullptr;
  auto it = entries_.find(robot);
  return it == entries_.end() ? nullptr : const_cast<capwire::Capability*>(&it->second);
}

bool KnowledgeBase::update(const capwire::Capability& c) {
  capwire::Capability* held = slot(c.robot);
  if (held && held->epoch >= c.epoch) return false;
  if (!held) {
    present_ += c.departed ? 0 : 1;
    capwire::Capability& added = entries_.emplace(c.robot, c).first->second;
    if (c.robot >= 0 && c.robot < kIndexed) {
      if (index_.size() <= static_cast<std::size_t>(c.robot)) index_.resize(static_cast<std::size_t>(c.robot) + 1, nullptr);
      index_[static_cast<std::size_t>(c.robot)] = &added;
    }
  } else {
    if (held->departed && !c.departed) ++present_;
    if (!held->departed && c.departed) --present_;
    *held = c;
  }
  digest_.reset();
  return true;
}

const capwire::Capability* KnowledgeBase::find(RobotId robot) const { return slot(robot); }

const capwire::Digest& KnowledgeBase::digest() const {
  if (digest_) return *digest_;
  capwire::Digest& d = digest_.emplace();
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const auto& [robot, c] : entries_) {
    d.entries.push_back({robot, c.epoch});
    const Bytes b = capwire::encode(c);
    h = fnv1a(h, b);
  }
  d.hash = h;
  return d;
}

std::vector<RobotId> KnowledgeBase::newer_in(const capwire::Digest& theirs) const {
  std::vector<RobotId> out;
  for (const auto& e : theirs.entries) {
    const auto* mine = find(e.robot);
    if (!mine || mine->epoch < e.epoch) out.push_back(e.robot);
  }
  return out;
}

KnownProblem pose_problem(const core::Scenario& catalogue, const KnowledgeBase& kb, std::optional<double> c_max) {
  KnownProblem out;
  core::Scenario s = catalogue;
  s.team.clear();
  s.robot_types.clear();
  std::map<std::pair<std::vector<std::uint32_t>, std::vector<std::uint32_t>>, core::TypeId> types;
  const auto n_schemas = static_cast<std::uint32_t>(catalogue.schemas.size());
  const auto n_sensors = static_cast<std::uint32_t>(catalogue.sensors.size());
  for (const auto& [robot, c] : kb.entries()) {
    if (c.departed) continue;
    const bool fits = std::all_of(c.sensors.begin(), c.sensors.end(), [&](auto x) { return x < n_sensors; }) &&
                      std::all_of(c.schemas.begin(), c.schemas.end(), [&](auto x) { return x < n_schemas; }) &&
                      std::all_of(c.overrides.begin(), c.overrides.end(), [&](const auto& o) {
                        return o.schema < n_schemas && (!o.probability || (*o.probability >= 0.0 && *o.probability <= 1.0)) &&
                               (!o.cost || *o.cost >= 0.0);
                      });
    if (!fits) {
      ++out.rejected;
      continue;
    }
    auto key = std::make_pair(c.sensors, c.schemas);
    auto it = types.find(key);
    if (it == types.end()) {
      core::RobotType t;
      t.name = "K" + std::to_string(s.robot_types.size());
      for (auto x : c.sensors) t.sensors.push_back(static_cast<core::SensorId>(x));
      for (auto x : c.schemas) t.schemas.push_back(static_cast<core::SchemaId>(x));
      it = types.emplace(key, static_cast<core::TypeId>(s.robot_types.size())).first;
      s.robot_types.push_back(std::move(t));
    }
    core::Robot r;
    r.id = "#" + std::to_string(robot);
    r.type = it->second;
    for (const auto& o : c.overrides) {
      core::SchemaOverride so;
      if (o.cost) so.cost = core::Quantity{*o.cost, ""};
      if (o.probability) so.probability = core::Quantity{*o.probability, ""};
      r.overrides[static_cast<core::SchemaId>(o.schema)] = so;
    }
    s.team.push_back(std::move(r));
    out.robots.push_back(robot);
  }
  if (s.team.empty()) return out;
  try {
    out.problem.emplace(std::move(s), c_max);
  } catch (const std::exception&) {
    // A knowledge base the model cannot pose (should not happen for catalogue-conforming
    // capabilities): the node has nothing to plan with.
    out.rejected += static_cast<int>(out.robots.size());
    out.robots.clear();
  }
  return out;
}

core::TeamSolution lift(const KnownProblem& known, const core::TeamSolution& sub, int n) {
  core::TeamSolution out = core::TeamSolution::all_failed(n);
  for (std::size_t i = 0; i < sub.robots.size() && i < known.robots.size(); ++i) {
    if (!sub.robots[i]) continue;
    core::Assignment a = *sub.robots[i];
    for (auto& rc : a.receive)
      rc.from = rc.from >= 0 && static_cast<std::size_t>(rc.from) < known.robots.size() ? known.robots[static_cast<std::size_t>(rc.from)]
                                                                                        : core::kNoRobot;
    const RobotId team_id = known.robots[i];
    if (team_id >= 0 && team_id < n) out.robots[static_cast<std::size_t>(team_id)] = std::move(a);
  }
  return out;
}

capwire::SolutionPlan to_plan(const core::TeamSolution& solution, std::uint32_t plan) {
  capwire::SolutionPlan p;
  p.plan = plan;
  for (const auto& a : solution.robots) {
    capwire::PlanEntry e;
    if (a) {
      e.assigned = true;
      for (auto s : a->activate) e.activate.push_back(static_cast<std::uint32_t>(s));
      for (const auto& rc : a->receive)
        e.receive.push_back({static_cast<std::uint32_t>(rc.item.info), static_cast<std::uint32_t>(rc.item.sent),
                             static_cast<std::uint32_t>(rc.item.via), rc.from < 0 ? 0 : rc.from});
    }
    p.robots.push_back(std::move(e));
  }
  return p;
}

core::TeamSolution from_plan(const capwire::SolutionPlan& plan, int n) {
  core::TeamSolution out = core::TeamSolution::all_failed(n);
  for (std::size_t i = 0; i < plan.robots.size() && i < static_cast<std::size_t>(n); ++i) {
    const auto& e = plan.robots[i];
    if (!e.assigned) continue;
    core::Assignment a;
    for (auto s : e.activate) a.activate.push_back(static_cast<core::SchemaId>(s));
    for (const auto& rc : e.receive) {
      core::Receipt r;
      r.item = {static_cast<core::InfoId>(rc.info), static_cast<core::InfoId>(rc.sent), static_cast<core::SchemaId>(rc.via)};
      r.from = rc.from < n ? rc.from : core::kNoRobot;
      a.receive.push_back(r);
    }
    out.robots[i] = std::move(a);
  }
  return out;
}

}  // namespace asymtre::distributed

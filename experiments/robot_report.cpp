#include "asymtre/experiments/robot_report.hpp"

#include "asymtre/core/json_read.hpp"
#include "asymtre/core/scenario_io.hpp"

namespace asymtre::experiments {

namespace {

using nlohmann::json;
namespace jr = core::json_read;

json item_json(const core::ReceivedItem& item) { return {{"info", item.info}, {"sent", item.sent}, {"via", item.via}}; }

int index_in(const json& j, const std::string& path, std::size_t count, const char* what) {
  const int v = jr::get_int(j, path);
  if (v < 0 || static_cast<std::size_t>(v) >= count)
    jr::fail(path, std::string("no ") + what + " " + std::to_string(v) + " (the scenario has " + std::to_string(count) + ")");
  return v;
}

core::ReceivedItem item_from(const json& j, const std::string& path, const core::Scenario& s) {
  core::ReceivedItem item;
  item.info = index_in(jr::require(j, path, "info"), jr::child(path, "info"), s.information.size(), "information type");
  item.sent = index_in(jr::require(j, path, "sent"), jr::child(path, "sent"), s.information.size(), "information type");
  item.via = index_in(jr::require(j, path, "via"), jr::child(path, "via"), s.schemas.size(), "schema");
  return item;
}

distributed::Belief belief_from(const json& j, const std::string& path, const core::Scenario& s) {
  jr::expect_object(j, path);
  jr::check_keys(j, path, {"own", "provides", "waiting"});
  distributed::Belief b;
  b.waiting = jr::get_bool(jr::require(j, path, "waiting"), jr::child(path, "waiting"));
  const std::string own_path = jr::child(path, "own");
  const json& own = jr::require(j, path, "own");
  if (!own.is_null()) {
    jr::expect_object(own, own_path);
    jr::check_keys(own, own_path, {"activate", "receive"});
    core::Assignment a;
    const std::string act_path = jr::child(own_path, "activate");
    const json& act = jr::expect_array(jr::require(own, own_path, "activate"), act_path);
    for (std::size_t i = 0; i < act.size(); ++i)
      a.activate.push_back(index_in(act[i], jr::at_index(act_path, i), s.schemas.size(), "schema"));
    const std::string rec_path = jr::child(own_path, "receive");
    const json& rec = jr::expect_array(jr::require(own, own_path, "receive"), rec_path);
    for (std::size_t i = 0; i < rec.size(); ++i) {
      const std::string p = jr::at_index(rec_path, i);
      jr::expect_object(rec[i], p);
      jr::check_keys(rec[i], p, {"info", "sent", "via", "from"});
      a.receive.push_back(
          {item_from(rec[i], p, s), index_in(jr::require(rec[i], p, "from"), jr::child(p, "from"), s.team.size(), "robot")});
    }
    b.own = std::move(a);
  }
  const std::string prov_path = jr::child(path, "provides");
  const json& prov = jr::expect_array(jr::require(j, path, "provides"), prov_path);
  for (std::size_t i = 0; i < prov.size(); ++i) {
    const std::string p = jr::at_index(prov_path, i);
    jr::expect_object(prov[i], p);
    jr::check_keys(prov[i], p, {"to", "info", "sent", "via"});
    b.provides.push_back({index_in(jr::require(prov[i], p, "to"), jr::child(p, "to"), s.team.size(), "robot"), item_from(prov[i], p, s)});
  }
  return b;
}

std::optional<double> optional_number(const json& obj, const std::string& path, const std::string& key) {
  const json& v = jr::require(obj, path, key);
  if (v.is_null()) return std::nullopt;
  return jr::get_number(v, jr::child(path, key));
}

std::uint64_t count(const json& obj, const std::string& path, const std::string& key) {
  const std::int64_t v = jr::get_integer(jr::require(obj, path, key), jr::child(path, key));
  if (v < 0) jr::fail(jr::child(path, key), "must be >= 0, got " + std::to_string(v));
  return static_cast<std::uint64_t>(v);
}

}  // namespace

json to_json(const RobotReport& r) {
  json belief = nullptr;
  if (r.belief) {
    json own = nullptr;
    if (r.belief->own) {
      json receive = json::array();
      for (const core::Receipt& rc : r.belief->own->receive) {
        json x = item_json(rc.item);
        x["from"] = rc.from;
        receive.push_back(std::move(x));
      }
      own = {{"activate", r.belief->own->activate}, {"receive", std::move(receive)}};
    }
    json provides = json::array();
    for (const distributed::Provision& p : r.belief->provides) {
      json x = item_json(p.item);
      x["to"] = p.to;
      provides.push_back(std::move(x));
    }
    belief = {{"own", std::move(own)}, {"provides", std::move(provides)}, {"waiting", r.belief->waiting}};
  }
  json losses = json::array();
  for (const auto& [robot, at] : r.losses) losses.push_back({{"robot", robot}, {"at", at}});
  return {{"format", kRobotReportFormat},
          {"method", r.method},
          {"robot", r.robot},
          {"run", r.run},
          {"seed", r.seed},
          {"belief", std::move(belief)},
          {"figures",
           {{"messages", r.messages},
            {"bytes", r.bytes},
            {"received", r.received},
            {"operations", r.operations},
            {"solved_at", r.solved_at ? json(*r.solved_at) : json(nullptr)}}},
          {"runtime",
           {{"reason", r.reason},
            {"team_discovered", r.team_discovered},
            {"discovery_seconds", r.discovery_seconds},
            {"mission_start_unix_us", r.mission_start_unix_us},
            {"wall_seconds", r.wall_seconds},
            {"cpu_seconds", r.cpu_seconds},
            {"clock_rate", r.clock_rate},
            {"losses", std::move(losses)},
            {"rejected", r.rejected}}}};
}

RobotReport robot_report_from_json(const core::Problem& problem, const json& j, const std::string& source) {
  try {
    const core::Scenario& s = problem.scenario();
    jr::expect_object(j, "");
    jr::check_keys(j, "", {"format", "method", "robot", "run", "seed", "belief", "figures", "runtime"});
    if (const std::string f = jr::get_string(jr::require(j, "", "format"), "format"); f != kRobotReportFormat)
      jr::fail("format", jr::quote(f) + " is not " + jr::quote(kRobotReportFormat));
    RobotReport r;
    r.method = jr::get_name(jr::require(j, "", "method"), "method");
    r.robot = index_in(jr::require(j, "", "robot"), "robot", s.team.size(), "robot");
    r.run = jr::get_int(jr::require(j, "", "run"), "run");
    r.seed = count(j, "", "seed");
    if (const json& b = jr::require(j, "", "belief"); !b.is_null()) r.belief = belief_from(b, "belief", s);
    const json& f = jr::expect_object(jr::require(j, "", "figures"), "figures");
    r.messages = count(f, "figures", "messages");
    r.bytes = count(f, "figures", "bytes");
    r.received = count(f, "figures", "received");
    r.operations = count(f, "figures", "operations");
    r.solved_at = optional_number(f, "figures", "solved_at");
    const json& rt = jr::expect_object(jr::require(j, "", "runtime"), "runtime");
    r.reason = jr::get_string(jr::require(rt, "runtime", "reason"), "runtime.reason");
    r.team_discovered = jr::get_bool(jr::require(rt, "runtime", "team_discovered"), "runtime.team_discovered");
    r.discovery_seconds = jr::get_nonnegative(jr::require(rt, "runtime", "discovery_seconds"), "runtime.discovery_seconds");
    r.mission_start_unix_us = jr::get_integer(jr::require(rt, "runtime", "mission_start_unix_us"), "runtime.mission_start_unix_us");
    r.wall_seconds = jr::get_nonnegative(jr::require(rt, "runtime", "wall_seconds"), "runtime.wall_seconds");
    r.cpu_seconds = jr::get_nonnegative(jr::require(rt, "runtime", "cpu_seconds"), "runtime.cpu_seconds");
    r.clock_rate = jr::get_number(jr::require(rt, "runtime", "clock_rate"), "runtime.clock_rate");
    if (!(r.clock_rate > 0)) jr::fail("runtime.clock_rate", "must be > 0");
    const json& losses = jr::expect_array(jr::require(rt, "runtime", "losses"), "runtime.losses");
    for (std::size_t i = 0; i < losses.size(); ++i) {
      const std::string p = jr::at_index("runtime.losses", i);
      jr::expect_object(losses[i], p);
      r.losses.push_back({index_in(jr::require(losses[i], p, "robot"), jr::child(p, "robot"), s.team.size(), "robot"),
                          jr::get_number(jr::require(losses[i], p, "at"), jr::child(p, "at"))});
    }
    r.rejected = jr::expect_object(jr::require(rt, "runtime", "rejected"), "runtime.rejected");
    return r;
  } catch (const core::InputError& e) {
    throw core::InputError(source + ": " + e.what());
  }
}

}  // namespace asymtre::experiments

#include "asymtre/core/fault_schedule.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

#include "asymtre/core/model.hpp"
#include "asymtre/core/scenario_io.hpp"

namespace asymtre::core {

namespace {

using nlohmann::json;

constexpr struct {
  Moment moment;
  std::string_view name, alias;
} kMomentNames[] = {
    {Moment::kStart, "before_negotiation", "start"},
    {Moment::kFirstReply, "mid_negotiation", "first_reply"},
    {Moment::kConfirmed, "after_confirm", "confirmed"},
    {Moment::kExecuting, "during_execution", "executing"},
};

std::string num(double x) {
  json j = x;
  return j.dump();
}

std::string check_seconds(double s, const std::string& field, bool positive = false) {
  if (!std::isfinite(s) || s < 0.0 || s > kMaxSeconds || (positive && s == 0.0))
    return field + ": " + num(s) + " is not in " + std::string(positive ? "(0, " : "[0, ") + "1e6] seconds";
  return {};
}

std::string check_probability(double p, const std::string& field) {
  if (!std::isfinite(p) || p < 0.0 || p > 1.0) return field + ": " + num(p) + " is not in [0, 1]";
  return {};
}

std::string check_robot(RobotIdx r, int team_size, const std::string& field) {
  if (r < 0 || r >= team_size) return field + ": robot " + std::to_string(r) + " is not in the team of " + std::to_string(team_size);
  return {};
}

std::string check_when(const When& w, const std::string& field) { return check_seconds(w.seconds, field); }

double parse_number(std::string_view text, const std::string& what) {
  double v = 0.0;
  const char* b = text.data();
  const char* e = b + text.size();
  const auto [p, ec] = std::from_chars(b, e, v);
  if (text.empty() || ec != std::errc() || p != e || !std::isfinite(v))
    throw InputError(what + ": '" + std::string(text.substr(0, 60)) + "' is not a number");
  return v;
}

RobotIdx robot_named(std::string_view name, const Scenario& sc, const std::string& what) {
  const RobotIdx r = sc.find_robot(std::string(name));
  if (r < 0) throw InputError(what + ": unknown robot '" + std::string(name.substr(0, 60)) + "'");
  return r;
}

SensorId sensor_of(RobotIdx robot, std::string_view name, const Scenario& sc, const std::string& what) {
  const SensorId s = sc.find_sensor(std::string(name));
  const auto& type = sc.robot_types[static_cast<std::size_t>(sc.team[static_cast<std::size_t>(robot)].type)];
  if (s < 0 || !std::binary_search(type.sensors.begin(), type.sensors.end(), s))
    throw InputError(what + ": robot '" + sc.team[static_cast<std::size_t>(robot)].id + "' has no sensor '" +
                     std::string(name.substr(0, 60)) + "'");
  return s;
}

void throw_if(const std::string& e) {
  if (!e.empty()) throw InputError(e);
}

// JSON readers: every key known, every value of the right type, errors name the path.
const json& field(const json& j, const char* key, const std::string& path) {
  const auto it = j.find(key);
  if (it == j.end()) throw InputError(path + "." + key + ": missing");
  return *it;
}

double number_at(const json& j, const std::string& path) {
  if (!j.is_number()) throw InputError(path + ": must be a number");
  return j.get<double>();
}

void known_keys(const json& j, std::initializer_list<const char*> keys, const std::string& path) {
  if (!j.is_object()) throw InputError(path + ": must be an object");
  for (const auto& item : j.items()) {
    const std::string& k = item.key();
    if (std::none_of(keys.begin(), keys.end(), [&](const char* x) { return k == x; }))
      throw InputError(path + ": unknown key '" + k.substr(0, 60) + (k.size() > 60 ? "…" : "") + "'");
  }
}

When when_at(const json& j, const std::string& path, const json* delay) {
  When w;
  if (j.is_number()) {
    w.seconds = j.get<double>();
  } else if (j.is_string()) {
    w.moment = parse_moment(j.get<std::string>());
    if (!w.moment)
      throw InputError(path + ": '" + j.get<std::string>().substr(0, 60) +
                       "' is neither seconds nor a moment (before_negotiation, mid_negotiation, after_confirm, during_execution)");
    if (delay) w.seconds = number_at(*delay, path.substr(0, path.rfind('.')) + ".delay");
  } else {
    throw InputError(path + ": must be seconds or a moment name");
  }
  throw_if(check_when(w, path));
  return w;
}

}  // namespace

const char* to_string(Moment moment) { return moment_name(moment).data(); }

std::string_view moment_name(Moment moment) {
  for (const auto& m : kMomentNames)
    if (m.moment == moment) return m.name;
  return "unknown";
}

std::optional<Moment> parse_moment(std::string_view name) {
  for (const auto& m : kMomentNames)
    if (m.name == name || m.alias == name) return m.moment;
  return std::nullopt;
}

std::string When::to_string() const {
  if (!moment) return num(seconds);
  std::string s(moment_name(*moment));
  if (seconds != 0.0) s += "+" + num(seconds);
  return s;
}

double BurstLoss::stationary_loss() const {
  const double sum = p_enter_bad + p_leave_bad;
  if (sum <= 0.0) return loss_good;
  const double bad = p_enter_bad / sum;
  return bad * loss_bad + (1.0 - bad) * loss_good;
}

namespace {
std::string too_many_entries(std::size_t n) {
  return std::to_string(n) + " entries (latency_spikes + partitions + deaths + sensor_failures) exceed the limit of " +
         std::to_string(kMaxFaultEntries);
}
}  // namespace

bool FaultSchedule::empty() const {
  return !burst && spikes.empty() && partitions.empty() && deaths.empty() && sensor_failures.empty() && !base_death;
}

std::string FaultSchedule::validate(int team_size) const {
  std::string e;
  if (entries() > kMaxFaultEntries) return "faults: " + too_many_entries(entries());
  if (burst) {
    const std::string p = "faults.burst.";
    for (const auto& [v, f] : {std::pair{burst->p_enter_bad, "p_enter_bad"},
                               {burst->p_leave_bad, "p_leave_bad"},
                               {burst->loss_good, "loss_good"},
                               {burst->loss_bad, "loss_bad"}})
      if (!(e = check_probability(v, p + f)).empty()) return e;
  }
  for (std::size_t i = 0; i < spikes.size(); ++i) {
    const std::string p = "faults.latency_spikes[" + std::to_string(i) + "].";
    if (!(e = check_seconds(spikes[i].at, p + "at")).empty()) return e;
    if (!(e = check_seconds(spikes[i].duration, p + "duration", true)).empty()) return e;
    if (!(e = check_seconds(spikes[i].extra, p + "extra")).empty()) return e;
  }
  for (std::size_t i = 0; i < partitions.size(); ++i) {
    const Partition& q = partitions[i];
    const std::string p = "faults.partitions[" + std::to_string(i) + "].";
    if (q.robots.empty()) return p + "robots: must name at least one robot";
    std::set<RobotIdx> seen;
    for (std::size_t k = 0; k < q.robots.size(); ++k) {
      if (!(e = check_robot(q.robots[k], team_size, p + "robots[" + std::to_string(k) + "]")).empty()) return e;
      if (!seen.insert(q.robots[k]).second) return p + "robots[" + std::to_string(k) + "]: robot named twice";
    }
    if (!(e = check_seconds(q.at, p + "at")).empty()) return e;
    if (q.heal_at) {
      if (!(e = check_seconds(*q.heal_at, p + "heal_at")).empty()) return e;
      if (*q.heal_at <= q.at) return p + "heal_at: " + num(*q.heal_at) + " must be after at (" + num(q.at) + ")";
    }
  }
  for (std::size_t i = 0; i < deaths.size(); ++i) {
    const std::string p = "faults.deaths[" + std::to_string(i) + "].";
    if (!(e = check_robot(deaths[i].robot, team_size, p + "robot")).empty()) return e;
    if (!(e = check_when(deaths[i].when, p + "at")).empty()) return e;
    if (deaths[i].revive_after && !(e = check_seconds(*deaths[i].revive_after, p + "revive_after", true)).empty()) return e;
  }
  for (std::size_t i = 0; i < sensor_failures.size(); ++i) {
    const std::string p = "faults.sensor_failures[" + std::to_string(i) + "].";
    if (!(e = check_robot(sensor_failures[i].robot, team_size, p + "robot")).empty()) return e;
    if (sensor_failures[i].sensor < 0) return p + "sensor: must be a sensor id";
    if (!(e = check_when(sensor_failures[i].when, p + "at")).empty()) return e;
  }
  if (base_death && !(e = check_when(*base_death, "faults.base_death.at")).empty()) return e;
  return {};
}

namespace {
json when_json(const When& w) {
  if (!w.moment) return {{"at", w.seconds}};
  json j{{"at", std::string(moment_name(*w.moment))}};
  if (w.seconds != 0.0) j["delay"] = w.seconds;
  return j;
}
std::string robot_name(RobotIdx r, const Scenario& sc) {
  return r >= 0 && r < static_cast<RobotIdx>(sc.team.size()) ? sc.team[static_cast<std::size_t>(r)].id : "#" + std::to_string(r);
}
}  // namespace

json FaultSchedule::to_json(const Scenario& sc) const {
  json j = json::object();
  if (burst)
    j["burst"] = {{"p_enter_bad", burst->p_enter_bad},
                  {"p_leave_bad", burst->p_leave_bad},
                  {"loss_good", burst->loss_good},
                  {"loss_bad", burst->loss_bad}};
  for (const auto& s : spikes) j["latency_spikes"].push_back({{"at", s.at}, {"duration", s.duration}, {"extra", s.extra}});
  for (const auto& q : partitions) {
    json r = json::array();
    for (RobotIdx id : q.robots) r.push_back(robot_name(id, sc));
    json p{{"robots", r}, {"at", q.at}};
    if (q.heal_at) p["heal_at"] = *q.heal_at;
    j["partitions"].push_back(std::move(p));
  }
  for (const auto& d : deaths) {
    json x = when_json(d.when);
    x["robot"] = robot_name(d.robot, sc);
    if (d.revive_after) x["revive_after"] = *d.revive_after;
    j["deaths"].push_back(std::move(x));
  }
  for (const auto& f : sensor_failures) {
    json x = when_json(f.when);
    x["robot"] = robot_name(f.robot, sc);
    x["sensor"] = f.sensor >= 0 && f.sensor < static_cast<int>(sc.sensors.size()) ? sc.sensors[static_cast<std::size_t>(f.sensor)]
                                                                                  : std::to_string(f.sensor);
    j["sensor_failures"].push_back(std::move(x));
  }
  if (base_death) j["base_death"] = when_json(*base_death);
  return j;
}

FaultSchedule parse_fault_schedule(const json& j, const Scenario& sc, const std::string& path) {
  known_keys(j, {"burst", "latency_spikes", "partitions", "deaths", "sensor_failures", "base_death"}, path);
  FaultSchedule f;
  auto array_at = [&](const char* key) -> const json* {
    const auto it = j.find(key);
    if (it == j.end()) return nullptr;
    if (!it->is_array()) throw InputError(path + "." + key + ": must be an array");
    return &*it;
  };
  // The limit before any entry is read: a schedule far past it is refused at once.
  std::size_t entries = 0;
  for (const char* key : {"latency_spikes", "partitions", "deaths", "sensor_failures"})
    if (const json* a = array_at(key)) entries += a->size();
  if (entries > kMaxFaultEntries) throw InputError(path + ": " + too_many_entries(entries));
  if (const auto it = j.find("burst"); it != j.end()) {
    const std::string p = path + ".burst";
    known_keys(*it, {"p_enter_bad", "p_leave_bad", "loss_good", "loss_bad"}, p);
    BurstLoss b;
    b.p_enter_bad = number_at(field(*it, "p_enter_bad", p), p + ".p_enter_bad");
    b.p_leave_bad = number_at(field(*it, "p_leave_bad", p), p + ".p_leave_bad");
    if (it->contains("loss_good")) b.loss_good = number_at(it->at("loss_good"), p + ".loss_good");
    if (it->contains("loss_bad")) b.loss_bad = number_at(it->at("loss_bad"), p + ".loss_bad");
    f.burst = b;
  }
  if (const json* a = array_at("latency_spikes")) {
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string p = path + ".latency_spikes[" + std::to_string(i) + "]";
      const json& x = (*a)[i];
      known_keys(x, {"at", "duration", "extra"}, p);
      f.spikes.push_back({number_at(field(x, "at", p), p + ".at"), number_at(field(x, "duration", p), p + ".duration"),
                          number_at(field(x, "extra", p), p + ".extra")});
    }
  }
  if (const json* a = array_at("partitions")) {
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string p = path + ".partitions[" + std::to_string(i) + "]";
      const json& x = (*a)[i];
      known_keys(x, {"robots", "at", "heal_at"}, p);
      Partition q;
      const json& rs = field(x, "robots", p);
      if (!rs.is_array()) throw InputError(p + ".robots: must be an array of robot ids");
      for (std::size_t k = 0; k < rs.size(); ++k) {
        const std::string rp = p + ".robots[" + std::to_string(k) + "]";
        if (!rs[k].is_string()) throw InputError(rp + ": must be a robot id");
        q.robots.push_back(robot_named(rs[k].get<std::string>(), sc, rp));
      }
      q.at = number_at(field(x, "at", p), p + ".at");
      if (x.contains("heal_at")) q.heal_at = number_at(x.at("heal_at"), p + ".heal_at");
      f.partitions.push_back(std::move(q));
    }
  }
  auto robot_at = [&](const json& x, const std::string& p) {
    const json& r = field(x, "robot", p);
    if (!r.is_string()) throw InputError(p + ".robot: must be a robot id");
    return robot_named(r.get<std::string>(), sc, p + ".robot");
  };
  auto when_of = [&](const json& x, const std::string& p) {
    const auto d = x.find("delay");
    if (d != x.end() && !field(x, "at", p).is_string()) throw InputError(p + ".delay: only with a moment in at");
    return when_at(field(x, "at", p), p + ".at", d == x.end() ? nullptr : &*d);
  };
  if (const json* a = array_at("deaths")) {
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string p = path + ".deaths[" + std::to_string(i) + "]";
      const json& x = (*a)[i];
      known_keys(x, {"robot", "at", "delay", "revive_after"}, p);
      RobotDeath d;
      d.robot = robot_at(x, p);
      d.when = when_of(x, p);
      if (x.contains("revive_after")) d.revive_after = number_at(x.at("revive_after"), p + ".revive_after");
      f.deaths.push_back(d);
    }
  }
  if (const json* a = array_at("sensor_failures")) {
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string p = path + ".sensor_failures[" + std::to_string(i) + "]";
      const json& x = (*a)[i];
      known_keys(x, {"robot", "sensor", "at", "delay"}, p);
      SensorFailure s;
      s.robot = robot_at(x, p);
      const json& sn = field(x, "sensor", p);
      if (!sn.is_string()) throw InputError(p + ".sensor: must be a sensor name");
      s.sensor = sensor_of(s.robot, sn.get<std::string>(), sc, p + ".sensor");
      s.when = when_of(x, p);
      f.sensor_failures.push_back(s);
    }
  }
  if (const auto it = j.find("base_death"); it != j.end()) {
    const std::string p = path + ".base_death";
    known_keys(*it, {"at", "delay"}, p);
    f.base_death = when_of(*it, p);
  }
  // Ranges, with the file's path instead of "faults".
  if (std::string e = f.validate(static_cast<int>(sc.team.size())); !e.empty())
    throw InputError(path + e.substr(std::string_view("faults").size()));
  return f;
}

When parse_when(std::string_view text, const std::string& flag) {
  When w;
  const auto plus = text.find('+');
  const std::string_view head = text.substr(0, plus);
  if (const auto m = parse_moment(head)) {
    w.moment = m;
    if (plus != std::string_view::npos) w.seconds = parse_number(text.substr(plus + 1), flag + " delay after " + std::string(head));
  } else {
    try {
      w.seconds = parse_number(text, flag);
    } catch (const InputError&) {
      throw InputError(flag + ": '" + std::string(text.substr(0, 60)) +
                       "' is neither seconds nor MOMENT[+SECONDS] (before_negotiation, mid_negotiation, after_confirm, during_execution)");
    }
  }
  throw_if(check_when(w, flag));
  return w;
}

RobotDeath parse_kill(std::string_view text, const Scenario& sc, const std::string& flag) {
  const auto at = text.find('@');
  if (at == std::string_view::npos) throw InputError(flag + ": '" + std::string(text.substr(0, 60)) + "' is not ROBOT@WHEN[~REVIVE_AFTER]");
  RobotDeath d;
  d.robot = robot_named(text.substr(0, at), sc, flag);
  std::string_view rest = text.substr(at + 1);
  const auto tilde = rest.find('~');
  if (tilde != std::string_view::npos) {
    d.revive_after = parse_number(rest.substr(tilde + 1), flag + " revive_after");
    throw_if(check_seconds(*d.revive_after, flag + " revive_after", true));
    rest = rest.substr(0, tilde);
  }
  d.when = parse_when(rest, flag);
  return d;
}

SensorFailure parse_sensor_fail(std::string_view text, const Scenario& sc, const std::string& flag) {
  const auto colon = text.find(':');
  const auto at = text.find('@');
  if (colon == std::string_view::npos || at == std::string_view::npos || at < colon)
    throw InputError(flag + ": '" + std::string(text.substr(0, 60)) + "' is not ROBOT:SENSOR@WHEN");
  SensorFailure s;
  s.robot = robot_named(text.substr(0, colon), sc, flag);
  s.sensor = sensor_of(s.robot, text.substr(colon + 1, at - colon - 1), sc, flag);
  s.when = parse_when(text.substr(at + 1), flag);
  return s;
}

Partition parse_partition(std::string_view text, const Scenario& sc, const std::string& flag) {
  const auto at = text.find('@');
  if (at == std::string_view::npos) throw InputError(flag + ": '" + std::string(text.substr(0, 60)) + "' is not R1,R2,...@AT[-HEAL]");
  Partition q;
  std::string_view names = text.substr(0, at);
  while (!names.empty()) {
    const auto comma = names.find(',');
    q.robots.push_back(robot_named(names.substr(0, comma), sc, flag));
    if (comma == std::string_view::npos) break;
    names = names.substr(comma + 1);
  }
  std::string_view times = text.substr(at + 1);
  const auto dash = times.find('-');
  q.at = parse_number(times.substr(0, dash), flag + " at");
  if (dash != std::string_view::npos) q.heal_at = parse_number(times.substr(dash + 1), flag + " heal");
  FaultSchedule one;
  one.partitions.push_back(q);
  if (std::string e = one.validate(static_cast<int>(sc.team.size())); !e.empty()) throw InputError(flag + ": " + e.substr(e.find(']') + 2));
  return q;
}

LatencySpike parse_spike(std::string_view text, const std::string& flag) {
  const auto plus = text.find('+');
  const auto colon = text.find(':');
  if (plus == std::string_view::npos || colon == std::string_view::npos || colon < plus)
    throw InputError(flag + ": '" + std::string(text.substr(0, 60)) + "' is not AT+DURATION:EXTRA (seconds)");
  LatencySpike s{parse_number(text.substr(0, plus), flag + " at"),
                 parse_number(text.substr(plus + 1, colon - plus - 1), flag + " duration"),
                 parse_number(text.substr(colon + 1), flag + " extra")};
  FaultSchedule one;
  one.spikes.push_back(s);
  if (std::string e = one.validate(0); !e.empty()) throw InputError(flag + ": " + e.substr(e.find(']') + 2));
  return s;
}

BurstLoss parse_burst(std::string_view text, const std::string& flag) {
  std::vector<double> v;
  std::string_view rest = text;
  while (true) {
    const auto comma = rest.find(',');
    v.push_back(parse_number(rest.substr(0, comma), flag));
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  if (v.size() < 2 || v.size() > 4)
    throw InputError(flag + ": '" + std::string(text.substr(0, 60)) + "' is not P_ENTER_BAD,P_LEAVE_BAD[,LOSS_BAD[,LOSS_GOOD]]");
  BurstLoss b;
  b.p_enter_bad = v[0];
  b.p_leave_bad = v[1];
  if (v.size() > 2) b.loss_bad = v[2];
  if (v.size() > 3) b.loss_good = v[3];
  FaultSchedule one;
  one.burst = b;
  if (std::string e = one.validate(0); !e.empty()) throw InputError(flag + ": " + e.substr(std::string_view("faults.burst.").size()));
  return b;
}

}  // namespace asymtre::core

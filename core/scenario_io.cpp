#include "asymtre/core/scenario_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string_view>
#include <unordered_map>
#include <unordered_set>

#include "asymtre/core/fault_schedule.hpp"
#include "asymtre/core/json_read.hpp"
#include "asymtre/core/world_spec.hpp"

namespace asymtre::core {

namespace {

using json = nlohmann::json;

using namespace json_read;

// ---------------------------------------------------------------------------------------------
// Strict text parsing: a DOM builder for nlohmann's (iterative) SAX parser that rejects duplicate
// keys (with their path) as it inserts them, limits the nesting depth and keeps the byte offset
// of syntax errors.

class StrictSax {
 public:
  explicit StrictSax(json& root) : root_(root) {}

  bool null() { return place(json(nullptr)) != nullptr; }
  bool boolean(bool v) { return place(json(v)) != nullptr; }
  bool number_integer(json::number_integer_t v) { return place(json(v)) != nullptr; }
  bool number_unsigned(json::number_unsigned_t v) { return place(json(v)) != nullptr; }
  bool number_float(json::number_float_t v, const json::string_t& /*text*/) { return place(json(v)) != nullptr; }
  bool string(json::string_t& v) { return place(json(std::move(v))) != nullptr; }
  bool binary(json::binary_t& v) { return place(json::binary(std::move(v))) != nullptr; }
  bool start_object(std::size_t /*size*/) {
    if (too_deep()) return false;
    json* j = place(json::object());
    frames_.push_back(Frame{j});
    return true;
  }
  bool key(json::string_t& k) {
    Frame& f = frames_.back();
    auto& obj = *f.value->get_ptr<json::object_t*>();
    auto [it, inserted] = obj.try_emplace(k);
    f.key = &it->first;
    if (!inserted) {
      duplicate_ = path() + ": duplicate key";
      return false;
    }
    f.element = &it->second;
    return true;
  }
  bool end_object() {
    frames_.pop_back();
    return true;
  }
  bool start_array(std::size_t /*size*/) {
    if (too_deep()) return false;
    json* j = place(json::array());
    Frame f{j};
    f.array = true;
    frames_.push_back(f);
    return true;
  }
  bool end_array() {
    frames_.pop_back();
    return true;
  }
  template <class Exception>
  bool parse_error(std::size_t position, const std::string& /*last_token*/, const Exception& ex) {
    syntax_position_ = position;
    syntax_message_ = ex.what();
    syntax_error_ = true;
    return false;
  }

  bool syntax_error() const { return syntax_error_; }
  std::size_t syntax_position() const { return syntax_position_; }
  const std::string& syntax_message() const { return syntax_message_; }
  const std::string& duplicate() const { return duplicate_; }
  bool depth_exceeded() const { return depth_exceeded_; }

 private:
  // An open array or object. Pointers stay valid: a container does not grow while a child of
  // it is open, and object elements do not move.
  struct Frame {
    json* value = nullptr;
    bool array = false;
    std::size_t next = 0;              // arrays: index of the next element
    std::size_t current = 0;           // arrays: index of the element being read
    const std::string* key = nullptr;  // objects: key being read
    json* element = nullptr;           // objects: its value
  };

  // Stores a value where the parser is; returns it.
  json* place(json&& v) {
    if (frames_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    Frame& f = frames_.back();
    if (f.array) {
      f.current = f.next++;
      auto& a = *f.value->get_ptr<json::array_t*>();
      a.push_back(std::move(v));
      return &a.back();
    }
    *f.element = std::move(v);
    return f.element;
  }

  // A new array or object would be nested deeper than kMaxJsonDepth (nlohmann's parser is
  // iterative, but copying, comparing and printing a json value recurse).
  bool too_deep() {
    if (frames_.size() < kMaxJsonDepth) return false;
    depth_exceeded_ = true;
    return true;
  }

  std::string path() const {
    std::string p;
    for (const Frame& f : frames_) p = f.array ? at_index(p, f.current) : child(p, *f.key);
    return p;
  }

  json& root_;
  std::vector<Frame> frames_;
  bool syntax_error_ = false;
  std::size_t syntax_position_ = 0;
  std::string syntax_message_;
  std::string duplicate_;
  bool depth_exceeded_ = false;
};

// "[json.exception.parse_error.101] parse error at line 2, column 8: syntax error ..." -> the
// part after the location, which we compute ourselves.
std::string strip_nlohmann_prefix(std::string m) {
  if (!m.empty() && m.front() == '[') {
    const auto close = m.find("] ");
    if (close != std::string::npos) m = m.substr(close + 2);
  }
  if (m.rfind("parse error", 0) == 0) {
    const auto colon = m.find(": ");
    if (colon != std::string::npos) m = m.substr(colon + 2);
  }
  return m;
}

// Line and column (1-based) of the byte nlohmann read last (position = bytes read so far).
std::pair<std::size_t, std::size_t> line_column(const std::string& text, std::size_t position) {
  if (position == 0) position = 1;
  const std::size_t prefix = std::min(position - 1, text.size());
  std::size_t line = 1, line_start = 0;
  for (std::size_t i = 0; i < prefix; ++i)
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  return {line, position - line_start};
}

// ---------------------------------------------------------------------------------------------
// Scenario reading

constexpr const char* kTableIMotorOnly = "is produced only by motor schemas (Table I: MS output feeds actuators only)";

class ScenarioReader {
 public:
  explicit ScenarioReader(const json& root) : root_(root) {}

  Scenario read() {
    expect_object(root_, "");
    check_keys(root_, "", {"name", "levels", "information", "schemas", "robot_types", "team", "task", "parameters", "world", "faults"});
    s_.name = get_name(require(root_, "", "name"), "name");
    if (const json* l = find_key(root_, "levels")) read_levels(*l);
    read_information(require(root_, "", "information"));
    read_schemas(require(root_, "", "schemas"));
    check_table_one();
    read_robot_types(require(root_, "", "robot_types"));
    assign_sensors();
    read_team(require(root_, "", "team"));
    read_task(require(root_, "", "task"));
    read_parameters(require(root_, "", "parameters"));
    // The sections after the team: they name its robots and sensors.
    if (const json* w = find_key(root_, "world")) s_.world = world_section(*w, s_);
    if (const json* f = find_key(root_, "faults")) s_.faults = parse_fault_schedule(expect_object(*f, "faults"), s_, "faults");
    return std::move(s_);
  }

 private:
  // Schemas as read, before sensor ids exist and before inputs are sorted (Table I messages
  // point at the positions as written).
  struct RawSchema {
    std::vector<std::string> sensors;
    std::vector<std::vector<InfoId>> inputs;
  };

  void read_levels(const json& j) {
    expect_object(j, "levels");
    check_keys(j, "levels", {"cost", "probability"});
    Levels l;
    l.cost.clear();
    l.probability.clear();
    const json& c = expect_object(require(j, "levels", "cost"), "levels.cost");
    for (auto it = c.begin(); it != c.end(); ++it) {
      const std::string p = child("levels.cost", it.key());
      if (it.key().empty()) fail(p, "level name must not be empty");
      l.cost[it.key()] = get_nonnegative(it.value(), p);
    }
    const json& pr = expect_object(require(j, "levels", "probability"), "levels.probability");
    for (auto it = pr.begin(); it != pr.end(); ++it) {
      const std::string p = child("levels.probability", it.key());
      if (it.key().empty()) fail(p, "level name must not be empty");
      l.probability[it.key()] = get_probability(it.value(), p);
    }
    s_.levels = std::move(l);
  }

  void read_information(const json& j) {
    expect_object(j, "information");
    if (j.size() > static_cast<std::size_t>(kMaxInformationTypes))
      fail("information",
           "at most " + std::to_string(kMaxInformationTypes) + " information types are supported, got " + std::to_string(j.size()));
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string p = child("information", it.key());
      if (it.key().empty()) fail(p, "name must not be empty");
      expect_object(it.value(), p);
      check_keys(it.value(), p, {"description", "relational"});
      InformationType t;
      t.name = it.key();
      if (const json* d = find_key(it.value(), "description")) t.description = get_string(*d, child(p, "description"));
      if (const json* r = find_key(it.value(), "relational")) t.relational = get_bool(*r, child(p, "relational"));
      info_ids_[t.name] = static_cast<InfoId>(s_.information.size());
      s_.information.push_back(std::move(t));
    }
  }

  InfoId info(const json& j, const std::string& path) {
    const std::string n = get_name(j, path);
    auto it = info_ids_.find(n);
    if (it == info_ids_.end()) fail(path, "unknown information type " + quote(n));
    return it->second;
  }

  Quantity quantity(const json& j, const std::string& path, bool is_cost) {
    Quantity q;
    if (j.is_string()) {
      const std::string n = j.get<std::string>();
      const auto& levels = is_cost ? s_.levels.cost : s_.levels.probability;
      auto it = levels.find(n);
      if (it == levels.end()) fail(path, std::string("unknown ") + (is_cost ? "cost" : "probability") + " level " + quote(n));
      q.value = it->second;
      q.level = n;
      return q;
    }
    if (!j.is_number()) fail(path, "expected a number or a level name, got " + type_of(j));
    q.value = is_cost ? get_nonnegative(j, path) : get_probability(j, path);
    return q;
  }

  void read_schemas(const json& j) {
    expect_object(j, "schemas");
    // Ids first, so that nothing depends on the order the checks below run in.
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (it.key().empty()) fail(child("schemas", it.key()), "name must not be empty");
      schema_ids_[it.key()] = static_cast<SchemaId>(schema_ids_.size());
    }
    for (auto it = j.begin(); it != j.end(); ++it) read_schema(it.key(), it.value());
  }

  void read_schema(const std::string& name, const json& j) {
    const std::string p = child("schemas", name);
    expect_object(j, p);
    check_keys(j, p, {"kind", "sensors", "inputs", "outputs", "transfers", "cost", "probability"});
    Schema sc;
    sc.name = name;
    const std::string kp = child(p, "kind");
    const std::string kind = get_string(require(j, p, "kind"), kp);
    if (kind == "PS") sc.kind = SchemaKind::kPS;
    else if (kind == "CS") sc.kind = SchemaKind::kCS;
    else if (kind == "MS") sc.kind = SchemaKind::kMS;
    else fail(kp, "must be \"PS\", \"CS\" or \"MS\", got " + quote(kind));

    // Table I: only a CS connects robots; PS and MS connect within a robot.
    if (sc.kind == SchemaKind::kCS) {
      for (const char* k : {"inputs", "outputs"})
        if (find_key(j, k)) fail(child(p, k), "not allowed for a CS (use transfers)");
    } else if (find_key(j, "transfers")) {
      fail(child(p, "transfers"),
           std::string("not allowed for a ") + to_string(sc.kind) + " (only a CS transfers information between robots)");
    }

    RawSchema raw;
    raw.sensors = get_name_list(require(j, p, "sensors"), child(p, "sensors"), "sensor");

    if (sc.kind != SchemaKind::kCS) {
      const std::string ip = child(p, "inputs");
      const json& in = expect_array(require(j, p, "inputs"), ip);
      if (in.empty()) fail(ip, "must list at least one alternative ([[]] = no inputs)");
      for (std::size_t a = 0; a < in.size(); ++a) {
        const std::string ap = at_index(ip, a);
        expect_array(in[a], ap);
        std::vector<InfoId> alt;
        for (std::size_t b = 0; b < in[a].size(); ++b) {
          const std::string bp = at_index(ap, b);
          const InfoId id = info(in[a][b], bp);
          if (std::find(alt.begin(), alt.end(), id) != alt.end())
            fail(bp, "duplicate information type " + quote(s_.information[static_cast<std::size_t>(id)].name));
          alt.push_back(id);
        }
        raw.inputs.push_back(std::move(alt));
      }
      const std::string op = child(p, "outputs");
      const json& out = expect_array(require(j, p, "outputs"), op);
      if (out.empty()) fail(op, "must not be empty");
      for (std::size_t b = 0; b < out.size(); ++b) {
        const std::string bp = at_index(op, b);
        const InfoId id = info(out[b], bp);
        if (std::find(sc.outputs.begin(), sc.outputs.end(), id) != sc.outputs.end())
          fail(bp, "duplicate information type " + quote(s_.information[static_cast<std::size_t>(id)].name));
        sc.outputs.push_back(id);
      }
      std::sort(sc.outputs.begin(), sc.outputs.end());
    } else {
      const std::string tp = child(p, "transfers");
      const json& tr = expect_object(require(j, p, "transfers"), tp);
      if (tr.empty()) fail(tp, "must not be empty");
      for (auto it = tr.begin(); it != tr.end(); ++it) {
        const std::string ep = child(tp, it.key());
        auto sent = info_ids_.find(it.key());
        if (sent == info_ids_.end()) fail(ep, "unknown information type " + quote(it.key()));
        sc.transfers.emplace_back(sent->second, info(it.value(), ep));
      }
      std::sort(sc.transfers.begin(), sc.transfers.end());
    }
    sc.cost = quantity(require(j, p, "cost"), child(p, "cost"), true);
    sc.probability = quantity(require(j, p, "probability"), child(p, "probability"), false);
    s_.schemas.push_back(std::move(sc));
    raw_.push_back(std::move(raw));
  }

  // Table I (connection constraints). PS/MS without transfers and CS without inputs/outputs
  // are checked per schema above; here: MS output feeds actuators only, so an information type
  // only motor schemas produce can feed no schema and no CS.
  void check_table_one() {
    std::vector<char> by_ms(s_.information.size(), 0), by_other(s_.information.size(), 0);
    for (const Schema& sc : s_.schemas) {
      for (InfoId o : sc.outputs) (sc.kind == SchemaKind::kMS ? by_ms : by_other)[static_cast<std::size_t>(o)] = 1;
      for (const auto& [sent, received] : sc.transfers) by_other[static_cast<std::size_t>(received)] = 1;
    }
    auto motor_only = [&](InfoId i) { return by_ms[static_cast<std::size_t>(i)] && !by_other[static_cast<std::size_t>(i)]; };
    for (std::size_t k = 0; k < s_.schemas.size(); ++k) {
      Schema& sc = s_.schemas[k];
      const std::string p = child("schemas", sc.name);
      const auto& inputs = raw_[k].inputs;
      for (std::size_t a = 0; a < inputs.size(); ++a)
        for (std::size_t b = 0; b < inputs[a].size(); ++b)
          if (motor_only(inputs[a][b]))
            fail(at_index(at_index(child(p, "inputs"), a), b),
                 quote(s_.information[static_cast<std::size_t>(inputs[a][b])].name) + " " + kTableIMotorOnly);
      for (const auto& [sent, received] : sc.transfers)
        if (motor_only(sent)) {
          const std::string& n = s_.information[static_cast<std::size_t>(sent)].name;
          fail(child(child(p, "transfers"), n), quote(n) + " " + kTableIMotorOnly);
        }
      // Canonical form: each alternative sorted; the same alternative twice is a mistake.
      std::vector<std::vector<InfoId>> sorted;
      for (std::size_t a = 0; a < inputs.size(); ++a) {
        std::vector<InfoId> alt = inputs[a];
        std::sort(alt.begin(), alt.end());
        auto same = std::find(sorted.begin(), sorted.end(), alt);
        if (same != sorted.end())
          fail(at_index(child(p, "inputs"), a), "duplicate alternative (same as inputs[" + std::to_string(same - sorted.begin()) + "])");
        sorted.push_back(std::move(alt));
      }
      sc.inputs = std::move(sorted);
    }
  }

  void read_robot_types(const json& j) {
    expect_object(j, "robot_types");
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string p = child("robot_types", it.key());
      if (it.key().empty()) fail(p, "name must not be empty");
      expect_object(it.value(), p);
      check_keys(it.value(), p, {"sensors", "schemas"});
      RobotType t;
      t.name = it.key();
      type_sensors_.push_back(get_name_list(require(it.value(), p, "sensors"), child(p, "sensors"), "sensor"));
      const std::string sp = child(p, "schemas");
      const auto names = get_name_list(require(it.value(), p, "schemas"), sp, "schema");
      for (std::size_t i = 0; i < names.size(); ++i) {
        auto f = schema_ids_.find(names[i]);
        if (f == schema_ids_.end()) fail(at_index(sp, i), "unknown schema " + quote(names[i]));
        t.schemas.push_back(f->second);
      }
      std::sort(t.schemas.begin(), t.schemas.end());
      type_ids_[t.name] = static_cast<TypeId>(s_.robot_types.size());
      s_.robot_types.push_back(std::move(t));
    }
  }

  // Sensor ids: index in the sorted set of every sensor name a schema or a type mentions.
  void assign_sensors() {
    std::set<std::string> all;
    for (const RawSchema& r : raw_) all.insert(r.sensors.begin(), r.sensors.end());
    for (const auto& ts : type_sensors_) all.insert(ts.begin(), ts.end());
    s_.sensors.assign(all.begin(), all.end());
    auto ids = [&](const std::vector<std::string>& names) {
      std::vector<SensorId> v;
      for (const auto& n : names)
        v.push_back(static_cast<SensorId>(std::lower_bound(s_.sensors.begin(), s_.sensors.end(), n) - s_.sensors.begin()));
      std::sort(v.begin(), v.end());
      return v;
    };
    for (std::size_t k = 0; k < s_.schemas.size(); ++k) s_.schemas[k].sensors = ids(raw_[k].sensors);
    for (std::size_t k = 0; k < s_.robot_types.size(); ++k) s_.robot_types[k].sensors = ids(type_sensors_[k]);
  }

  std::pair<double, double> point(const json& j, const std::string& path) {
    if (!j.is_array() || j.size() != 2)
      fail(path, "expected [x, y], got " + (j.is_array() ? "an array of " + std::to_string(j.size()) : type_of(j)));
    return {get_number(j[0], at_index(path, 0)), get_number(j[1], at_index(path, 1))};
  }

  void read_team(const json& j) {
    expect_array(j, "team");
    if (j.empty()) fail("team", "must not be empty");
    std::unordered_set<std::string_view> seen;  // views of the ids in `j`
    seen.reserve(j.size());
    std::unordered_map<std::string, std::size_t> folded_ids;  // lower-cased id -> team index
    folded_ids.reserve(j.size());
    s_.team.reserve(j.size());
    for (std::size_t i = 0; i < j.size(); ++i) {
      const std::string p = at_index("team", i);
      const json& e = expect_object(j[i], p);
      check_keys(e, p, {"id", "type", "start", "goal", "overrides"});
      Robot r;
      const json& id = require(e, p, "id");
      r.id = get_name(id, child(p, "id"));
      if (const std::string why = robot_id_problem(r.id); !why.empty()) fail(child(p, "id"), why);
      if (!seen.insert(id.get_ref<const std::string&>()).second) fail(child(p, "id"), "duplicate robot id " + quote(r.id));
      // Look-alikes: ids equal up to ASCII letter case are rejected, naming the first one.
      std::string folded = r.id;
      for (char& c : folded)
        if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
      if (auto [f, fresh] = folded_ids.emplace(std::move(folded), i); !fresh)
        fail(child(p, "id"), "robot id " + quote(r.id) + " differs from " + at_index("team", f->second) + ".id " +
                                 quote(s_.team[f->second].id) + " only in letter case (look-alike ids are rejected)");
      const std::string tp = child(p, "type");
      const std::string type = get_name(require(e, p, "type"), tp);
      auto t = type_ids_.find(type);
      if (t == type_ids_.end()) fail(tp, "unknown robot type " + quote(type));
      r.type = t->second;
      if (const json* v = find_key(e, "start")) r.start = point(*v, child(p, "start"));
      if (const json* v = find_key(e, "goal")) r.goal = point(*v, child(p, "goal"));
      if (const json* v = find_key(e, "overrides")) {
        const std::string op = child(p, "overrides");
        expect_object(*v, op);
        const RobotType& rt = s_.robot_types[static_cast<std::size_t>(r.type)];
        for (auto it = v->begin(); it != v->end(); ++it) {
          const std::string sp = child(op, it.key());
          auto sid = schema_ids_.find(it.key());
          if (sid == schema_ids_.end()) fail(sp, "unknown schema " + quote(it.key()));
          if (!std::binary_search(rt.schemas.begin(), rt.schemas.end(), sid->second))
            fail(sp, "robot type " + quote(rt.name) + " has no schema " + quote(it.key()));
          expect_object(it.value(), sp);
          check_keys(it.value(), sp, {"cost", "probability"});
          if (it.value().empty()) fail(sp, "must set cost or probability");
          SchemaOverride o;
          if (const json* c = find_key(it.value(), "cost")) o.cost = quantity(*c, child(sp, "cost"), true);
          if (const json* pr = find_key(it.value(), "probability")) o.probability = quantity(*pr, child(sp, "probability"), false);
          r.overrides[sid->second] = std::move(o);
        }
      }
      s_.team.push_back(std::move(r));
    }
  }

  void read_task(const json& j) {
    const auto names = get_name_list(j, "task", "schema");
    if (names.empty()) fail("task", "must not be empty");
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string p = at_index("task", i);
      auto f = schema_ids_.find(names[i]);
      if (f == schema_ids_.end()) fail(p, "unknown schema " + quote(names[i]));
      if (s_.schemas[static_cast<std::size_t>(f->second)].kind != SchemaKind::kMS) fail(p, quote(names[i]) + " is not a motor schema");
      s_.task.push_back(f->second);
    }
    std::sort(s_.task.begin(), s_.task.end());
  }

  void read_parameters(const json& j) {
    const std::string p = "parameters";
    expect_object(j, p);
    check_keys(j, p, {"w", "max_to_help", "max_coalition_size", "coalition_penalty", "timeouts"});
    Parameters& q = s_.parameters;
    q = Parameters{};
    q.w = get_probability(require(j, p, "w"), "parameters.w");
    {
      const json& k = require(j, p, "max_to_help");
      q.max_to_help = get_int(k, "parameters.max_to_help");
      if (q.max_to_help < 0) fail("parameters.max_to_help", "must be >= 0, got " + shown(k));
    }
    if (const json* m = find_key(j, "max_coalition_size"); m != nullptr && !m->is_null()) {
      if (!m->is_number()) fail("parameters.max_coalition_size", "expected an integer or null, got " + type_of(*m));
      const int v = get_int(*m, "parameters.max_coalition_size");
      if (v < 1) fail("parameters.max_coalition_size", "must be >= 1 or null, got " + shown(*m));
      q.max_coalition_size = v;
    }
    if (const json* c = find_key(j, "coalition_penalty")) q.coalition_penalty = get_nonnegative(*c, "parameters.coalition_penalty");
    if (const json* t = find_key(j, "timeouts")) {
      const std::string tp = "parameters.timeouts";
      expect_object(*t, tp);
      check_keys(*t, tp, {"reply", "request_window", "confirmation"});
      // The methods' own timeout flags take the same range, so a scenario cannot pass where
      // the flag would not (a 0.4 µs reply timeout rounded to 0 ticks failed only at solve).
      auto timeout = [&](const json& v, const std::string& path) {
        const double x = get_number(v, path);
        if (!(x >= kMinTimeout && x <= kMaxSeconds)) fail(path, "must be in [0.001, 1e6] seconds, got " + shown(v));
        return x;
      };
      if (const json* v = find_key(*t, "reply")) q.timeouts.reply = timeout(*v, tp + ".reply");
      if (const json* v = find_key(*t, "request_window")) q.timeouts.request_window = timeout(*v, tp + ".request_window");
      const json* confirmation = find_key(*t, "confirmation");
      if (confirmation) q.timeouts.confirmation = timeout(*confirmation, tp + ".confirmation");
      // A helper holds its offer for the confirmation timeout from its reply; the requester ranks
      // a reply timeout after its request: a shorter hold expires before every confirmation.
      if (q.timeouts.confirmation <= q.timeouts.reply) {
        const std::string why = " s: every offer would expire before the requester ranks), got ";
        if (confirmation)
          fail(tp + ".confirmation",
               "must be longer than the reply timeout (" + json(q.timeouts.reply).dump() + why + json(q.timeouts.confirmation).dump());
        fail(tp + ".reply", "must be shorter than the confirmation timeout (" + json(q.timeouts.confirmation).dump() + why +
                                json(q.timeouts.reply).dump());
      }
    }
  }

  const json& root_;
  Scenario s_;
  std::map<std::string, InfoId> info_ids_;
  std::map<std::string, SchemaId> schema_ids_;
  std::map<std::string, TypeId> type_ids_;
  std::vector<RawSchema> raw_;
  std::vector<std::vector<std::string>> type_sensors_;
};

// ---------------------------------------------------------------------------------------------
// Writing

json quantity_json(const Quantity& q) {
  if (!q.level.empty()) return q.level;
  return q.value;
}

template <class Ids, class NameOf>
json names(const Ids& ids, NameOf&& name_of) {
  json a = json::array();
  for (auto id : ids) a.push_back(name_of(id));
  return a;
}

std::string checked_name(const std::vector<InformationType>& v, InfoId i) {
  if (i < 0 || static_cast<std::size_t>(i) >= v.size())
    throw std::invalid_argument("to_json: information id " + std::to_string(i) + " out of range");
  return v[static_cast<std::size_t>(i)].name;
}

std::string checked_schema(const std::vector<Schema>& v, SchemaId i) {
  if (i < 0 || static_cast<std::size_t>(i) >= v.size())
    throw std::invalid_argument("to_json: schema id " + std::to_string(i) + " out of range");
  return v[static_cast<std::size_t>(i)].name;
}

}  // namespace

// -----------------------------------------------------------------------------------------------

json parse_json_text(const std::string& text) {
  json root;
  StrictSax sax(root);
  const bool ok = json::sax_parse(text, &sax, json::input_format_t::json, true, false);
  // nlohmann ends the input at a NUL byte; JSON allows none (not even inside strings), so one
  // the parser reached is an error of its own, wherever it is.
  const std::size_t nul = text.find('\0');
  if (nul != std::string::npos && (ok || (sax.syntax_error() && sax.syntax_position() > nul))) {
    const auto [line, column] = line_column(text, nul + 1);
    throw InputError("line " + std::to_string(line) + ", column " + std::to_string(column) + ": NUL byte at byte offset " +
                     std::to_string(nul) + " (JSON text cannot contain one)");
  }
  if (ok) return root;
  if (!sax.duplicate().empty()) throw InputError(sax.duplicate());
  if (sax.depth_exceeded()) throw InputError("nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  if (sax.syntax_error()) {
    const auto [line, column] = line_column(text, sax.syntax_position());
    throw InputError("line " + std::to_string(line) + ", column " + std::to_string(column) + ": " +
                     strip_nlohmann_prefix(sax.syntax_message()));
  }
  throw InputError("line 1, column 1: unreadable JSON");
}

namespace {

std::string size_limit_text(std::size_t max_bytes) {
  constexpr std::size_t kMiB = std::size_t{1} << 20;
  if (max_bytes >= kMiB && max_bytes % kMiB == 0) return std::to_string(max_bytes / kMiB) + " MiB";
  return std::to_string(max_bytes) + " bytes";
}

[[noreturn]] void too_large(const std::string& name, std::size_t max_bytes) {
  throw InputError(name + ": larger than " + size_limit_text(max_bytes) + " (the input size limit)");
}

}  // namespace

namespace {

std::string read_stream(std::istream& in, const std::string& name, std::size_t max_bytes, std::size_t expected) {
  std::string text;
  text.reserve(std::min(expected, max_bytes));
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    const auto got = static_cast<std::size_t>(in.gcount());
    if (got > max_bytes - std::min(max_bytes, text.size())) too_large(name, max_bytes);
    text.append(buf, got);
  }
  if (in.bad()) throw InputError(name + ": cannot read");
  return text;
}

}  // namespace

std::string read_text_stream(std::istream& in, const std::string& name, std::size_t max_bytes) {
  return read_stream(in, name, max_bytes, 0);
}

std::string read_text_file(const std::string& path, std::size_t max_bytes) {
  if (path.empty()) throw InputError("empty file name");
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!ec && fs::is_directory(st)) throw InputError(path + ": is a directory");
  std::size_t expected = 0;
  if (!ec && fs::is_regular_file(st)) {  // refuse a large file before reading it
    const auto size = fs::file_size(path, ec);
    if (!ec && size > max_bytes) too_large(path, max_bytes);
    if (!ec) expected = static_cast<std::size_t>(size) + 1;  // + 1: the read that finds the end
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  return read_stream(in, path, max_bytes, expected);
}

Scenario scenario_from_json(const nlohmann::json& j) { return ScenarioReader(j).read(); }

Scenario parse_scenario(const std::string& text) { return scenario_from_json(parse_json_text(text)); }

Scenario load_scenario(const std::string& path) { return parse_scenario(read_text_file(path)); }

nlohmann::json to_json(const Scenario& s) {
  json j = json::object();
  j["name"] = s.name;
  j["levels"] = {{"cost", s.levels.cost}, {"probability", s.levels.probability}};
  auto info_name = [&](InfoId i) { return checked_name(s.information, i); };
  auto schema_name = [&](SchemaId i) { return checked_schema(s.schemas, i); };
  auto sensor_name = [&](SensorId i) {
    if (i < 0 || static_cast<std::size_t>(i) >= s.sensors.size())
      throw std::invalid_argument("to_json: sensor id " + std::to_string(i) + " out of range");
    return s.sensors[static_cast<std::size_t>(i)];
  };

  json info = json::object();
  for (const InformationType& t : s.information) {
    json e = json::object();
    if (!t.description.empty()) e["description"] = t.description;
    if (t.relational) e["relational"] = true;
    info[t.name] = std::move(e);
  }
  j["information"] = std::move(info);

  json schemas = json::object();
  for (const Schema& sc : s.schemas) {
    json e = json::object();
    e["kind"] = to_string(sc.kind);
    e["sensors"] = names(sc.sensors, sensor_name);
    if (sc.kind == SchemaKind::kCS) {
      json t = json::object();
      for (const auto& [sent, received] : sc.transfers) t[info_name(sent)] = info_name(received);
      e["transfers"] = std::move(t);
    } else {
      json in = json::array();
      for (const auto& alt : sc.inputs) in.push_back(names(alt, info_name));
      e["inputs"] = std::move(in);
      e["outputs"] = names(sc.outputs, info_name);
    }
    e["cost"] = quantity_json(sc.cost);
    e["probability"] = quantity_json(sc.probability);
    schemas[sc.name] = std::move(e);
  }
  j["schemas"] = std::move(schemas);

  json types = json::object();
  for (const RobotType& t : s.robot_types)
    types[t.name] = {{"sensors", names(t.sensors, sensor_name)}, {"schemas", names(t.schemas, schema_name)}};
  j["robot_types"] = std::move(types);

  json team = json::array();
  for (const Robot& r : s.team) {
    if (r.type < 0 || static_cast<std::size_t>(r.type) >= s.robot_types.size())
      throw std::invalid_argument("to_json: robot " + r.id + " has an out-of-range type");
    json e = {{"id", r.id}, {"type", s.robot_types[static_cast<std::size_t>(r.type)].name}};
    if (r.start) e["start"] = {r.start->first, r.start->second};
    if (r.goal) e["goal"] = {r.goal->first, r.goal->second};
    if (!r.overrides.empty()) {
      json o = json::object();
      for (const auto& [sid, ov] : r.overrides) {
        json x = json::object();
        if (ov.cost) x["cost"] = quantity_json(*ov.cost);
        if (ov.probability) x["probability"] = quantity_json(*ov.probability);
        o[schema_name(sid)] = std::move(x);
      }
      e["overrides"] = std::move(o);
    }
    team.push_back(std::move(e));
  }
  j["team"] = std::move(team);
  j["task"] = names(s.task, schema_name);

  const Parameters& p = s.parameters;
  j["parameters"] = {
      {"w", p.w},
      {"max_to_help", p.max_to_help},
      {"max_coalition_size", p.max_coalition_size ? json(*p.max_coalition_size) : json(nullptr)},
      {"coalition_penalty", p.coalition_penalty},
      {"timeouts",
       {{"reply", p.timeouts.reply}, {"request_window", p.timeouts.request_window}, {"confirmation", p.timeouts.confirmation}}}};
  if (s.world) j["world"] = to_json(*s.world, s);
  if (s.faults) j["faults"] = s.faults->to_json(s);
  return j;
}

// -----------------------------------------------------------------------------------------------
// Solutions

TeamSolution solution_from_json(const Scenario& s, const nlohmann::json& j) {
  expect_object(j, "");
  check_keys(j, "", {"robots"});
  const json& robots = expect_object(require(j, "", "robots"), "robots");
  // One hash index for this call (s cannot change during it), so an unknown id costs O(1) too.
  std::unordered_map<std::string_view, RobotIdx> robot_index;
  robot_index.reserve(s.team.size());
  for (std::size_t r = 0; r < s.team.size(); ++r) robot_index.try_emplace(s.team[r].id, static_cast<RobotIdx>(r));
  auto find_robot = [&](const std::string& id) {
    const auto it = robot_index.find(id);
    return it == robot_index.end() ? kNoRobot : it->second;
  };
  std::vector<const json*> entry(s.team.size(), nullptr);  // robots[id] by robot index
  for (auto it = robots.begin(); it != robots.end(); ++it) {
    const RobotIdx r = find_robot(it.key());
    if (r < 0) fail(child("robots", it.key()), "unknown robot " + quote(it.key()));
    if (entry[static_cast<std::size_t>(r)] == nullptr) entry[static_cast<std::size_t>(r)] = &it.value();
  }

  auto info = [&](const json& v, const std::string& path) {
    const std::string n = get_name(v, path);
    const InfoId id = s.find_information(n);
    if (id < 0) fail(path, "unknown information type " + quote(n));
    return id;
  };
  auto schema = [&](const json& v, const std::string& path) {
    const std::string n = get_name(v, path);
    const SchemaId id = s.find_schema(n);
    if (id < 0) fail(path, "unknown schema " + quote(n));
    return id;
  };

  TeamSolution out = TeamSolution::all_failed(static_cast<int>(s.team.size()));
  for (std::size_t r = 0; r < s.team.size(); ++r) {
    const std::string& id = s.team[r].id;
    const json* v = entry[r];
    if (v == nullptr) fail("robots", "missing robot " + quote(id));
    if (v->is_null()) continue;  // failed robot
    const std::string p = child("robots", id);
    expect_object(*v, p);
    check_keys(*v, p, {"activate", "receive"});
    Assignment a;
    const std::string ap = child(p, "activate");
    const json& act = expect_array(require(*v, p, "activate"), ap);
    for (std::size_t i = 0; i < act.size(); ++i) {
      const SchemaId sid = schema(act[i], at_index(ap, i));
      if (std::find(a.activate.begin(), a.activate.end(), sid) != a.activate.end())
        fail(at_index(ap, i), "duplicate schema " + quote(act[i].get<std::string>()));
      a.activate.push_back(sid);
    }
    std::sort(a.activate.begin(), a.activate.end());
    const std::string rp = child(p, "receive");
    const json& rec = expect_array(require(*v, p, "receive"), rp);
    for (std::size_t i = 0; i < rec.size(); ++i) {
      const std::string ip = at_index(rp, i);
      expect_object(rec[i], ip);
      check_keys(rec[i], ip, {"info", "sent", "via", "from"});
      Receipt rc;
      rc.item.info = info(require(rec[i], ip, "info"), child(ip, "info"));
      rc.item.sent = info(require(rec[i], ip, "sent"), child(ip, "sent"));
      rc.item.via = schema(require(rec[i], ip, "via"), child(ip, "via"));
      const json& from = require(rec[i], ip, "from");
      // An unknown provider is the validator's to report, not a format error.
      if (!from.is_null()) {
        std::string from_id = get_name(from, child(ip, "from"));
        rc.from = find_robot(from_id);
        if (rc.from < 0) out.unknown_providers[{static_cast<RobotIdx>(r), a.receive.size()}] = std::move(from_id);
      }
      a.receive.push_back(rc);
    }
    out.robots[r] = std::move(a);
  }
  return out;
}

TeamSolution parse_solution(const Scenario& s, const std::string& text) { return solution_from_json(s, parse_json_text(text)); }

TeamSolution load_solution(const Scenario& s, const std::string& path) { return parse_solution(s, read_text_file(path)); }

nlohmann::json to_json(const Scenario& s, const TeamSolution& solution) {
  if (solution.robots.size() != s.team.size())
    throw std::invalid_argument("to_json: solution has " + std::to_string(solution.robots.size()) + " robots, scenario " +
                                std::to_string(s.team.size()));
  json robots = json::object();
  for (std::size_t r = 0; r < s.team.size(); ++r) {
    const auto& a = solution.robots[r];
    if (!a) {
      robots[s.team[r].id] = nullptr;
      continue;
    }
    json act = json::array();
    for (SchemaId sid : a->activate) act.push_back(checked_schema(s.schemas, sid));
    json rec = json::array();
    for (const Receipt& rc : a->receive) {
      const bool known = rc.from >= 0 && static_cast<std::size_t>(rc.from) < s.team.size();
      rec.push_back({{"info", checked_name(s.information, rc.item.info)},
                     {"sent", checked_name(s.information, rc.item.sent)},
                     {"via", checked_schema(s.schemas, rc.item.via)},
                     {"from", known ? json(s.team[static_cast<std::size_t>(rc.from)].id) : json(nullptr)}});
    }
    robots[s.team[r].id] = {{"activate", std::move(act)}, {"receive", std::move(rec)}};
  }
  return {{"robots", std::move(robots)}};
}

}  // namespace asymtre::core

#include "asymtre/compare/params.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "asymtre/core/scenario_io.hpp"

namespace asymtre::compare {

namespace {

using nlohmann::json;

[[noreturn]] void bad(const std::string& key, const std::string& what) { throw ParamError(key, what); }

std::string num(double x) { return json(x).dump(); }

// Long values are cut in messages (a 10 MB value must not be echoed whole).
std::string shown(const json& v) {
  // Replace invalid UTF-8 (a value typed on a command line may hold any bytes).
  std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
  constexpr std::size_t kMax = 60;
  if (s.size() > kMax) s = s.substr(0, kMax) + "…";
  return s;
}

}  // namespace

const char* to_string(ParamType type) {
  switch (type) {
    case ParamType::kNumber:
      return "number";
    case ParamType::kInteger:
      return "integer";
    case ParamType::kBoolean:
      return "boolean";
    case ParamType::kString:
      return "string";
  }
  return "?";
}

std::string ParamSpec::range() const {
  auto bound = [&](double x) {
    if (type != ParamType::kInteger) return num(x);
    return x >= 9.2e18 ? std::string("2^63-1") : std::to_string(static_cast<std::int64_t>(x));
  };
  std::string out = "[";
  out += bound(min);
  out += ", ";
  out += bound(max);
  out += "]";
  return out;
}

std::string ParamSpec::describe() const {
  std::string s = name + " (" + to_string(type);
  if (type == ParamType::kNumber || type == ParamType::kInteger) s += " in " + range();
  if (!default_value.is_null()) s += ", default " + default_value.dump();
  return s + "): " + doc;
}

bool Params::has(const std::string& key) const { return values_.contains(key) && !values_.at(key).is_null(); }
const json& Params::at(const std::string& key) const {
  if (!has(key)) throw std::logic_error("Params: \"" + key + "\" is not set");
  return values_.at(key);
}
double Params::number(const std::string& key) const { return at(key).get<double>(); }
std::int64_t Params::integer(const std::string& key) const { return at(key).get<std::int64_t>(); }
bool Params::boolean(const std::string& key) const { return at(key).get<bool>(); }
std::string Params::string(const std::string& key) const { return at(key).get<std::string>(); }

ParamSet& ParamSet::declare(ParamSpec spec) {
  if (find(spec.name)) throw std::logic_error("ParamSet: \"" + spec.name + "\" declared twice");
  specs_.push_back(std::move(spec));
  return *this;
}
ParamSet& ParamSet::number(std::string name, json d, double min, double max, std::string doc) {
  return declare({std::move(name), ParamType::kNumber, std::move(d), min, max, std::move(doc)});
}
ParamSet& ParamSet::integer(std::string name, json d, std::int64_t min, std::int64_t max, std::string doc) {
  return declare({std::move(name), ParamType::kInteger, std::move(d), static_cast<double>(min), static_cast<double>(max), std::move(doc)});
}
ParamSet& ParamSet::boolean(std::string name, json d, std::string doc) {
  return declare({std::move(name), ParamType::kBoolean, std::move(d), 0, 0, std::move(doc)});
}
ParamSet& ParamSet::string(std::string name, json d, std::string doc) {
  return declare({std::move(name), ParamType::kString, std::move(d), 0, 0, std::move(doc)});
}
ParamSet& ParamSet::add(const ParamSet& other) {
  for (const auto& s : other.specs_) declare(s);
  for (const auto& c : other.constraints_) constraints_.push_back(c);
  return *this;
}

ParamSet& ParamSet::constraint(std::string key, ParamConstraint check) {
  if (!find(key)) throw std::logic_error("ParamSet: constraint on undeclared \"" + key + "\"");
  constraints_.emplace_back(std::move(key), std::move(check));
  return *this;
}

Params ParamSet::validate(const json& given, const std::string& method, const core::Scenario& scenario) const {
  Params p = validate(given, method);
  for (const auto& [key, check] : constraints_)
    if (std::string problem = check(p, scenario); !problem.empty()) bad(key, problem);
  return p;
}

const ParamSpec* ParamSet::find(const std::string& name) const {
  for (const auto& s : specs_)
    if (s.name == name) return &s;
  return nullptr;
}

Params ParamSet::validate(const json& given, const std::string& method) const {
  if (!given.is_object()) throw core::InputError("--param: expected an object of KEY=VALUE");
  json out = json::object();
  for (const auto& s : specs_) out[s.name] = s.default_value;
  for (const auto& [key, v] : given.items()) {
    const ParamSpec* s = find(key);
    if (!s) {
      std::string known;
      for (const auto& x : specs_) known += (known.empty() ? "" : ", ") + x.name;
      bad(key.size() > 60 ? key.substr(0, 60) + "…" : key,
          "unknown parameter for " + method + " (known: " + (known.empty() ? "none" : known) + ")");
    }
    switch (s->type) {
      case ParamType::kNumber: {
        if (!v.is_number()) bad(key, "expected a number, got " + shown(v));
        const double x = v.get<double>();
        if (!(x >= s->min && x <= s->max)) bad(key, "must be in " + s->range() + ", got " + shown(v));
        break;
      }
      case ParamType::kInteger: {
        // Unsigned JSON integers above int64 and floats with a fraction are rejected, not wrapped.
        const bool integral =
            v.is_number_integer() &&
            !(v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()));
        if (!integral) bad(key, "expected an integer in " + s->range() + ", got " + shown(v));
        const auto x = v.get<std::int64_t>();
        if (static_cast<double>(x) < s->min || static_cast<double>(x) > s->max) bad(key, "must be in " + s->range() + ", got " + shown(v));
        break;
      }
      case ParamType::kBoolean:
        if (!v.is_boolean()) bad(key, "expected true or false, got " + shown(v));
        break;
      case ParamType::kString:
        if (!v.is_string()) bad(key, "expected a string, got " + shown(v));
        break;
    }
    out[key] = v;
  }
  return Params(std::move(out));
}

json ParamSet::to_json() const {
  json out = json::array();
  for (const auto& s : specs_) {
    json j{{"name", s.name}, {"type", to_string(s.type)}, {"default", s.default_value}, {"doc", s.doc}};
    if (s.type == ParamType::kNumber || s.type == ParamType::kInteger) {
      j["min"] = s.min;
      j["max"] = s.max;
    }
    out.push_back(std::move(j));
  }
  return out;
}

}  // namespace asymtre::compare

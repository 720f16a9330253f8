// Declared method parameters (in the spirit of OMPL's ParamSet): every parameter a method takes
// has a name, a type, a default, a range and a one-line doc. A method declares them once; the
// CLI's --param KEY=VALUE, `solve --help` and the harness all go through the declaration, so an
// unknown key, a wrong type or an out-of-range value is an InputError naming the key
// ("--param loss: must be in [0, 1], got 2"), never ignored or wrapped.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/core/model.hpp"
#include "asymtre/core/scenario_io.hpp"

namespace asymtre::compare {

enum class ParamType { kNumber, kInteger, kBoolean, kString };
const char* to_string(ParamType type);

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::kNumber;
  nlohmann::json default_value;  // null: unset (the scenario's or the model's value applies)
  double min = 0.0, max = 0.0;   // Number and Integer, inclusive
  std::string doc;
  std::string describe() const;  // "name (number in [0.0, 1.0], default 0): doc"
  std::string range() const;     // "[0.0, 1.0]"; integers "[0, 100]"
};

// Values after validation: every declared key is present (its default, possibly null).
class Params {
 public:
  Params() = default;
  explicit Params(nlohmann::json values) : values_(std::move(values)) {}
  bool has(const std::string& key) const;  // declared and not null
  double number(const std::string& key) const;
  std::int64_t integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  std::string string(const std::string& key) const;
  const nlohmann::json& json() const { return values_; }

 private:
  const nlohmann::json& at(const std::string& key) const;
  nlohmann::json values_ = nlohmann::json::object();
};

// A bad method parameter. what() is "--param KEY: DETAIL"; key() and detail() let a caller that
// set KEY from a flag of its own (the CLI's --order sets "order") name that flag instead, without
// parsing the message.
class ParamError : public core::InputError {
 public:
  ParamError(std::string key, std::string detail)
      : core::InputError("--param " + key + ": " + detail), key_(std::move(key)), detail_(std::move(detail)) {}
  const std::string& key() const { return key_; }
  const std::string& detail() const { return detail_; }

 private:
  std::string key_, detail_;
};

// A derived constraint: a rule between two parameters, or between a parameter and the scenario
// (a backoff shorter than the reply timeout in force). Returns "" when the values keep it, else
// the problem ("must be shorter than the reply timeout (0.75 s), got 1.0").
using ParamConstraint = std::function<std::string(const Params& params, const core::Scenario& scenario)>;

class ParamSet {
 public:
  ParamSet& number(std::string name, nlohmann::json default_value, double min, double max, std::string doc);
  ParamSet& integer(std::string name, nlohmann::json default_value, std::int64_t min, std::int64_t max, std::string doc);
  ParamSet& boolean(std::string name, nlohmann::json default_value, std::string doc);
  ParamSet& string(std::string name, nlohmann::json default_value, std::string doc);
  ParamSet& add(const ParamSet& other);  // appends other's declarations and constraints (shared groups)
  // A derived constraint whose error names `key` (a declared parameter).
  ParamSet& constraint(std::string key, ParamConstraint check);

  // Throws ParamError "--param KEY: ..." for an unknown key (naming `method`), a wrong
  // type or a value out of range. Integers must be exact (no 1.5, no 2^32 wrap).
  Params validate(const nlohmann::json& given, const std::string& method) const;
  // The same, then every derived constraint against `scenario`: ParamError naming its key.
  Params validate(const nlohmann::json& given, const std::string& method, const core::Scenario& scenario) const;
  const std::vector<ParamSpec>& specs() const { return specs_; }
  const ParamSpec* find(const std::string& name) const;
  nlohmann::json to_json() const;  // [{name, type, default, min, max, doc}]

 private:
  ParamSet& declare(ParamSpec spec);
  std::vector<ParamSpec> specs_;
  std::vector<std::pair<std::string, ParamConstraint>> constraints_;
};

}  // namespace asymtre::compare

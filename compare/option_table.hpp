// One method's options as a field table: every parameter bound to the member of the options
// struct the method runs (name, member, type, range, doc), its default read from the struct the
// table starts from. The table generates the method's ParamSet (so `solve --help`, validation and
// the JSON echo of the parameters) and fills the struct from validated Params, so a declared
// default cannot disagree with what runs.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/compare/params.hpp"

namespace asymtre::compare {

template <class Options>
class OptionTable {
 public:
  template <class T>
  using Member = std::function<T&(Options&)>;

  // `defaults`: what the method runs when no parameter is given.
  explicit OptionTable(Options defaults = {}) : defaults_(std::move(defaults)) {}

  OptionTable& number(std::string name, Member<double> member, double min, double max, std::string doc) {
    params_.number(name, member(defaults_), min, max, std::move(doc));
    fill_.push_back([name, member](Options& o, const Params& p) { member(o) = p.number(name); });
    return *this;
  }
  // Unset by default (null in the echo): the member keeps nullopt, and the method takes the
  // value from elsewhere (the scenario's timeouts).
  OptionTable& optional_number(std::string name, Member<std::optional<double>> member, double min, double max, std::string doc) {
    const std::optional<double> d = member(defaults_);
    params_.number(name, d ? nlohmann::json(*d) : nlohmann::json(nullptr), min, max, std::move(doc));
    fill_.push_back([name, member](Options& o, const Params& p) {
      if (p.has(name)) member(o) = p.number(name);
    });
    return *this;
  }
  OptionTable& optional_integer(std::string name, Member<std::optional<std::int64_t>> member, std::int64_t min, std::int64_t max,
                                std::string doc) {
    const std::optional<std::int64_t> d = member(defaults_);
    params_.integer(name, d ? nlohmann::json(*d) : nlohmann::json(nullptr), min, max, std::move(doc));
    fill_.push_back([name, member](Options& o, const Params& p) {
      if (p.has(name)) member(o) = p.integer(name);
    });
    return *this;
  }
  OptionTable& integer(std::string name, Member<int> member, std::int64_t min, std::int64_t max, std::string doc) {
    params_.integer(name, member(defaults_), min, max, std::move(doc));
    fill_.push_back([name, member](Options& o, const Params& p) { member(o) = static_cast<int>(p.integer(name)); });
    return *this;
  }
  OptionTable& boolean(std::string name, Member<bool> member, std::string doc) {
    params_.boolean(name, member(defaults_), std::move(doc));
    fill_.push_back([name, member](Options& o, const Params& p) { member(o) = p.boolean(name); });
    return *this;
  }

  // The declarations (parameters not bound to the struct and derived constraints are added here).
  ParamSet& params() { return params_; }
  const ParamSet& params() const { return params_; }
  const Options& defaults() const { return defaults_; }
  // The defaults with every bound parameter's value.
  Options options(const Params& p) const {
    Options o = defaults_;
    for (const auto& f : fill_) f(o, p);
    return o;
  }

 private:
  Options defaults_;
  ParamSet params_;
  std::vector<std::function<void(Options&, const Params&)>> fill_;
};

}  // namespace asymtre::compare

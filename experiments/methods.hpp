// The registry behind `asymtre solve --method M`: a method id maps to a function that forms a
// team solution for a prepared Problem. The dispatcher, not the method, validates and scores
// the result with core's evaluate (DESIGN §2: a method never scores its own result).
//
// Adding a method is one line in register_builtin_methods() (methods.cpp):
//   registry.add({"central", "anytime ASyMTRe search on one node", &run_central});
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/core/problem.hpp"
#include "asymtre/core/solution.hpp"

namespace asymtre::experiments {

struct MethodOptions {
  std::uint64_t seed = 1;     // master seed of the trial; every stream derives from it
  nlohmann::json params = nlohmann::json::object();  // method-specific, from --param KEY=VALUE
};

struct MethodResult {
  core::TeamSolution solution;
  nlohmann::json stats = nlohmann::json::object();  // the method's own figures (time, messages, ...)
};

using MethodFn = std::function<MethodResult(const core::Problem&, const MethodOptions&)>;

struct Method {
  std::string name;
  std::string description;
  MethodFn run;
};

class MethodRegistry {
 public:
  // Throws std::logic_error for an empty name, a missing function or a duplicate name.
  void add(Method method);
  const Method* find(const std::string& name) const;  // nullptr when unknown
  std::vector<std::string> names() const;              // sorted
  const std::vector<Method>& methods() const { return methods_; }

 private:
  std::vector<Method> methods_;
};

// Registers every method the framework ships with.
void register_builtin_methods(MethodRegistry& registry);

// The registry with the builtin methods, built on first use.
const MethodRegistry& builtin_methods();

}  // namespace asymtre::experiments

#include "asymtre/experiments/methods.hpp"

#include "asymtre/experiments/method_asymtre_d.hpp"
#include "asymtre/experiments/method_central.hpp"
#include "asymtre/experiments/method_protocols.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace asymtre::experiments {

void MethodRegistry::add(Method method) {
  if (method.name.empty()) throw std::logic_error("MethodRegistry::add: empty method name");
  if (!method.run) throw std::logic_error("MethodRegistry::add: method \"" + method.name + "\" has no function");
  if (find(method.name)) throw std::logic_error("MethodRegistry::add: duplicate method \"" + method.name + "\"");
  methods_.push_back(std::move(method));
}

const Method* MethodRegistry::find(const std::string& name) const {
  for (const Method& m : methods_)
    if (m.name == name) return &m;
  return nullptr;
}

std::vector<std::string> MethodRegistry::names() const {
  std::vector<std::string> out;
  out.reserve(methods_.size());
  for (const Method& m : methods_) out.push_back(m.name);
  std::sort(out.begin(), out.end());
  return out;
}

void register_builtin_methods(MethodRegistry& registry) {
  // One line per method, e.g.
  //   registry.add({"central", "anytime ASyMTRe search on one node", &run_central});
  registry.add({"asymtre-d", "ASyMTRe-D: every robot negotiates for itself (simulated network)", &run_asymtre_d_method});
  registry.add({"central", "anytime ASyMTRe search on one node (all class orderings, greedy per ordering)", &run_central_method});
  registry.add({"exact", "certified optimum of the model (branch and bound)", &run_exact_method});
  registry.add({"central-protocol", "Table V row 2: base station collects capabilities, plans, broadcasts (simulated network)",
                &run_central_protocol_method});
  registry.add({"replicated", "Table V row 3: every robot collects capabilities and plans itself (simulated network)",
                &run_replicated_method});
}

const MethodRegistry& builtin_methods() {
  static const MethodRegistry registry = [] {
    MethodRegistry r;
    register_builtin_methods(r);
    return r;
  }();
  return registry;
}

}  // namespace asymtre::experiments

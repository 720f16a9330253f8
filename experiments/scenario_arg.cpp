#include "asymtre/experiments/scenario_arg.hpp"

#include <iostream>
#include <string_view>
#include <type_traits>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/scenario_io.hpp"

namespace asymtre::experiments {

namespace {

// The builtins are given as JSON text or as a json value; accept either.
template <class T>
core::Scenario from_builtin(const T& value) {
  if constexpr (std::is_convertible_v<const T&, std::string_view>) return core::parse_scenario(std::string(std::string_view(value)));
  else return core::scenario_from_json(value);
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

namespace {
std::size_t g_input_limit = core::kMaxInputBytes;  // one CLI process, one limit
}  // namespace

void set_input_limit(std::size_t bytes) { g_input_limit = bytes; }
std::size_t input_limit() { return g_input_limit; }

std::string read_input_arg(const std::string& arg, const std::string& what) {
  if (arg.empty()) throw core::InputError(what + ": empty file name");
  try {
    if (arg == "-") return core::read_text_stream(std::cin, "<stdin>", g_input_limit);
    return core::read_text_file(arg, g_input_limit);
  } catch (const core::InputError& e) {
    const std::string m = e.what();
    const std::string tail = "(the input size limit)";
    if (m.size() >= tail.size() && m.compare(m.size() - tail.size(), tail.size(), tail) == 0)
      throw core::InputError(m.substr(0, m.size() - 1) + "; asymtre --max-input-mib N raises it)");
    throw;
  }
}

std::vector<std::string> builtin_scenario_names() { return {"transport_simple", "tracking"}; }

std::string name_source(const std::string& source, const std::string& message) {
  if (message.rfind(source, 0) == 0) return message;
  return source + ": " + message;
}

core::Scenario load_scenario_arg(const std::string& arg) {
  try {
    if (arg.rfind(kBuiltinPrefix, 0) == 0) {
      const std::string name = arg.substr(std::string_view(kBuiltinPrefix).size());
      if (name == "transport_simple") return from_builtin(core::transport_simple_json());
      if (name == "tracking") return from_builtin(core::tracking_json());
      throw core::InputError("unknown builtin scenario \"" + name + "\" (known: " + join(builtin_scenario_names()) + ")");
    }
    return core::parse_scenario(read_input_arg(arg, "scenario"));
  } catch (const core::InputError& e) {
    throw core::InputError(name_source(arg == "-" ? "<stdin>" : arg, e.what()));
  }
}

}  // namespace asymtre::experiments

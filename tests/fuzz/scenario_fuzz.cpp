// libFuzzer target: any byte string either loads as a scenario (and then survives a JSON round
// trip) or is rejected with an InputError. Anything else escaping, or a sanitizer report, is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "asymtre/core/scenario_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace asymtre::core;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const Scenario s = parse_scenario(text);
    // A scenario we accepted must be written and read back without error, to the same JSON.
    const nlohmann::json j = to_json(s);
    if (to_json(scenario_from_json(j)) != j) std::abort();
    if (to_json(parse_scenario(j.dump())) != j) std::abort();
  } catch (const InputError&) {}
  return 0;
}

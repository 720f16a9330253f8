// libFuzzer target at the CLI level: the input is a solution file for the simple case (checked
// with core, as `asymtre check` reads it) followed, after the first NUL byte, by --param strings
// (one per line) for `asymtre solve`. Every input ends with exit 0, 1 or 2 — an internal error
// (exit 3), an escaping exception or a sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/problem.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/core/validator.hpp"
#include "asymtre/experiments/cli.hpp"

namespace {

const asymtre::core::Problem& simple() {
  static const asymtre::core::Problem p(asymtre::core::parse_scenario(asymtre::core::transport_simple_json()));
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace asymtre;
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = input.find('\0');
  const std::string solution = input.substr(0, nul);
  try {
    const core::TeamSolution t = core::solution_from_json(simple().scenario(), core::parse_json_text(solution));
    (void)core::evaluate(simple(), t);
  } catch (const core::InputError&) {}
  if (nul == std::string::npos) return 0;

  static const char* const kMethods[] = {"asymtre-d", "central", "replicated", "search", "exact"};
  const std::string rest = input.substr(nul + 1);
  std::vector<std::string> args{"asymtre",
                                "solve",
                                "builtin:transport_simple",
                                "--method",
                                kMethods[rest.empty() ? 0 : static_cast<unsigned char>(rest[0]) % 5],
                                "--param",
                                "max_events=200000",
                                "--param",
                                "budget_ms=50"};
  std::istringstream lines(rest.empty() ? rest : rest.substr(1));
  std::string line;
  for (int i = 0; i < 8 && std::getline(lines, line); ++i) {
    args.push_back("--param");
    args.push_back(line);
  }
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  const int rc = experiments::run_cli(static_cast<int>(argv.size()), argv.data(), out, err);
  if (rc == experiments::kExitInternal) std::abort();
  return 0;
}

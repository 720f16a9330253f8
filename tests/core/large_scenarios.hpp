// Large and deep generated scenarios, shared by tests/core and bench/core (the hostile-input
// cases of the hostile-input review): a relay chain of n robots and a chain of schemas n deep.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "asymtre/core/builder.hpp"
#include "asymtre/core/model.hpp"
#include "asymtre/core/solution.hpp"

namespace asymtre::core::testing {

// r1 (a source) helps r2 helps r3 ... helps rn: a legal solution whose helps graph is a path
// n robots deep (closed: every robot a relay and r_n helps r1, one cycle of every robot).
struct Chain {
  Scenario scenario;
  TeamSolution solution;
};

inline Chain relay_chain(int n, bool closed = false) {
  ScenarioBuilder b("relay_chain");
  b.info("L")
      .info("M")
      .ps("PS_sense", {"laser"}, {{}}, {"L"}, 1, 0.9)
      .ms("MS_go", {}, {{"L"}}, {"M"}, 0, 0.9)
      .cs("CS_share", {"radio"}, {{"L", "L"}}, 1, 0.9)
      .type("source", {"laser", "radio"}, {"PS_sense", "MS_go", "CS_share"})
      .type("relay", {"radio"}, {"MS_go", "CS_share"})
      .task({"MS_go"});
  Parameters p;
  p.max_to_help = 1;
  b.parameters(p);
  for (int i = 0; i < n; ++i) b.robot("r" + std::to_string(i + 1), i == 0 && !closed ? "source" : "relay");
  Chain c{b.build(), {}};
  const Scenario& s = c.scenario;
  const ReceivedItem item{s.find_information("L"), s.find_information("L"), s.find_schema("CS_share")};
  c.solution = TeamSolution::all_failed(n);
  for (int i = 0; i < n; ++i) {
    Assignment a;
    a.activate = {s.find_schema("MS_go")};
    if (i == 0 && !closed) a.activate.push_back(s.find_schema("PS_sense"));
    else a.receive.push_back({item, i == 0 ? n - 1 : i - 1});
    std::sort(a.activate.begin(), a.activate.end());
    c.solution.robots[static_cast<std::size_t>(i)] = std::move(a);
  }
  return c;
}

// The relay chain's solution as a file would hold it (written directly: to_json of 100 000
// robots costs as much as reading it).
inline std::string relay_chain_solution_text(int n) {
  std::string text = R"({"robots": {"r1": {"activate": ["MS_go", "PS_sense"], "receive": []})";
  for (int i = 2; i <= n; ++i)
    text += ", \"r" + std::to_string(i) + R"(": {"activate": ["MS_go"], "receive": [{"info": "L", "sent": "L", )" +
            R"("via": "CS_share", "from": "r)" + std::to_string(i - 1) + "\"}]}";
  text += "}}";
  return text;
}

// X_i <- [X_{i+1}, X_{i+2}] on one robot: exactly one potential solution (Fibonacci many
// derivation paths without memoisation).
inline Scenario schema_chain(int depth) {
  ScenarioBuilder b("chain");
  for (int i = 0; i <= depth + 1; ++i) b.info("X" + std::to_string(i));
  b.info("done");
  std::vector<std::string> schemas;
  for (int i = 0; i < depth; ++i) {
    b.ps("P" + std::to_string(i), {}, {{"X" + std::to_string(i + 1), "X" + std::to_string(i + 2)}}, {"X" + std::to_string(i)}, 1, 0.9);
    schemas.push_back("P" + std::to_string(i));
  }
  for (int i : {depth, depth + 1}) {
    b.ps("L" + std::to_string(i), {}, {{}}, {"X" + std::to_string(i)}, 1, 0.9);
    schemas.push_back("L" + std::to_string(i));
  }
  b.ms("M", {}, {{"X0"}}, {"done"}, 0, 0.9);
  schemas.push_back("M");
  b.type("T", {}, schemas).robot("r1", "T").task({"M"});
  return b.build();
}

}  // namespace asymtre::core::testing

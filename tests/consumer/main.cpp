// Uses the installed package through its public headers only; exits 0 when they behave.
#include <cstdio>

#include "core/model.hpp"
#include "core/random.hpp"

int main() {
  using namespace asymtre::core;
  Scenario s;
  s.name = "consumer";
  s.information.push_back({"F1", "own global position", false});
  if (s.find_information("F1") != 0 || s.find_information("F9") != -1) return 1;
  if (Levels::defaults().cost.at("high") != 3.0) return 1;
  Rng a(derive_seed(42, {1, 2}));
  Rng b(derive_seed(42, {1, 2}));
  if (a.next() != b.next()) return 1;
  std::printf("asymtre consumer: ok\n");
  return 0;
}

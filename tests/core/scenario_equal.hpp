// Field-by-field Scenario equality for tests. InformationType has no operator== in model.hpp
// (so Scenario's defaulted one is deleted); this compares exactly what it would.
#pragma once

#include <gtest/gtest.h>

#include "asymtre/core/model.hpp"

namespace asymtre::core::test_support {

inline ::testing::AssertionResult same_scenario(const Scenario& a, const Scenario& b) {
  if (a.name != b.name) return ::testing::AssertionFailure() << "name differs";
  if (!(a.levels == b.levels)) return ::testing::AssertionFailure() << "levels differ";
  if (a.information.size() != b.information.size()) return ::testing::AssertionFailure() << "information size differs";
  for (std::size_t i = 0; i < a.information.size(); ++i) {
    const auto &x = a.information[i], &y = b.information[i];
    if (x.name != y.name || x.description != y.description || x.relational != y.relational)
      return ::testing::AssertionFailure() << "information[" << i << "] differs";
  }
  if (a.sensors != b.sensors) return ::testing::AssertionFailure() << "sensors differ";
  if (!(a.schemas == b.schemas)) return ::testing::AssertionFailure() << "schemas differ";
  if (!(a.robot_types == b.robot_types)) return ::testing::AssertionFailure() << "robot_types differ";
  if (!(a.team == b.team)) return ::testing::AssertionFailure() << "team differs";
  if (a.task != b.task) return ::testing::AssertionFailure() << "task differs";
  if (!(a.parameters == b.parameters)) return ::testing::AssertionFailure() << "parameters differ";
  return ::testing::AssertionSuccess();
}

}  // namespace asymtre::core::test_support

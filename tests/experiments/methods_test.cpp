#include "asymtre/experiments/methods.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace asymtre::experiments {
namespace {

MethodResult all_failed(const core::Problem& problem, const MethodOptions&) {
  return {core::TeamSolution::all_failed(problem.size()), {{"ops", 0}}};
}

TEST(MethodRegistry, FindsWhatWasAddedAndListsNamesSorted) {
  MethodRegistry registry;
  registry.add({"zeta", "last", &all_failed});
  registry.add({"alpha", "first", &all_failed});
  ASSERT_NE(registry.find("alpha"), nullptr);
  EXPECT_EQ(registry.find("alpha")->description, "first");
  EXPECT_EQ(registry.find("beta"), nullptr);
  EXPECT_EQ(registry.names(), (std::vector<std::string>{"alpha", "zeta"}));
}

TEST(MethodRegistry, RejectsDuplicatesEmptyNamesAndMissingFunctions) {
  MethodRegistry registry;
  registry.add({"m", "", &all_failed});
  EXPECT_THROW(registry.add({"m", "", &all_failed}), std::logic_error);
  EXPECT_THROW(registry.add({"", "", &all_failed}), std::logic_error);
  EXPECT_THROW(registry.add({"n", "", MethodFn{}}), std::logic_error);
}

TEST(MethodRegistry, BuiltinRegistryIsBuiltOnce) {
  EXPECT_EQ(&builtin_methods(), &builtin_methods());
}

}  // namespace
}  // namespace asymtre::experiments

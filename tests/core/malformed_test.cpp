// Every file in tests/core/malformed/ must be rejected with exactly the message that
// expected.json gives for it (and every file must have an entry, so none is silently skipped).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/core/scenario_io.hpp"

namespace asymtre::core {
namespace {

namespace fs = std::filesystem;

const fs::path& corpus_dir() {
  static const fs::path dir = fs::path(ASYMTRE_TEST_DATA) / "malformed";
  return dir;
}

struct Case {
  std::string file;
  std::string expected;
};

std::vector<Case> load_cases() {
  std::ifstream in(corpus_dir() / "expected.json");
  if (!in) return {};
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  std::vector<Case> cases;
  if (!j.is_object()) return cases;
  for (auto it = j.begin(); it != j.end(); ++it)
    cases.push_back({it.key(), it.value().is_string() ? it.value().get<std::string>() : "<not a string>"});
  return cases;
}

// Readable test output instead of gtest's byte dump.
void PrintTo(const Case& c, std::ostream* os) { *os << c.file; }

class MalformedScenario : public ::testing::TestWithParam<Case> {};

TEST_P(MalformedScenario, RejectedWithExactMessage) {
  const Case& c = GetParam();
  const std::string path = (corpus_dir() / c.file).string();
  try {
    load_scenario(path);
    FAIL() << c.file << " was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), c.expected) << c.file;
  }
}

std::string test_name(const ::testing::TestParamInfo<Case>& info) {
  std::string n = fs::path(info.param.file).stem().string();
  for (char& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Corpus, MalformedScenario, ::testing::ValuesIn(load_cases()), test_name);

TEST(MalformedCorpus, EveryFileHasAnExpectedMessageAndViceVersa) {
  const auto cases = load_cases();
  ASSERT_GE(cases.size(), 30u) << "expected.json missing or too small";
  std::set<std::string> listed, present;
  for (const Case& c : cases) listed.insert(c.file);
  for (const auto& e : fs::directory_iterator(corpus_dir()))
    if (e.path().extension() == ".json" && e.path().filename() != "expected.json") present.insert(e.path().filename().string());
  EXPECT_EQ(listed, present);
}

TEST(MalformedCorpus, MissingFileIsAnInputError) {
  const std::string path = (corpus_dir() / "does_not_exist.json").string();
  try {
    load_scenario(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": cannot open");
  }
}

}  // namespace
}  // namespace asymtre::core

#include "asymtre/compare/option_table.hpp"

#include <gtest/gtest.h>

#include <optional>

#include "asymtre/centralized/anytime_search.hpp"
#include "asymtre/compare/method.hpp"
#include "asymtre/distributed/asymtre_d.hpp"
#include "asymtre/distributed/central_protocol.hpp"
#include "asymtre/distributed/replicated_protocol.hpp"

namespace asymtre::compare {
namespace {

using nlohmann::json;

struct Demo {
  double gap = 0.25;
  int rounds = 3;
  bool fast = true;
  std::optional<double> timeout;
};

OptionTable<Demo> demo_table() {
  OptionTable<Demo> t;
  t.number(
       "gap", [](Demo& d) -> double& { return d.gap; }, 0, 10, "a gap")
      .integer(
          "rounds", [](Demo& d) -> int& { return d.rounds; }, 0, 100, "rounds")
      .boolean(
          "fast", [](Demo& d) -> bool& { return d.fast; }, "fast")
      .optional_number(
          "timeout", [](Demo& d) -> std::optional<double>& { return d.timeout; }, 1e-3, 10, "a timeout");
  return t;
}

// The declared default is the struct's, and what runs with no parameter is the struct itself.
TEST(OptionTable, DefaultsAreReadFromTheStructAndFillIt) {
  const OptionTable<Demo> t = demo_table();
  EXPECT_EQ(t.params().find("gap")->default_value, json(0.25));
  EXPECT_EQ(t.params().find("rounds")->default_value, json(3));
  EXPECT_EQ(t.params().find("fast")->default_value, json(true));
  EXPECT_TRUE(t.params().find("timeout")->default_value.is_null());
  const Demo d = t.options(t.params().validate(json::object(), "demo"));
  EXPECT_EQ(d.gap, 0.25);
  EXPECT_EQ(d.rounds, 3);
  EXPECT_TRUE(d.fast);
  EXPECT_FALSE(d.timeout);
  const Demo g = t.options(t.params().validate(json{{"gap", 2}, {"rounds", 7}, {"fast", false}, {"timeout", 0.5}}, "demo"));
  EXPECT_EQ(g.gap, 2.0);
  EXPECT_EQ(g.rounds, 7);
  EXPECT_FALSE(g.fast);
  EXPECT_EQ(g.timeout, 0.5);
  // The echo of the parameters is the table's: the defaults and what was given.
  EXPECT_EQ(t.params().validate(json{{"gap", 2}}, "demo").json(), (json{{"gap", 2}, {"rounds", 3}, {"fast", true}, {"timeout", nullptr}}));
}

json default_of(const std::string& method, const std::string& key) {
  const ParamSpec* s = builtin_methods().find(method)->params().find(key);
  EXPECT_NE(s, nullptr) << method << " " << key;
  return s ? s->default_value : json();
}

// Every default a builtin method declares is the default of the options struct it runs; the one
// deliberate difference, the execution phase (on in every simulated method, off in the structs:
// the paper's protocols), is set in one place per method and echoed as such.
TEST(OptionTable, BuiltinDefaultsAreTheOptionsStructsTheMethodsRun) {
  const distributed::AsymtreDOptions a;
  const distributed::StartOrder order;
  const distributed::ExecutionOptions e;
  EXPECT_EQ(default_of("asymtre-d", "start_gap"), json(order.start_gap));
  EXPECT_EQ(default_of("asymtre-d", "simple_requests"), json(a.simple_requests));
  EXPECT_EQ(default_of("asymtre-d", "pn_wait"), json(a.pn_wait));
  EXPECT_EQ(default_of("asymtre-d", "sequential_help"), json(a.sequential_help));
  EXPECT_EQ(default_of("asymtre-d", "execution_time"), json(a.execution_time));
  EXPECT_EQ(default_of("asymtre-d", "broadcast_replies"), json(a.broadcast_replies));
  EXPECT_EQ(default_of("asymtre-d", "reply_backoff"), json(a.reply_backoff));
  EXPECT_EQ(default_of("asymtre-d", "serve_while_negotiating"), json(a.serve_while_negotiating));
  for (const char* key : {"reply_timeout", "request_window", "confirmation_timeout"})
    EXPECT_TRUE(default_of("asymtre-d", key).is_null()) << key;  // the scenario's
  const distributed::CentralOptions c;
  const distributed::ReplicatedOptions r;
  for (const char* m : {"asymtre-d", "central", "central-fallback", "replicated"}) {
    EXPECT_EQ(default_of(m, "period"), json(e.period)) << m;
    EXPECT_EQ(default_of(m, "detection_timeout"), json(e.detection_timeout)) << m;
    EXPECT_EQ(default_of(m, "mission_time"), json(e.duration)) << m;
    EXPECT_EQ(default_of(m, "execution"), json(true)) << m;
  }
  EXPECT_FALSE(e.enabled);
  for (const char* m : {"central", "central-fallback"}) {
    EXPECT_EQ(default_of(m, "collect_window"), json(c.collect_window)) << m;
    EXPECT_EQ(default_of(m, "seconds_per_operation"), json(c.seconds_per_operation)) << m;
    EXPECT_EQ(default_of(m, "station_node"), json(c.station_node)) << m;
  }
  EXPECT_EQ(default_of("replicated", "collect_window"), json(r.collect_window));
  EXPECT_EQ(default_of("replicated", "seconds_per_operation"), json(r.seconds_per_operation));
  EXPECT_EQ(default_of("replicated", "consistency_rounds"), json(r.consistency_rounds));
  EXPECT_EQ(default_of("replicated", "digest_interval"), json(r.digest_interval));
  const centralized::AnytimeSearch::Options search;
  EXPECT_EQ(default_of("search", "symmetry"), json(search.use_symmetry));
  EXPECT_FALSE(search.max_orderings);
  EXPECT_TRUE(default_of("search", "max_orderings").is_null());
}

}  // namespace
}  // namespace asymtre::compare

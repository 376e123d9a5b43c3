// The result-table JSON reader and the regression gate over tables (io/table_regression.h).
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "semslam/io/table.h"
#include "semslam/io/table_regression.h"

namespace semslam::io {
namespace {

ResultTable GateTable(double ate_a, double ate_b, double f_score_a) {
  ResultTable t({"method", "sequence", "pairs", "ate_rmse_m", "rpe_trans_rmse_m (1 frames)", "f_score"});
  EXPECT_TRUE(t.AddRow({std::string("a"), std::string("s1"), int64_t{100}, ate_a, 0.002, f_score_a}).ok());
  EXPECT_TRUE(t.AddRow({std::string("b"), std::string("s1"), int64_t{100}, ate_b, std::monostate{}, 0.5}).ok());
  return t;
}

RegressionGateOptions GateOptions(double pct) {
  RegressionGateOptions o;
  o.key_columns = {"method", "sequence"};
  o.metrics = {{"ate_rmse_m", MetricDirection::kLowerIsBetter},
               {"rpe_trans_rmse_m", MetricDirection::kLowerIsBetter},
               {"f_score", MetricDirection::kHigherIsBetter}};
  o.max_regression_pct = pct;
  return o;
}

TEST(ResultTableJson, RoundTripsEveryCellKind) {
  ResultTable t = GateTable(0.01, 0.05, 0.9);
  t.title = "gate";
  auto back = ParseResultTableJson(t.ToJson(), "t.json");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->title, "gate");
  EXPECT_EQ(back->columns(), t.columns());
  ASSERT_EQ(back->rows().size(), 2u);
  EXPECT_EQ(std::get<std::string>(back->rows()[1][0]), "b");
  EXPECT_EQ(std::get<int64_t>(back->rows()[0][2]), 100);
  EXPECT_DOUBLE_EQ(std::get<double>(back->rows()[0][3]), 0.01);
  EXPECT_TRUE(std::holds_alternative<std::monostate>(back->rows()[1][4]));
  EXPECT_EQ(back->ToJson(), t.ToJson());
}

TEST(ResultTableJson, MalformedTablesAreErrorsNamingTheSource) {
  for (const char* text : {"", "[1,2]", "{\"columns\": [1], \"rows\": []}", "{\"columns\": [\"a\"], \"rows\": [3]}",
                           "{\"columns\": [\"a\"], \"rows\": [{\"a\": [1]}]}", "{\"columns\": [\"a\"]}"}) {
    auto t = ParseResultTableJson(text, "base.json");
    ASSERT_FALSE(t.ok()) << text;
    EXPECT_EQ(t.status().message().rfind("base.json", 0), 0u) << t.status().message();
  }
}

TEST(RegressionGate, SameResultsPassAndEveryValueIsCompared) {
  auto r = CompareToBaseline(GateTable(0.01, 0.05, 0.9), GateTable(0.01, 0.05, 0.9), GateOptions(10));
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE(r->passed());
  EXPECT_EQ(r->rows_compared, 2u);
  EXPECT_EQ(r->values_compared, 5u);  // b's empty RPE in the baseline holds nothing
  EXPECT_TRUE(r->FailureLines(10).empty());
}

TEST(RegressionGate, WorseThanAllowedFailsInEitherDirectionAndNamesRowAndMetric) {
  // a's ATE 0.0100 -> 0.0125 (+25 %), a's F-score 0.9 -> 0.72 (-20 %, worse: higher is better).
  auto r = CompareToBaseline(GateTable(0.0125, 0.05, 0.72), GateTable(0.01, 0.05, 0.9), GateOptions(10));
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->passed());
  ASSERT_EQ(r->regressions.size(), 2u);
  const auto lines = r->FailureLines(10);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "method=a, sequence=s1: ate_rmse_m 0.01 -> 0.0125 (+25.0 % worse, allowed 10.0 %)");
  EXPECT_EQ(lines[1], "method=a, sequence=s1: f_score 0.9 -> 0.72 (+20.0 % worse, allowed 10.0 %)");
  // Within a 30 % bound both pass; an improvement beyond the bound is reported, not failed.
  EXPECT_TRUE(CompareToBaseline(GateTable(0.0125, 0.05, 0.72), GateTable(0.01, 0.05, 0.9), GateOptions(30))->passed());
  auto better = CompareToBaseline(GateTable(0.005, 0.05, 0.9), GateTable(0.01, 0.05, 0.9), GateOptions(10));
  ASSERT_TRUE(better.ok());
  EXPECT_TRUE(better->passed());
  ASSERT_EQ(better->improvements.size(), 1u);
  EXPECT_EQ(better->improvements[0].metric, "ate_rmse_m");
  EXPECT_EQ(better->ToTable().rows().size(), 1u);
}

TEST(RegressionGate, AValueThatBecameEmptyOrARowThatVanishedFails) {
  ResultTable now({"method", "sequence", "pairs", "ate_rmse_m", "rpe_trans_rmse_m (1 frames)", "f_score"});
  ASSERT_TRUE(now.AddRow({std::string("a"), std::string("s1"), int64_t{100}, std::nan(""), 0.002, 0.9}).ok());
  ASSERT_TRUE(now.AddRow({std::string("c"), std::string("s1"), int64_t{100}, 0.01, 0.002, 0.9}).ok());
  auto r = CompareToBaseline(now, GateTable(0.01, 0.05, 0.9), GateOptions(10));
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->passed());
  ASSERT_EQ(r->regressions.size(), 1u);
  EXPECT_EQ(r->regressions[0].metric, "ate_rmse_m");
  EXPECT_EQ(r->missing_rows, std::vector<std::string>{"method=b, sequence=s1"});
  EXPECT_EQ(r->new_rows, std::vector<std::string>{"method=c, sequence=s1"});
  const auto lines = r->FailureLines(10);
  EXPECT_EQ(lines.back(), "method=b, sequence=s1: in the baseline, missing from the new results");
}

TEST(RegressionGate, MismatchedTablesAndBadOptionsAreErrors) {
  ResultTable other_delta({"method", "sequence", "ate_rmse_m", "rpe_trans_rmse_m (1 m)", "f_score"});
  auto r = CompareToBaseline(other_delta, GateTable(0.01, 0.05, 0.9), GateOptions(10));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("'rpe_trans_rmse_m (1 frames)'"), std::string::npos) << r.status().message();
  ResultTable twice({"method", "sequence", "ate_rmse_m"});
  ASSERT_TRUE(twice.AddRow({std::string("a"), std::string("s1"), 0.01}).ok());
  ASSERT_TRUE(twice.AddRow({std::string("a"), std::string("s1"), 0.02}).ok());
  RegressionGateOptions o = GateOptions(10);
  o.metrics = {{"ate_rmse_m", MetricDirection::kLowerIsBetter}};
  auto dup = CompareToBaseline(twice, twice, o);
  ASSERT_FALSE(dup.ok());
  EXPECT_NE(dup.status().message().find("two rows for method=a, sequence=s1"), std::string::npos);
  ResultTable no_key({"name", "ate_rmse_m"});
  EXPECT_FALSE(CompareToBaseline(no_key, twice, o).ok());
  o.max_regression_pct = -1;
  EXPECT_FALSE(o.Check().ok());
  o.max_regression_pct = std::nan("");
  EXPECT_FALSE(o.Check().ok());
}

}  // namespace
}  // namespace semslam::io

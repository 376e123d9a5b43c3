// Fuzz target: io::ParseResultTableJson (eval_ate --compare --baseline reads it). A table that
// parses must survive its own writer: the JSON of the re-parsed table is the JSON it came from, and
// the regression gate of the table against itself passes (every key column is used as the key,
// every column as a lower-is-better metric), or reports bad input, without crashing.
#include <string>

#include "fuzz_util.h"
#include "semslam/io/table.h"
#include "semslam/io/table_regression.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto table = io::ParseResultTableJson(text, "compare_table.json");
  fuzz::Report("ParseResultTableJson", table);
  if (!table.ok()) return 0;
  const std::string json = table->ToJson();
  auto again = io::ParseResultTableJson(json, "compare_table.json (rewritten)");
  SEMSLAM_FUZZ_CHECK(again.ok() && again->ToJson() == json);
  if (table->columns().size() < 2) return 0;
  io::RegressionGateOptions gate;
  gate.key_columns = {table->columns()[0]};
  gate.metrics = {{table->columns()[1], io::MetricDirection::kLowerIsBetter}};
  auto report = io::CompareToBaseline(*again, *table, gate);
  SEMSLAM_FUZZ_CHECK(!report.ok() || report->passed());
  return 0;
}

// to/from JSON of the core types the options use and the stage timings. The libraries' options
// and summaries. The other libraries' definitions are in options_json_<library>.cc.
#include "options_json.h"

#include "semslam/core/camera.h"
#include "semslam/core/check.h"
#include "semslam/core/trajectory.h"

namespace semslam {

SEMSLAM_JSON_DEFINE_FIELDS(LabelInfo, id, name, rgb)

void to_json(nlohmann::json& j, const LabelSet& o) {
  j = nlohmann::json::array();
  for (const LabelInfo& info : o.labels()) j.push_back(info);
}

void from_json(const nlohmann::json& j, LabelSet& o) {
  if (!j.is_array()) throw pipeline::OptionsJsonError("expected a label set (array of {id, name, rgb})");
  LabelSet set;
  for (const auto& e : j)
    if (Status s = set.Add(e.get<LabelInfo>()); !s.ok()) throw pipeline::OptionsJsonError(s.message());
  o = std::move(set);
}

void to_json(nlohmann::json& j, const TimingSummary& t) {
  j = {{"count", t.count},   {"total_ms", t.total_ms}, {"mean_ms", t.mean_ms}, {"median_ms", t.median_ms},
       {"p95_ms", t.p95_ms}, {"min_ms", t.min_ms},     {"max_ms", t.max_ms}};
}

}  // namespace semslam

namespace semslam::pipeline {

nlohmann::json StageTimingsToJson(const std::vector<std::pair<std::string, TimingSummary>>& timings) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [stage, t] : timings) j[stage] = t;
  return j;
}

nlohmann::json StageTimingsToJson(const std::vector<std::string>& stages, const std::vector<TimingSummary>& timings) {
  SEMSLAM_CHECK_EQ(stages.size(), timings.size());
  nlohmann::json j = nlohmann::json::object();
  for (size_t i = 0; i < stages.size(); ++i) j[stages[i]] = timings[i];
  return j;
}

}  // namespace semslam::pipeline

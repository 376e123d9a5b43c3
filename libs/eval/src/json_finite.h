// Private to libs/eval: finds the first non-finite number in a report JSON before it is written.
// nlohmann::json stores NaN and infinities but writes them as `null`, so a report that holds one
// would look complete with a metric silently missing; the reports refuse to be written instead.
#pragma once

#include <cmath>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace semslam::eval::internal {

struct NonFiniteValue {
  std::string key;  // dotted path, array elements as [i]: "kitti.per_length[2].t_err_percent"
  double value = 0;
};

// The first non-finite number of `j` in document order (object keys sorted, as nlohmann keeps them).
inline std::optional<NonFiniteValue> FirstNonFinite(const nlohmann::json& j, const std::string& path = "") {
  if (j.is_number_float()) {
    const double v = j.get<double>();
    if (!std::isfinite(v)) return NonFiniteValue{path, v};
    return std::nullopt;
  }
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      auto hit = FirstNonFinite(it.value(), path.empty() ? it.key() : path + "." + it.key());
      if (hit) return hit;
    }
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) {
      auto hit = FirstNonFinite(j[i], path + "[" + std::to_string(i) + "]");
      if (hit) return hit;
    }
  }
  return std::nullopt;
}

// "nan", "inf" or "-inf".
inline std::string NonFiniteName(double v) { return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf"); }

}  // namespace semslam::eval::internal

// JSON conventions of the pipeline layer (private to libs/pipeline; nlohmann never reaches a public
// header). One to/from-JSON definition per Options / Summary struct lives in options_json.cc; the
// helpers here are the shared vocabulary those definitions use:
//   - enums as their names through the library's own Name/Parse functions (an unknown name is an
//     error naming the accepted ones, never silently the first enumerator);
//   - std::optional<T> as the value or null;
//   - std::filesystem::path as a string (nlohmann's own conversion);
//   - Eigen fixed-size vectors as arrays.
// A failed conversion throws OptionsJsonError; the callers (options_codec.cc) turn it into a Status.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "semslam/core/status.h"

namespace semslam::pipeline {

class OptionsJsonError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Unwraps an Expected from a Parse function inside a from_json (throws OptionsJsonError).
template <typename T>
T ValueOrThrow(Expected<T> e) {
  if (!e.ok()) throw OptionsJsonError(e.status().message());
  return std::move(e).value();
}

}  // namespace semslam::pipeline

// to_json / from_json for an enum through its Name(E) -> const char* and Parse(const std::string&)
// -> Expected<E> functions. Use inside the enum's namespace (ADL).
#define SEMSLAM_JSON_ENUM(Enum, NameFn, ParseFn)                                                    \
  inline void to_json(nlohmann::json& j, const Enum& e) { j = std::string(NameFn(e)); }             \
  inline void from_json(const nlohmann::json& j, Enum& e) {                                          \
    if (!j.is_string()) throw ::semslam::pipeline::OptionsJsonError("expected a name (string)");  \
    e = ::semslam::pipeline::ValueOrThrow(ParseFn(j.get<std::string>()));                          \
  }

namespace nlohmann {

template <typename T>
struct adl_serializer<std::optional<T>> {
  static void to_json(json& j, const std::optional<T>& v) {
    if (v)
      j = *v;
    else
      j = nullptr;
  }
  static void from_json(const json& j, std::optional<T>& v) {
    if (j.is_null())
      v.reset();
    else
      v = j.get<T>();
  }
};

template <typename Scalar, int N>
struct adl_serializer<Eigen::Matrix<Scalar, N, 1>> {
  static void to_json(json& j, const Eigen::Matrix<Scalar, N, 1>& v) {
    j = json::array();
    for (int i = 0; i < N; ++i) j.push_back(v[i]);
  }
  static void from_json(const json& j, Eigen::Matrix<Scalar, N, 1>& v) {
    if (!j.is_array() || j.size() != static_cast<size_t>(N))
      throw ::semslam::pipeline::OptionsJsonError("expected an array of " + std::to_string(N) + " numbers");
    for (int i = 0; i < N; ++i) v[i] = j[static_cast<size_t>(i)].get<Scalar>();
  }
};

}  // namespace nlohmann

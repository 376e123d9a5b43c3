// Private to libs/eval: the two ways its messages and reports print a number.
#pragma once

#include <cstdio>
#include <sstream>
#include <string>

namespace semslam::eval::internal {

// Fixed-point with `precision` decimals ("0.012300" at 6): table cells and stamps.
inline std::string FixedText(double v, int precision = 6) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v;
  return s.str();
}

// Six significant digits, printf's "%.6g" ("0.0123", "1.5e+07"): values quoted in error messages.
inline std::string ShortText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

}  // namespace semslam::eval::internal

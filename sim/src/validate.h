#pragma once
// Field checks shared by the Validate() methods: each names the field path and value.

#include <cmath>
#include <string>
#include <string_view>

#include "daasim/core/error.h"

namespace daasim::sim::internal {

inline std::string Field(std::string_view where, std::string_view name) {
  std::string s(where);
  s += '.';
  s += name;
  return s;
}

inline void RequireFinite(std::string_view where, std::string_view name, double v) {
  DAASIM_REQUIRE(std::isfinite(v), Field(where, name), v, "must be a finite number");
}

inline void RequirePositive(std::string_view where, std::string_view name, double v) {
  RequireFinite(where, name, v);
  DAASIM_REQUIRE(v > 0, Field(where, name), v, "must be > 0");
}

inline void RequireNonNegative(std::string_view where, std::string_view name, double v) {
  RequireFinite(where, name, v);
  DAASIM_REQUIRE(v >= 0, Field(where, name), v, "must be >= 0");
}

inline void RequireRange(std::string_view where, std::string_view name, double v, double lo,
                         double hi, const char* what) {
  RequireFinite(where, name, v);
  DAASIM_REQUIRE(v >= lo && v <= hi, Field(where, name), v, what);
}

}  // namespace daasim::sim::internal

#pragma once
// Config checks shared by the track module's Validate() functions.

#include <cmath>
#include <string>
#include <string_view>

#include "daasim/core/error.h"

namespace daasim::track::internal {

inline std::string Field(std::string_view where, const char* name) {
  return std::string(where) + "." + name;
}

// lo <= v <= hi and finite.
template <class T>
void RequireRange(std::string_view where, const char* name, T v, T lo, T hi) {
  DAASIM_REQUIRE(std::isfinite(static_cast<double>(v)) && v >= lo && v <= hi, Field(where, name), v,
                 "must be in [" + ToText(lo) + ", " + ToText(hi) + "]");
}

// 0 < v <= hi and finite.
inline void RequirePositive(std::string_view where, const char* name, double v, double hi) {
  DAASIM_REQUIRE(std::isfinite(v) && v > 0 && v <= hi, Field(where, name), v,
                 "must be > 0 and <= " + ToText(hi));
}

}  // namespace daasim::track::internal

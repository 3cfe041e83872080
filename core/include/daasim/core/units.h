#pragma once
// Unit conversions and constants. Everything inside daasim is SI (m, s, rad) unless a
// name says otherwise (_deg, _ft, _px, _km).

#include <numbers>

namespace daasim {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kGravity_mps2 = 9.80665;
inline constexpr double kFoot_m = 0.3048;

constexpr double DegToRad(double deg) { return deg * (kPi / 180.0); }
constexpr double RadToDeg(double rad) { return rad * (180.0 / kPi); }

}  // namespace daasim

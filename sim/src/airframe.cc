#include "daasim/sim/airframe.h"

#include <array>

#include "daasim/core/error.h"
#include "validate.h"

namespace daasim::sim {
namespace {
// Dimensions from the paper (§4.2.1/4.2.2) and public type data; heights and the
// areas not in the paper are our estimates (see docs/sim.md).
const std::array<AirframeDims, 4>& Presets() {
  static const std::array<AirframeDims, 4> presets = {{
      {"flamingo", 2.9, 4.0, 0.7, 0.25, 0.60, 1.9},
      {"boomerang", 1.5, 2.1, 0.35, 0.10, 0.25, 0.75},
      {"cessna172", 8.28, 11.0, 2.72, 4.0, 10.0, 27.0},
      {"quadcopter", 0.5, 0.5, 0.15, 0.04, 0.04, 0.12},
  }};
  return presets;
}
}  // namespace

void AirframeDims::Validate(std::string_view where) const {
  using internal::RequirePositive;
  RequirePositive(where, "length_m", length_m);
  RequirePositive(where, "span_m", span_m);
  RequirePositive(where, "height_m", height_m);
  RequirePositive(where, "front_area_m2", front_area_m2);
  RequirePositive(where, "side_area_m2", side_area_m2);
  RequirePositive(where, "top_area_m2", top_area_m2);
}

AirframeDims PresetAirframe(std::string_view name) {
  for (const auto& p : Presets())
    if (p.name == name) return p;
  std::string valid;
  for (const auto& n : PresetAirframeNames()) valid += (valid.empty() ? "" : ", ") + n;
  throw Error("unknown airframe preset; valid: " + valid, std::string(name), "airframe");
}

std::vector<std::string> PresetAirframeNames() {
  std::vector<std::string> names;
  for (const auto& p : Presets()) names.push_back(p.name);
  return names;
}

}  // namespace daasim::sim

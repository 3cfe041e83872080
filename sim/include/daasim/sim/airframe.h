#pragma once
// Real aircraft dimensions: what the truth uses for projected size, and what the app
// passes on so the renderer scales its models.

#include <string>
#include <string_view>
#include <vector>

namespace daasim::sim {

// Extents along the body axes and the areas seen along each axis. The projected area
// for a line of sight l (unit, body frame) is |l.x|*front + |l.y|*side + |l.z|*top:
// exact for a box, a fair estimate for a wing-plus-fuselage cross.
struct AirframeDims {
  std::string name = "boomerang";
  double length_m = 1.5;        // nose to tail (body x)
  double span_m = 2.1;          // wing tip to tip (body y)
  double height_m = 0.35;       // including gear/fin (body z)
  double front_area_m2 = 0.10;  // seen head-on
  double side_area_m2 = 0.25;   // seen from the side
  double top_area_m2 = 0.75;    // seen from above (wing + fuselage + tail)

  void Validate(std::string_view where = "AirframeDims") const;
};

// Presets: "flamingo" (the paper's camera aircraft), "boomerang" (its target),
// "cessna172", "quadcopter". Unknown names throw daasim::Error listing the valid ones.
AirframeDims PresetAirframe(std::string_view name);
std::vector<std::string> PresetAirframeNames();

}  // namespace daasim::sim

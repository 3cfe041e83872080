#pragma once
// Encounter geometry: two straight, constant-speed, constant-climb trajectories that
// meet a stated horizontal and vertical miss at a stated time.

#include <Eigen/Core>
#include <string_view>

#include "daasim/sim/aircraft.h"

namespace daasim::sim {

// Encounter angle: 0 head-on, 90 intruder from the ownship's right (flying right to
// left), 180 same direction (overtaking), any value; intruder heading = ownship
// heading + 180 deg + angle. Speeds are along the path (3-D). The closest point of
// approach (CPA) is the horizontal one: at time_to_cpa_s the intruder sits at
// horizontal_miss_m along n (the horizontal relative-velocity direction turned 90 deg
// counter-clockwise seen from above: for a head-on, positive = on the ownship's right;
// for a crossing from the right, positive = passing behind) and vertical_miss_m above
// the ownship (negative: below).
struct EncounterConfig {
  double encounter_angle_deg = 0;
  double ownship_speed_mps = 26;
  double intruder_speed_mps = 25;
  double horizontal_miss_m = 0;
  double vertical_miss_m = 0;
  double time_to_cpa_s = 39;
  double ownship_altitude_m = 450;  // at the CPA, AMSL
  double ownship_climb_mps = 0;
  double intruder_climb_mps = 0;
  double ownship_heading_deg = 0;
  double cpa_east_m = 0, cpa_north_m = 0;  // ownship's horizontal position at the CPA

  void Validate(std::string_view where = "EncounterConfig") const;
};

struct EncounterStart {
  AircraftState ownship, intruder;          // at t = 0
  FlightCommand ownship_cmd, intruder_cmd;  // held for the whole run
};

EncounterStart MakeEncounter(const EncounterConfig& config);

}  // namespace daasim::sim

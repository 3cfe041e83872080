#pragma once
// A sampled correlated encounter as a two-aircraft engagement for sim::Simulation: each
// aircraft flies the sample's speed, vertical-rate and turn-rate series as a command
// schedule (sim::TrajectoryMode::kSchedule), placed so that the sampled geometry (chi,
// beta, hmd, vmd) holds at the model's CPA time. docs/airspace.md.
#include <optional>
#include <string_view>

#include "daasim/airspace/correlated.h"
#include "daasim/sim/simulation.h"

namespace daasim::airspace {

struct EngagementOptions {
  // sim t = 0 is the model's CPA time minus look_ahead_s (a whole number of model steps,
  // <= the CPA's model time); the run lasts look_ahead_s + look_past_s. Past the sample's
  // last step each aircraft holds its last command.
  double look_ahead_s = 30;
  double look_past_s = 10;
  double frame_rate_hz = 15;
  int ownship_aircraft = 1;  // which of the model's aircraft (1 or 2) carries the camera
  // The ownship's schedule acceleration limit; 0: what the sample's speed profile needs.
  // A positive value must be at least that (else the sampled geometry would not be flown).
  double ownship_max_accel_mps2 = 0;
  // Aircraft 2 passes vmd below aircraft 1 (false) or above (true): the model's vmd has no
  // sign.
  bool aircraft2_above = false;
  // Aircraft 1's altitude at the CPA: the sample's (in its layer, >= 1000 ft), or this
  // value (m) — which leaves the model's altitude scope when below 1000 ft.
  std::optional<double> aircraft1_cpa_altitude_m;
  double aircraft1_cpa_heading_deg = 0;    // clockwise from north
  double cpa_east_m = 0, cpa_north_m = 0;  // aircraft 1's horizontal position at the CPA
  // Camera, airframes, jitter, turbulence ... come from here; trajectory, schedules,
  // frame rate and duration are set by ToSimConfig.
  sim::SimConfig base;
  void Validate(const CorrelatedEncounter& e, std::string_view where = "EngagementOptions") const;
};

// Throws daasim::Error for options that do not fit the encounter.
sim::SimConfig ToSimConfig(const CorrelatedEncounter& encounter, const EngagementOptions& options);

}  // namespace daasim::airspace

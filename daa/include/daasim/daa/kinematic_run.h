#pragma once
// Engagements flown on sim's kinematics alone (no rendering): the unequipped run, and the
// closed loop with an avoidance manoeuvre triggered by any sensor model through a
// per-frame callback. The image-in-the-loop run does the same through
// pipeline::EngagementRun::CommandOwnship.

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "daasim/daa/manoeuvre.h"
#include "daasim/daa/outcome.h"
#include "daasim/daa/risk_ratio.h"
#include "daasim/sim/simulation.h"

namespace daasim::daa {

// The trajectories at t = k * sample_dt_s for t <= config.duration_s, as sim::Simulation
// flies them with `seed` (turbulence included). The camera's jitter and gyro do not move
// the aircraft and are not simulated. sample_dt_s finite and > 0 (else daasim::Error).
std::vector<TrajectorySample> FlyUnequipped(const sim::SimConfig& config, uint64_t seed,
                                            double sample_dt_s);

// What a sensor/alerting model says at one frame.
struct Alert {
  std::string level = "alert";
  bool triggers_manoeuvre = true;     // false: recorded for lead times only
  double threat_rel_bearing_rad = 0;  // relative to the ownship's heading, + right
  double threat_elevation_rad = 0;    // above the local horizontal
};
using AlertCallback = std::function<std::optional<Alert>(const sim::FrameTruth&)>;

// The true threat direction of a frame, as a perfect sensor would report it.
Alert TrueThreatAlert(const sim::FrameTruth& frame, std::string level = "alert");

struct ClosedLoopResult {
  std::vector<TrajectorySample> samples;  // one per frame
  std::vector<AlertTime> alerts;          // the first alert of each level, in order raised
  std::optional<double> t_alert_s;        // the alert that triggered the manoeuvre
  std::optional<double> t_manoeuvre_start_s;
};

// Flies the config frame by frame (sim::Simulation::Step): each frame's truth goes to the
// callback; an alert that triggers goes to the manoeuvre, whose command (from its start
// on) the ownship flies from the next frame on.
class ClosedLoopKinematic {
 public:
  ClosedLoopKinematic(const sim::SimConfig& config, uint64_t seed,
                      const ManoeuvreConfig& manoeuvre);
  ClosedLoopResult Run(const AlertCallback& alert) const;

 private:
  sim::SimConfig config_;
  uint64_t seed_;
  ManoeuvreConfig manoeuvre_;
};

// One encounter flown both ways: equipped (ClosedLoopKinematic) and unequipped
// (FlyUnequipped at the frame interval, same seed); the unequipped outcome is computed
// with the equipped run's alerts, so its lead times are before the unmitigated events.
PairedOutcome FlyPairedKinematic(const sim::SimConfig& config, uint64_t seed,
                                 const ManoeuvreConfig& manoeuvre, const AlertCallback& alert,
                                 std::span<const WellClearVolume> volumes, double weight = 1);

}  // namespace daasim::daa

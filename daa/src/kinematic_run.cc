#include "daasim/daa/kinematic_run.h"

#include <algorithm>
#include <cmath>

#include "daasim/core/error.h"
#include "daasim/core/units.h"
#include "daasim/sim/frames.h"

namespace daasim::daa {
namespace {

TrajectorySample Sample(const sim::FrameTruth& f) { return {f.t_s, f.ownship.p_W, f.intruder.p_W}; }

}  // namespace

std::vector<TrajectorySample> FlyUnequipped(const sim::SimConfig& config, uint64_t seed,
                                            double sample_dt_s) {
  DAASIM_REQUIRE(std::isfinite(sample_dt_s) && sample_dt_s > 0, "FlyUnequipped.sample_dt_s",
                 sample_dt_s, "must be finite and > 0");
  // Sim's integration grid does not depend on the frame rate, so frames at the sampling
  // interval give the same trajectories as the configured rate. Jitter and the gyro are
  // camera-only; they are switched off so a rate they would refuse is no error.
  sim::SimConfig c = config;
  c.frame_rate_hz = 1 / sample_dt_s;
  c.jitter.level = sim::JitterLevel::kNone;
  c.gyro.sample_rate_hz = std::max(c.gyro.sample_rate_hz, c.frame_rate_hz);
  c.gyro.time_offset_s = 0;
  c.gyro.simulated = false;
  sim::Simulation sim(c, seed);
  std::vector<TrajectorySample> out;
  out.reserve(static_cast<size_t>(sim.num_frames()));
  sim::FrameTruth f;
  while (sim.Step(&f)) out.push_back(Sample(f));
  return out;
}

Alert TrueThreatAlert(const sim::FrameTruth& frame, std::string level) {
  Alert a;
  a.level = std::move(level);
  a.threat_rel_bearing_rad =
      sim::WrapPi(DegToRad(frame.los_azimuth_deg) - frame.ownship.heading_rad);
  a.threat_elevation_rad = DegToRad(frame.los_elevation_deg);
  return a;
}

ClosedLoopKinematic::ClosedLoopKinematic(const sim::SimConfig& config, uint64_t seed,
                                         const ManoeuvreConfig& manoeuvre)
    : config_(config), seed_(seed), manoeuvre_(manoeuvre) {
  config_.Validate();
  manoeuvre_.Validate();
}

ClosedLoopResult ClosedLoopKinematic::Run(const AlertCallback& alert) const {
  sim::Simulation sim(config_, seed_);
  AvoidanceManoeuvre manoeuvre(manoeuvre_);
  ClosedLoopResult out;
  out.samples.reserve(static_cast<size_t>(sim.num_frames()));
  sim::FrameTruth f;
  while (sim.Step(&f)) {
    out.samples.push_back(Sample(f));
    if (alert) {
      if (const std::optional<Alert> a = alert(f)) {
        const bool seen = std::any_of(out.alerts.begin(), out.alerts.end(),
                                      [&](const AlertTime& t) { return t.level == a->level; });
        if (!seen) out.alerts.push_back({a->level, f.t_s});
        if (a->triggers_manoeuvre) {
          manoeuvre.OnAlert(f.t_s, a->threat_rel_bearing_rad, a->threat_elevation_rad);
        }
      }
    }
    if (const std::optional<sim::FlightCommand> cmd = manoeuvre.Command(f.t_s, f.ownship)) {
      if (!out.t_manoeuvre_start_s) out.t_manoeuvre_start_s = f.t_s;
      sim.CommandOwnship(*cmd, manoeuvre.max_accel_mps2());
    }
  }
  if (manoeuvre.alerted()) out.t_alert_s = manoeuvre.t_alert_s();
  return out;
}

PairedOutcome FlyPairedKinematic(const sim::SimConfig& config, uint64_t seed,
                                 const ManoeuvreConfig& manoeuvre, const AlertCallback& alert,
                                 std::span<const WellClearVolume> volumes, double weight) {
  DAASIM_REQUIRE(std::isfinite(weight) && weight > 0, "FlyPairedKinematic.weight", weight,
                 "must be finite and > 0");
  const ClosedLoopResult equipped = ClosedLoopKinematic(config, seed, manoeuvre).Run(alert);
  const std::vector<TrajectorySample> unequipped =
      FlyUnequipped(config, seed, 1 / config.frame_rate_hz);
  PairedOutcome p;
  p.weight = weight;
  p.equipped = ComputeOutcome(equipped.samples, volumes, equipped.alerts);
  p.unequipped = ComputeOutcome(unequipped, volumes, equipped.alerts);
  return p;
}

}  // namespace daasim::daa

#include "daasim/pipeline/daa_loop.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "daasim/core/error.h"
#include "daasim/core/rng.h"
#include "daasim/core/units.h"
#include "daasim/daa/kinematic_run.h"
#include "daasim/sim/camera.h"
#include "daasim/track/geometry.h"

namespace daasim::pipeline {
namespace {

// A confirmed track within this angle of the true line of sight is the intruder's: ten of
// the paper's pixels, far above the bearing error of a track on the target (≈ 1 mrad) and
// far below the angular distance of the clutter that makes false tracks.
constexpr double kTrueTrackMatch_rad = 0.01;

track::TruthBearing TruthOf(const sim::FrameTruth& t) {
  track::TruthBearing b;
  b.az_rad = DegToRad(t.los_azimuth_deg);
  b.el_rad = DegToRad(t.los_elevation_deg);
  return b;
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

AlertingChain::AlertingChain(const scenarios::DaaSettings& settings, const sim::SimConfig& sim)
    : settings_(settings),
      intrinsics_(sim.camera.Intrinsics()),
      R_BC_(sim.camera.mount.R_BC()),
      sigma_rad_(settings.measurement_sigma_px / intrinsics_.fx),
      tracker_((settings.Validate(), settings.tracker)),
      false_tracks_(kTrueTrackMatch_rad) {}

FrameAlert AlertingChain::Step(const sim::FrameTruth& truth,
                               std::span<const Declaration> declarations) {
  const Eigen::Matrix3d R_WC = PlatformR_WC(truth);
  std::vector<track::BearingMeasurement>& ms = measurements_;
  ms.clear();
  for (const Declaration& d : declarations) {
    if (!settings_.Listens(d.source)) continue;
    if (d.on_target && !figures_.first_declaration_t_s) {
      figures_.first_declaration_t_s = truth.t_s;
      figures_.first_declaration_range_m = truth.range_m;
    }
    track::BearingMeasurement m;
    m.t_s = truth.t_s;
    m.los_W = R_WC * sim::BackProject(intrinsics_, PixelPos{d.u_px, d.v_px});
    m.sigma_rad = sigma_rad_;
    if (d.extent_px) m.angular_size_rad = *d.extent_px / intrinsics_.fx;
    m.statistic = d.statistic;
    ms.push_back(m);
  }
  tracker_.Update(truth.t_s, ms);

  // Truth rates by finite difference over the frame interval.
  track::TruthBearing tb = TruthOf(truth);
  const Eigen::Vector3d truth_los = track::AzElToLos_W({tb.az_rad, tb.el_rad});
  const bool have_rates = last_truth_.has_value() && truth.t_s > last_t_s_;
  if (have_rates) {
    const double dt = truth.t_s - last_t_s_;
    tb.az_rate_rad_s = track::WrapPi(tb.az_rad - last_truth_->az_rad) / dt;
    tb.el_rate_rad_s = (tb.el_rad - last_truth_->el_rad) / dt;
  }
  last_truth_ = tb;
  last_t_s_ = truth.t_s;

  const std::span<const track::Track> tracks = tracker_.tracks();
  false_tracks_.Add(truth.t_s, tracks, std::span<const Eigen::Vector3d>(&truth_los, 1));
  figures_.confirmed_tracks = false_tracks_.true_tracks() + false_tracks_.false_tracks();
  figures_.false_tracks = false_tracks_.false_tracks();
  if (false_tracks_.duration_s() > 0)
    figures_.false_tracks_per_hour = false_tracks_.false_tracks_per_hour();

  FrameAlert alert;
  assessments_.clear();
  for (const track::Track& t : tracks) {
    const bool confirmed = t.status != track::TrackStatus::kTentative;
    if (confirmed && !true_track_id_ && AngleBetween(t.los_W(), truth_los) <= kTrueTrackMatch_rad) {
      true_track_id_ = t.id;
      figures_.confirm_t_s = truth.t_s;
      figures_.confirm_range_m = truth.range_m;
      if (figures_.first_declaration_t_s)
        figures_.time_to_confirm_s = truth.t_s - *figures_.first_declaration_t_s;
    }
    if (confirmed && true_track_id_ == t.id && have_rates) error_stats_.Add(t, tb);
    const track::ThreatAssessment a = track::AssessThreat(t, settings_.threat);
    assessments_.push_back(a);
    if (a.level > alert.level) {
      alert.level = a.level;
      alert.track_id = t.id;
      alert.rel_bearing_rad = track::WrapPi(t.az_rad - truth.ownship.heading_rad);
      alert.elevation_rad = t.el_rad;
      alert.tau_s = a.tau_s;
    }
  }
  if (error_stats_.samples() > 0) {
    figures_.bearing_rms_mrad = error_stats_.rms_bearing_mrad();
    figures_.bearing_rate_rms_mradps = error_stats_.rms_rate_mrad_s();
  }
  // The first time each level was reached; a warning is also a corrective alert.
  for (track::AlertLevel l : {track::AlertLevel::kAdvisory, track::AlertLevel::kCorrective,
                              track::AlertLevel::kWarning}) {
    if (alert.level < l) break;
    const std::string name(track::ToString(l));
    const bool seen = std::any_of(figures_.alerts.begin(), figures_.alerts.end(),
                                  [&](const daa::AlertTime& a) { return a.level == name; });
    if (!seen) figures_.alerts.push_back({name, truth.t_s});
  }
  return alert;
}

std::string AlertingChain::TracksCsvHeader() {
  return "frame,t_s,track_id,status,az_deg,el_deg,az_rate_mrad_s,el_rate_mrad_s,sigma_az_mrad,"
         "sigma_el_mrad,hits,angular_size_mrad,tau_s,los_rate_mrad_s,collision_course,alert,"
         "truth_az_deg,truth_el_deg\n";
}

void AlertingChain::AppendTracksCsvRows(const sim::FrameTruth& truth, std::string* csv) const {
  const std::span<const track::Track> tracks = tracker_.tracks();
  char line[512];
  for (size_t i = 0; i < tracks.size(); ++i) {
    const track::Track& t = tracks[i];
    const track::ThreatAssessment& a = assessments_[i];
    char size[32] = "", tau[32] = "";
    if (t.size.initialised) std::snprintf(size, sizeof(size), "%.4f", t.size.theta_rad() * 1e3);
    if (a.tau_s) std::snprintf(tau, sizeof(tau), "%.3f", *a.tau_s);
    std::snprintf(line, sizeof(line),
                  "%d,%.4f,%d,%s,%.5f,%.5f,%.4f,%.4f,%.4f,%.4f,%d,%s,%s,%.4f,%d,%s,%.5f,%.5f\n",
                  truth.frame, truth.t_s, t.id, std::string(track::ToString(t.status)).c_str(),
                  RadToDeg(t.az_rad), RadToDeg(t.el_rad), t.az_rate_rad_s * 1e3,
                  t.el_rate_rad_s * 1e3, std::sqrt(t.P(0, 0)) * 1e3, std::sqrt(t.P(1, 1)) * 1e3,
                  t.hits, size, tau, a.los_rate_rad_s * 1e3, a.collision_course ? 1 : 0,
                  std::string(track::ToString(a.level)).c_str(), truth.los_azimuth_deg,
                  truth.los_elevation_deg);
    *csv += line;
  }
}

uint64_t SimulationSeed(const scenarios::ScenarioConfig& config) {
  return Rng::DeriveSeed(config.seed, 100);
}

DaaResult MakeDaaResult(const scenarios::ScenarioConfig& config, std::string tier,
                        const AlertingFigures& figures,
                        std::span<const daa::TrajectorySample> equipped,
                        std::optional<double> t_manoeuvre_start_s) {
  DAASIM_CHECK(!equipped.empty());
  // Sampled at the frame times, as the equipped run is, so both outcomes cover the same
  // span of time (max_frames may have cut the equipped run short).
  std::vector<daa::TrajectorySample> unequipped =
      daa::FlyUnequipped(config.sim, SimulationSeed(config), 1 / config.sim.frame_rate_hz);
  if (unequipped.size() > equipped.size()) unequipped.resize(equipped.size());
  const std::vector<daa::WellClearVolume> volumes = daa::DefaultWellClearVolumes();
  DaaResult r;
  r.enabled = true;
  r.tier = std::move(tier);
  r.figures = figures;
  r.trigger_level = std::string(track::ToString(config.daa.trigger));
  for (const daa::AlertTime& a : figures.alerts) {
    if (a.level == r.trigger_level) r.t_trigger_s = a.t_s;
  }
  r.t_manoeuvre_start_s = t_manoeuvre_start_s;
  r.outcome.weight = config.encounter_weight;
  r.outcome.equipped = daa::ComputeOutcome(equipped, volumes, figures.alerts);
  r.outcome.unequipped = daa::ComputeOutcome(unequipped, volumes, figures.alerts);
  r.equipped_samples.assign(equipped.begin(), equipped.end());
  r.unequipped_samples = std::move(unequipped);
  return r;
}

namespace {

nlohmann::ordered_json OptionalJson(const std::optional<double>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json OutcomeJson(const daa::EncounterOutcome& o) {
  nlohmann::ordered_json j;
  j["min_3d_m"] = o.min_3d_m;
  j["t_min_3d_s"] = o.t_min_3d_s;
  j["horizontal_at_min_3d_m"] = o.horizontal_at_min_3d_m;
  j["vertical_at_min_3d_m"] = o.vertical_at_min_3d_m;
  j["min_horizontal_m"] = o.min_horizontal_m;
  j["min_vertical_m"] = o.min_vertical_m;
  auto event = [&](const daa::EventOutcome& e) {
    nlohmann::ordered_json x;
    x["occurred"] = e.occurred();
    x["t_entry_s"] = OptionalJson(e.t_entry_s);
    nlohmann::ordered_json leads = nlohmann::ordered_json::object();
    for (size_t i = 0; i < e.alert_lead_s.size() && i < o.alert_levels.size(); ++i)
      leads[o.alert_levels[i]] = OptionalJson(e.alert_lead_s[i]);
    x["alert_lead_s"] = leads;
    return x;
  };
  j["nmac"] = event(o.nmac);
  for (const daa::EventOutcome& e : o.loss_of_well_clear)
    j["loss_of_well_clear"][e.name] = event(e);
  return j;
}

}  // namespace

nlohmann::ordered_json DaaJson(const DaaResult& r) {
  nlohmann::ordered_json j;
  j["tier"] = r.tier;
  j["weight"] = r.outcome.weight;
  j["trigger_level"] = r.trigger_level;
  j["t_trigger_s"] = OptionalJson(r.t_trigger_s);
  j["t_manoeuvre_start_s"] = OptionalJson(r.t_manoeuvre_start_s);
  nlohmann::ordered_json alerts = nlohmann::ordered_json::object();
  for (const daa::AlertTime& a : r.figures.alerts) alerts[a.level] = a.t_s;
  j["first_alerts_s"] = alerts;
  const AlertingFigures& f = r.figures;
  j["tracks"] = {{"confirmed", f.confirmed_tracks},
                 {"false", f.false_tracks},
                 {"false_per_hour", f.false_tracks_per_hour},
                 {"first_declaration_range_m", OptionalJson(f.first_declaration_range_m)},
                 {"confirm_range_m", OptionalJson(f.confirm_range_m)},
                 {"time_to_confirm_s", OptionalJson(f.time_to_confirm_s)},
                 {"bearing_rms_mrad", OptionalJson(f.bearing_rms_mrad)},
                 {"bearing_rate_rms_mrad_s", OptionalJson(f.bearing_rate_rms_mradps)}};
  j["equipped"] = OutcomeJson(r.outcome.equipped);
  j["unequipped"] = OutcomeJson(r.outcome.unequipped);
  return j;
}

}  // namespace daasim::pipeline

#pragma once
// One encounter's outcome from its two sampled trajectories: closest approach, NMAC,
// loss of well clear for named cylinder volumes, and how long before each event the
// alerts came. Between samples the relative position is interpolated linearly, so the
// minimum and the entry times are not quantised to the sampling. docs/daa_metrics.md.

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace daasim::daa {

struct TrajectorySample {
  double t_s = 0;
  Eigen::Vector3d ownship_p_W = Eigen::Vector3d::Zero();  // m, ENU
  Eigen::Vector3d intruder_p_W = Eigen::Vector3d::Zero();
};

// A cylinder around the ownship: entered when horizontal separation < horizontal_m and
// |vertical separation| < vertical_m at the same time.
struct WellClearVolume {
  std::string name;
  double horizontal_m = 0;
  double vertical_m = 0;

  void Validate(std::string_view where = "WellClearVolume") const;
};

// ASTM F3442/F3442M-20 well clear: 2000 ft / 250 ft ("astm_f3442").
WellClearVolume AstmF3442WellClear();
// RTCA DO-365 non-cooperative well clear: 2200 ft / 450 ft ("do365_noncoop").
WellClearVolume Do365NonCooperativeWellClear();
// Both, in that order.
std::vector<WellClearVolume> DefaultWellClearVolumes();
// The NMAC cylinder: 500 ft / 100 ft (sim::kNmacHorizontal_m, kNmacVertical_m), "nmac".
WellClearVolume NmacVolume();

// The first alert of one level ("corrective", "warning", ...).
struct AlertTime {
  std::string level;
  double t_s = 0;
};

struct EventOutcome {
  std::string name;                 // "nmac" or the volume's name
  std::optional<double> t_entry_s;  // first time inside; nullopt: never entered
  // One per alert given, in that order: t_entry_s - alert t_s (positive: the alert came
  // first); nullopt when the event did not happen.
  std::vector<std::optional<double>> alert_lead_s;

  bool occurred() const { return t_entry_s.has_value(); }
};

struct EncounterOutcome {
  double min_horizontal_m = 0, t_min_horizontal_s = 0;
  double min_vertical_m = 0;  // min |vertical separation| over the whole encounter
  double min_3d_m = 0, t_min_3d_s = 0;
  double horizontal_at_min_3d_m = 0;
  double vertical_at_min_3d_m = 0;  // intruder minus ownship, signed
  EventOutcome nmac;
  std::vector<EventOutcome> loss_of_well_clear;  // one per volume, in the order given
  std::vector<std::string> alert_levels;         // the alerts' levels, in the order given

  bool Nmac() const { return nmac.occurred(); }
  // The index of `level` in alert_levels; nullopt when that level never alerted.
  std::optional<size_t> AlertIndex(std::string_view level) const;
};

// samples: at least one, finite, times strictly increasing; volumes: valid, distinct
// names; alerts: finite times, distinct levels. Else daasim::Error.
EncounterOutcome ComputeOutcome(std::span<const TrajectorySample> samples,
                                std::span<const WellClearVolume> volumes,
                                std::span<const AlertTime> alerts = {});

}  // namespace daasim::daa

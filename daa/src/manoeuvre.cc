#include "daasim/daa/manoeuvre.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "daasim/core/error.h"
#include "daasim/core/units.h"
#include "daasim/sim/frames.h"

namespace daasim::daa {
namespace {

std::string Field(std::string_view where, std::string_view name) {
  return std::string(where) + "." + std::string(name);
}

void RequireAtLeast(std::string_view where, std::string_view name, double v, double lo,
                    bool strict) {
  DAASIM_REQUIRE(std::isfinite(v) && (strict ? v > lo : v >= lo), Field(where, name), v,
                 std::string("must be finite and ") + (strict ? "> " : ">= ") + ToText(lo));
}

// Moves `current` towards `target` by at most max_change.
double Slew(double current, double target, double max_change) {
  return current + std::clamp(target - current, -max_change, max_change);
}

}  // namespace

void ManoeuvreConfig::Validate(std::string_view where) const {
  RequireAtLeast(where, "delay_s", delay_s, 0, false);
  RequireAtLeast(where, "turn_rate_deg_s", turn_rate_deg_s, 0, true);
  RequireAtLeast(where, "turn_accel_deg_s2", turn_accel_deg_s2, 0, true);
  RequireAtLeast(where, "max_heading_change_deg", max_heading_change_deg, 0, true);
  DAASIM_REQUIRE(max_heading_change_deg <= 180, Field(where, "max_heading_change_deg"),
                 max_heading_change_deg, "must be <= 180 (a larger turn heads back at the threat)");
  RequireAtLeast(where, "vertical_rate_mps", vertical_rate_mps, 0, true);
  RequireAtLeast(where, "vertical_accel_mps2", vertical_accel_mps2, 0, true);
  RequireAtLeast(where, "max_altitude_change_m", max_altitude_change_m, 0, true);
  if (speed_change_mps) {
    DAASIM_REQUIRE(std::isfinite(*speed_change_mps), Field(where, "speed_change_mps"),
                   *speed_change_mps, "must be finite");
  }
  RequireAtLeast(where, "speed_accel_mps2", speed_accel_mps2, 0, true);
  RequireAtLeast(where, "min_hold_s", min_hold_s, 0, false);
  RequireAtLeast(where, "release_after_s", release_after_s, 0, false);
}

AvoidanceManoeuvre::AvoidanceManoeuvre(const ManoeuvreConfig& config)
    : config_(config),
      t_alert_s_(std::numeric_limits<double>::infinity()),
      t_start_s_(std::numeric_limits<double>::infinity()),
      t_last_alert_s_(std::numeric_limits<double>::infinity()) {
  config_.Validate();
}

void AvoidanceManoeuvre::OnAlert(double t_s, double threat_rel_bearing_rad,
                                 double threat_elevation_rad) {
  constexpr const char* kWhere = "AvoidanceManoeuvre::OnAlert";
  DAASIM_REQUIRE(std::isfinite(t_s), kWhere, t_s, "alert time must be finite");
  DAASIM_REQUIRE(std::isfinite(threat_rel_bearing_rad) && std::isfinite(threat_elevation_rad),
                 kWhere, threat_rel_bearing_rad, "threat bearing and elevation must be finite");
  if (alerted_) {
    DAASIM_REQUIRE(t_s >= t_last_alert_s_, kWhere, t_s,
                   "alerts must come in time order (last at " + ToText(t_last_alert_s_) + " s)");
    t_last_alert_s_ = t_s;
    return;
  }
  alerted_ = true;
  t_alert_s_ = t_last_alert_s_ = t_s;
  t_start_s_ = t_s + config_.delay_s;
  switch (config_.turn_rule) {
    case TurnRule::kAwayFromThreat:
      turn_sign_ = sim::WrapPi(threat_rel_bearing_rad) > 0 ? -1 : +1;
      break;
    case TurnRule::kLeft:
      turn_sign_ = -1;
      break;
    case TurnRule::kRight:
      turn_sign_ = +1;
      break;
  }
  switch (config_.vertical_rule) {
    case VerticalRule::kAwayFromThreat:
      vertical_sign_ = threat_elevation_rad < 0 ? +1 : -1;
      break;
    case VerticalRule::kClimb:
      vertical_sign_ = +1;
      break;
    case VerticalRule::kDescend:
      vertical_sign_ = -1;
      break;
  }
}

std::optional<sim::FlightCommand> AvoidanceManoeuvre::Command(double t_s,
                                                              const sim::AircraftState& own) {
  constexpr const char* kWhere = "AvoidanceManoeuvre::Command";
  DAASIM_REQUIRE(std::isfinite(t_s), kWhere, t_s, "time must be finite");
  DAASIM_REQUIRE(
      !t_prev_call_s_ || t_s >= *t_prev_call_s_, kWhere, t_s,
      "time must not decrease (last call at " + ToText(t_prev_call_s_.value_or(0)) + " s)");
  // The first call ever has no interval to change the rates over: it holds them.
  const double dt = t_prev_call_s_ ? t_s - *t_prev_call_s_ : 0.0;
  t_prev_call_s_ = t_s;
  // 1 ns: frame times are k / rate, and t_alert + delay need not land on them bit-exactly.
  if (!alerted_ || t_s < t_start_s_ - 1e-9) return std::nullopt;

  const double climb_now = own.v_W.z();
  if (!active_) {
    active_ = true;
    speed_mps_ = own.speed_mps + config_.speed_change_mps.value_or(0.0);
    DAASIM_REQUIRE(speed_mps_ > 0, Field("ManoeuvreConfig", "speed_change_mps"),
                   config_.speed_change_mps.value_or(0.0),
                   "leaves no forward speed (ownship at " + ToText(own.speed_mps) + " m/s)");
    climb_at_start_mps_ = climb_now;
    z_start_m_ = own.p_W.z();
    last_heading_rad_ = own.heading_rad;
  }
  turned_rad_ += sim::WrapPi(own.heading_rad - last_heading_rad_);
  last_heading_rad_ = own.heading_rad;

  const bool released =
      t_s - t_start_s_ >= config_.min_hold_s && t_s - t_last_alert_s_ >= config_.release_after_s;
  const double turn_accel = DegToRad(config_.turn_accel_deg_s2);
  const double v_accel = config_.vertical_accel_mps2;

  double turn_target = 0;
  if (HasTurn()) {
    // Roll out early enough to stop at the heading limit: r^2 / 2a while the rate comes
    // down, plus one interval at the current rate before this command takes hold.
    const double r = std::abs(own.turn_rate_radps);
    const double to_go = DegToRad(config_.max_heading_change_deg) - turn_sign_ * turned_rad_;
    if (released || to_go <= r * r / (2 * turn_accel) + r * dt) turn_done_ = true;
    if (!turn_done_) turn_target = turn_sign_ * DegToRad(config_.turn_rate_deg_s);
  }
  double climb_target = climb_at_start_mps_;  // a turn-only manoeuvre leaves the vertical
  if (HasClimb()) {
    const double c = std::abs(climb_now);
    const double to_go =
        config_.max_altitude_change_m - vertical_sign_ * (own.p_W.z() - z_start_m_);
    if (released || to_go <= c * c / (2 * v_accel) + c * dt) climb_done_ = true;
    climb_target = climb_done_ ? 0.0 : vertical_sign_ * config_.vertical_rate_mps;
  }
  sim::FlightCommand cmd;
  cmd.speed_mps = speed_mps_;
  cmd.turn_rate_radps = Slew(own.turn_rate_radps, turn_target, turn_accel * dt);
  cmd.climb_rate_mps = Slew(climb_now, climb_target, v_accel * dt);
  return cmd;
}

}  // namespace daasim::daa

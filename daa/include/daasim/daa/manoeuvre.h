#pragma once
// The avoidance manoeuvre a detect-and-avoid alert triggers: after a pilot/autopilot
// delay, turn and/or climb away from the threat with rate and acceleration limits, then
// roll out and level off and hold the escape heading and altitude (no return to the plan).
// docs/daa_metrics.md gives the model and where its defaults come from.

#include <optional>
#include <string_view>

#include "daasim/sim/aircraft.h"

namespace daasim::daa {

enum class ManoeuvreMode { kTurn, kClimb, kTurnAndClimb };
// kAwayFromThreat: threat on the right (relative bearing > 0) -> turn left; on the left or
// dead ahead -> turn right (the rules of the air's head-on rule).
enum class TurnRule { kAwayFromThreat, kLeft, kRight };
// kAwayFromThreat: threat below the ownship's horizontal (elevation < 0) -> climb, else
// descend.
enum class VerticalRule { kAwayFromThreat, kClimb, kDescend };

struct ManoeuvreConfig {
  double delay_s = 5;  // alert -> start of the manoeuvre (pilot or autopilot response)
  ManoeuvreMode mode = ManoeuvreMode::kTurnAndClimb;
  TurnRule turn_rule = TurnRule::kAwayFromThreat;
  double turn_rate_deg_s = 15;         // escape turn rate (35 deg bank at 26 m/s)
  double turn_accel_deg_s2 = 10;       // turn-rate change limit: models the roll-in
  double max_heading_change_deg = 90;  // roll out when turned this far (<= 180)
  VerticalRule vertical_rule = VerticalRule::kAwayFromThreat;
  double vertical_rate_mps = 2.5;          // escape climb or descent rate
  double vertical_accel_mps2 = 2.4517;     // climb-rate change limit (0.25 g)
  double max_altitude_change_m = 60;       // level off when this far from the start altitude
  std::optional<double> speed_change_mps;  // added to the speed at the start; none: keep it
  double speed_accel_mps2 = 1;             // limit on the speed change
  // The escape (turning, climbing) ends early, before the limits above, only when both
  // hold: it has lasted min_hold_s and no alert came for release_after_s.
  double min_hold_s = 30;
  double release_after_s = 5;

  void Validate(std::string_view where = "ManoeuvreConfig") const;
};

// One manoeuvre per run: the first alert fixes the start time and the directions; later
// alerts only keep the escape from being released. Command() must be called every frame
// (also before the alert: it returns nullopt then), so it knows the frame interval over
// which it may change the rates.
class AvoidanceManoeuvre {
 public:
  explicit AvoidanceManoeuvre(const ManoeuvreConfig& config);

  // threat_rel_bearing_rad: the threat's bearing relative to the ownship's heading,
  // positive to the right; threat_elevation_rad: above the local horizontal. Finite, and
  // t_s not before the previous alert (else daasim::Error).
  void OnAlert(double t_s, double threat_rel_bearing_rad, double threat_elevation_rad);

  // nullopt before the manoeuvre starts (the ownship keeps its plan); from t_start_s()
  // on, the command to fly until the next call: the rates move towards their targets by
  // at most accel * (t_s - previous call's t_s) from the ownship's current turn rate and
  // climb rate. t_s must not decrease (daasim::Error).
  std::optional<sim::FlightCommand> Command(double t_s, const sim::AircraftState& ownship);

  bool alerted() const { return alerted_; }
  bool active() const { return active_; }  // Command() has started the manoeuvre
  // +infinity until the first alert.
  double t_alert_s() const { return t_alert_s_; }
  double t_start_s() const { return t_start_s_; }
  // The chosen directions (0 until the first alert): +1 right / climb, -1 left / descend.
  int turn_sign() const { return turn_sign_; }
  int vertical_sign() const { return vertical_sign_; }
  // For Simulation::CommandOwnship's speed-change limit.
  double max_accel_mps2() const { return config_.speed_accel_mps2; }
  const ManoeuvreConfig& config() const { return config_; }

 private:
  bool HasTurn() const { return config_.mode != ManoeuvreMode::kClimb; }
  bool HasClimb() const { return config_.mode != ManoeuvreMode::kTurn; }

  ManoeuvreConfig config_;
  bool alerted_ = false, active_ = false;
  double t_alert_s_, t_start_s_, t_last_alert_s_;
  int turn_sign_ = 0, vertical_sign_ = 0;
  std::optional<double> t_prev_call_s_;
  // Captured at the start.
  double speed_mps_ = 0, climb_at_start_mps_ = 0, z_start_m_ = 0;
  double last_heading_rad_ = 0, turned_rad_ = 0;  // signed, accumulated across +-pi
  bool turn_done_ = false, climb_done_ = false;
};

}  // namespace daasim::daa

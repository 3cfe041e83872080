#pragma once
// Kinematic point-mass aircraft with attitude, and the two ways to steer it: a fixed
// command (straight, constant climb) or ENU waypoints flown with rate-limited turns.

#include <Eigen/Core>
#include <string_view>
#include <vector>

#include "daasim/core/rng.h"

namespace daasim::sim {

// What the integrator holds per aircraft. Attitude = path angles plus turbulence:
// yaw = heading + d_yaw, pitch = flight path + d_pitch, roll = bank + d_roll.
struct AircraftState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // m, ENU
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  // m/s, ENU
  double speed_mps = 0;                           // along the path
  double heading_rad = 0;                         // clockwise from north
  double flight_path_rad = 0;                     // climb angle
  double bank_rad = 0;                            // coordinated: tan(bank) = V*turn_rate/g
  double turn_rate_radps = 0;
  double yaw_rad = 0, pitch_rad = 0, roll_rad = 0;  // body attitude
  double odometer_m = 0;                            // path length flown since t = 0

  Eigen::Matrix3d R_WB() const;
};

// Commands held constant over one internal step.
struct FlightCommand {
  double speed_mps = 0;
  double turn_rate_radps = 0;  // positive turns right
  double climb_rate_mps = 0;
};

// Seeded attitude disturbance: an Ornstein-Uhlenbeck process per axis, discretised
// exactly at the internal step, so its statistics do not depend on the step.
struct TurbulenceConfig {
  bool enabled = false;
  double roll_sigma_deg = 1.0;
  double pitch_sigma_deg = 0.5;
  double yaw_sigma_deg = 0.3;
  double time_constant_s = 0.5;

  void Validate(std::string_view where = "TurbulenceConfig") const;
};

struct Waypoint {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // m, ENU
  double speed_mps = 25;                          // on the leg that leaves this point
};

// A flight plan: start at point 0 heading for point 1, fly-by turns at turn_rate_deg_s
// (turns start early by R*tan(dpsi/2) so the aircraft rolls out on the next leg), climb
// or descend to reach each point's altitude. After the last point: straight and level.
struct WaypointPathConfig {
  std::vector<Waypoint> points;
  double turn_rate_deg_s = 10;
  double max_climb_mps = 3;
  double max_accel_mps2 = 1;
  double heading_time_constant_s = 0.5;  // heading error -> turn rate, before the limit

  void Validate(std::string_view where = "WaypointPathConfig") const;
};

// Waypoint guidance: state -> command. Keeps the active leg (the index of the point
// being flown to).
class WaypointGuidance {
 public:
  explicit WaypointGuidance(const WaypointPathConfig& path);
  AircraftState InitialState() const;
  // The command for this state; first moves on to the next leg if the switch is due.
  FlightCommand Command(const AircraftState& s);
  // Advances s by one step under this guidance. A leg switch inside the step is located
  // (the step is split there), so results converge as the step shrinks.
  void Step(double dt_s, AircraftState* s);
  int active_index() const { return active_; }
  bool finished() const { return active_ >= static_cast<int>(path_.points.size()); }

 private:
  struct Leg {
    Eigen::Vector2d direction, to_go;
    double switch_radius_m = 0;
  };
  Leg ActiveLeg(const AircraftState& s) const;
  bool SwitchDue(const AircraftState& s) const;
  double TimeToSwitch(const AircraftState& s) const;  // s from now; +inf if none

  WaypointPathConfig path_;
  int active_ = 1;
};

// A flight flown from a time-stamped command schedule (TrajectoryMode::kSchedule): from
// t_s on, `command` holds until the next entry's t_s. Entry times are taken on the
// integration grid (an entry applies from the first grid time >= t_s), so schedules at
// multiples of the step are flown exactly. After the last entry its command holds.
struct ScheduledCommand {
  double t_s = 0;
  FlightCommand command;
};
struct ScheduledFlightConfig {
  AircraftState initial;                   // at t = 0
  std::vector<ScheduledCommand> commands;  // first at t_s = 0, strictly increasing t_s
  double max_accel_mps2 = 1;               // limit on speed changes toward command.speed_mps
  // The command in force at time t_s (commands[0] before the first entry).
  const FlightCommand& CommandAt(double t_s) const;
  void Validate(std::string_view where = "ScheduledFlightConfig") const;
};

// One fixed internal step of the point-mass model (midpoint rule on position, so the
// error is O(dt^2) and shrinks as the step shrinks). Updates path angles, speed
// (accel-limited), position, velocity and odometer; attitude is set by SetAttitude.
void StepKinematics(const FlightCommand& cmd, double max_accel_mps2, double dt_s, AircraftState* s);

// Turbulence state per aircraft.
class Turbulence {
 public:
  Turbulence(const TurbulenceConfig& config, double dt_s, uint64_t seed);
  void Step();  // advance one internal step
  double d_roll_rad() const { return x_[0]; }
  double d_pitch_rad() const { return x_[1]; }
  double d_yaw_rad() const { return x_[2]; }

 private:
  bool enabled_;
  double a_ = 0;
  double noise_[3] = {0, 0, 0};
  double x_[3] = {0, 0, 0};
  Rng rng_;
};

// yaw/pitch/roll from the path angles plus the disturbance.
void SetAttitude(const Turbulence& turbulence, AircraftState* s);

}  // namespace daasim::sim

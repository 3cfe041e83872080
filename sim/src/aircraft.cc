#include "daasim/sim/aircraft.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <string>

#include "daasim/core/error.h"
#include "daasim/core/units.h"
#include "daasim/sim/frames.h"
#include "validate.h"

namespace daasim::sim {

double WrapPi(double a) {
  a = std::remainder(a, 2 * kPi);
  return a <= -kPi ? a + 2 * kPi : a;
}

Eigen::Matrix3d AircraftState::R_WB() const { return R_WB_FromEuler(yaw_rad, pitch_rad, roll_rad); }

void TurbulenceConfig::Validate(std::string_view where) const {
  internal::RequireNonNegative(where, "roll_sigma_deg", roll_sigma_deg);
  internal::RequireNonNegative(where, "pitch_sigma_deg", pitch_sigma_deg);
  internal::RequireNonNegative(where, "yaw_sigma_deg", yaw_sigma_deg);
  internal::RequirePositive(where, "time_constant_s", time_constant_s);
}

void WaypointPathConfig::Validate(std::string_view where) const {
  using internal::Field;
  DAASIM_REQUIRE(points.size() >= 2, Field(where, "points"), points.size(),
                 "needs at least 2 waypoints");
  for (size_t i = 0; i < points.size(); ++i) {
    const std::string p = Field(where, "points[" + std::to_string(i) + "]");
    internal::RequireFinite(p, "p_W.x", points[i].p_W.x());
    internal::RequireFinite(p, "p_W.y", points[i].p_W.y());
    internal::RequireFinite(p, "p_W.z", points[i].p_W.z());
    internal::RequirePositive(p, "speed_mps", points[i].speed_mps);
    if (i > 0) {
      const double d = (points[i].p_W - points[i - 1].p_W).head<2>().norm();
      DAASIM_REQUIRE(d > 1.0, Field(p, "p_W"), d,
                     "must be more than 1 m (horizontally) from the previous waypoint");
    }
  }
  internal::RequirePositive(where, "turn_rate_deg_s", turn_rate_deg_s);
  internal::RequirePositive(where, "max_climb_mps", max_climb_mps);
  internal::RequirePositive(where, "max_accel_mps2", max_accel_mps2);
  internal::RequirePositive(where, "heading_time_constant_s", heading_time_constant_s);
}

namespace {
double BearingRad(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  return std::atan2(to.x() - from.x(), to.y() - from.y());
}
}  // namespace

WaypointGuidance::WaypointGuidance(const WaypointPathConfig& path) : path_(path) {}

AircraftState WaypointGuidance::InitialState() const {
  AircraftState s;
  s.p_W = path_.points[0].p_W;
  s.speed_mps = path_.points[0].speed_mps;
  s.heading_rad = BearingRad(path_.points[0].p_W, path_.points[1].p_W);
  s.v_W = s.speed_mps * DirectionW(s.heading_rad, 0);
  s.yaw_rad = s.heading_rad;
  return s;
}

WaypointGuidance::Leg WaypointGuidance::ActiveLeg(const AircraftState& s) const {
  const int n = static_cast<int>(path_.points.size());
  const Eigen::Vector3d& from = path_.points[active_ - 1].p_W;
  const Eigen::Vector3d& to = path_.points[active_].p_W;
  Leg leg;
  leg.direction = (to - from).head<2>().normalized();
  leg.to_go = (to - s.p_W).head<2>();
  // Fly-by: start the turn onto the next leg R*tan(dpsi/2) early.
  leg.switch_radius_m = 1.0;
  if (active_ + 1 < n) {
    const double turn =
        WrapPi(BearingRad(to, path_.points[active_ + 1].p_W) - BearingRad(from, to));
    const double radius_m = s.speed_mps / DegToRad(path_.turn_rate_deg_s);
    leg.switch_radius_m =
        std::max(leg.switch_radius_m, radius_m * std::tan(std::min(std::abs(turn), 3.0) / 2));
  }
  return leg;
}

bool WaypointGuidance::SwitchDue(const AircraftState& s) const {
  const Leg leg = ActiveLeg(s);
  return leg.to_go.dot(leg.direction) <= 0 || leg.to_go.norm() <= leg.switch_radius_m;
}

double WaypointGuidance::TimeToSwitch(const AircraftState& s) const {
  constexpr double kNever = std::numeric_limits<double>::infinity();
  if (finished()) return kNever;
  const Leg leg = ActiveLeg(s);
  const Eigen::Vector2d v = s.v_W.head<2>();
  double t = kNever;
  // Linear extrapolation: its error over one step is O(dt^2), so is the switch time's.
  const double along_rate = v.dot(leg.direction);
  if (along_rate > 0) t = std::min(t, leg.to_go.dot(leg.direction) / along_rate);
  const double d = leg.to_go.norm();
  if (d > 0) {
    const double closing = v.dot(leg.to_go) / d;
    if (closing > 0) t = std::min(t, (d - leg.switch_radius_m) / closing);
  }
  return std::max(t, 0.0);
}

FlightCommand WaypointGuidance::Command(const AircraftState& s) {
  const int n = static_cast<int>(path_.points.size());
  const double max_rate = DegToRad(path_.turn_rate_deg_s);
  while (!finished() && SwitchDue(s)) ++active_;
  FlightCommand cmd;
  if (finished()) {  // straight and level along the last leg, at its speed
    const double last_leg = BearingRad(path_.points[n - 2].p_W, path_.points[n - 1].p_W);
    cmd.speed_mps = path_.points[n - 2].speed_mps;
    cmd.turn_rate_radps = std::clamp(
        WrapPi(last_leg - s.heading_rad) / path_.heading_time_constant_s, -max_rate, max_rate);
    return cmd;
  }
  const Waypoint& target = path_.points[active_];
  const double err = WrapPi(BearingRad(s.p_W, target.p_W) - s.heading_rad);
  cmd.turn_rate_radps = std::clamp(err / path_.heading_time_constant_s, -max_rate, max_rate);
  cmd.speed_mps = path_.points[active_ - 1].speed_mps;
  // Climb so the altitude arrives with the aircraft (at least 1 s of look-ahead).
  const double dist_m = (target.p_W - s.p_W).head<2>().norm();
  const double time_to_go_s = std::max(dist_m / std::max(s.speed_mps, 1e-3), 1.0);
  cmd.climb_rate_mps = std::clamp((target.p_W.z() - s.p_W.z()) / time_to_go_s, -path_.max_climb_mps,
                                  path_.max_climb_mps);
  return cmd;
}

void WaypointGuidance::Step(double dt_s, AircraftState* s) {
  const FlightCommand cmd = Command(*s);
  const double t_switch = TimeToSwitch(*s);
  if (t_switch >= dt_s) {
    StepKinematics(cmd, path_.max_accel_mps2, dt_s, s);
    return;
  }
  // Split the step at the switch so the leg change is not rounded to the grid.
  StepKinematics(cmd, path_.max_accel_mps2, t_switch, s);
  ++active_;
  StepKinematics(Command(*s), path_.max_accel_mps2, dt_s - t_switch, s);
}

void StepKinematics(const FlightCommand& cmd, double max_accel_mps2, double dt_s,
                    AircraftState* s) {
  const double v0 = s->speed_mps;
  const double dv = std::clamp(cmd.speed_mps - v0, -max_accel_mps2 * dt_s, max_accel_mps2 * dt_s);
  const double v1 = v0 + dv;
  const double v_mid = 0.5 * (v0 + v1);
  const double psi_mid = s->heading_rad + 0.5 * cmd.turn_rate_radps * dt_s;
  const double gamma = std::asin(std::clamp(cmd.climb_rate_mps / std::max(v_mid, 1e-6), -1.0, 1.0));
  s->p_W += (v_mid * dt_s) * DirectionW(psi_mid, gamma);
  s->odometer_m += v_mid * dt_s;
  s->heading_rad = WrapPi(s->heading_rad + cmd.turn_rate_radps * dt_s);
  s->speed_mps = v1;
  s->flight_path_rad = gamma;
  s->turn_rate_radps = cmd.turn_rate_radps;
  s->bank_rad = std::atan(v1 * cmd.turn_rate_radps / kGravity_mps2);
  s->v_W = v1 * DirectionW(s->heading_rad, gamma);
}

Turbulence::Turbulence(const TurbulenceConfig& config, double dt_s, uint64_t seed)
    : enabled_(config.enabled), rng_(seed) {
  if (!enabled_) return;
  a_ = std::exp(-dt_s / config.time_constant_s);
  const double q = std::sqrt(1 - a_ * a_);  // keeps the stationary sigma exact
  noise_[0] = q * DegToRad(config.roll_sigma_deg);
  noise_[1] = q * DegToRad(config.pitch_sigma_deg);
  noise_[2] = q * DegToRad(config.yaw_sigma_deg);
  // Start in the stationary distribution so there is no warm-up transient.
  x_[0] = DegToRad(config.roll_sigma_deg) * rng_.Normal();
  x_[1] = DegToRad(config.pitch_sigma_deg) * rng_.Normal();
  x_[2] = DegToRad(config.yaw_sigma_deg) * rng_.Normal();
}

void Turbulence::Step() {
  if (!enabled_) return;
  for (int i = 0; i < 3; ++i) x_[i] = a_ * x_[i] + noise_[i] * rng_.Normal();
}

void SetAttitude(const Turbulence& turbulence, AircraftState* s) {
  s->yaw_rad = WrapPi(s->heading_rad + turbulence.d_yaw_rad());
  s->pitch_rad = s->flight_path_rad + turbulence.d_pitch_rad();
  s->roll_rad = WrapPi(s->bank_rad + turbulence.d_roll_rad());
}

const FlightCommand& ScheduledFlightConfig::CommandAt(double t_s) const {
  DAASIM_CHECK(!commands.empty());
  // The tolerance puts an entry at a grid time on that grid step despite rounding.
  const auto after =
      std::upper_bound(commands.begin(), commands.end(), t_s + 1e-9,
                       [](double t, const ScheduledCommand& c) { return t < c.t_s; });
  return after == commands.begin() ? commands.front().command : std::prev(after)->command;
}

void ScheduledFlightConfig::Validate(std::string_view where) const {
  using internal::Field;
  const std::string w(where);
  for (int i = 0; i < 3; ++i) {
    internal::RequireFinite(w, "initial.p_W", initial.p_W[i]);
    internal::RequireFinite(w, "initial.v_W", initial.v_W[i]);
  }
  internal::RequireNonNegative(w, "initial.speed_mps", initial.speed_mps);
  internal::RequireFinite(w, "initial.heading_rad", initial.heading_rad);
  internal::RequireFinite(w, "initial.flight_path_rad", initial.flight_path_rad);
  internal::RequireFinite(w, "initial.turn_rate_radps", initial.turn_rate_radps);
  internal::RequireFinite(w, "initial.bank_rad", initial.bank_rad);
  internal::RequireNonNegative(w, "max_accel_mps2", max_accel_mps2);
  DAASIM_REQUIRE(!commands.empty(), Field(w, "commands"), "", "must hold at least one command");
  DAASIM_REQUIRE(commands.front().t_s == 0, Field(w, "commands[0].t_s"), commands.front().t_s,
                 "must be 0 (the schedule starts the flight)");
  for (size_t i = 0; i < commands.size(); ++i) {
    const std::string c = Field(w, "commands[" + std::to_string(i) + "]");
    internal::RequireFinite(c, "t_s", commands[i].t_s);
    if (i > 0) {
      DAASIM_REQUIRE(commands[i].t_s > commands[i - 1].t_s, Field(c, "t_s"), commands[i].t_s,
                     "must be later than the previous command's t_s");
    }
    internal::RequireNonNegative(c, "command.speed_mps", commands[i].command.speed_mps);
    internal::RequireFinite(c, "command.turn_rate_radps", commands[i].command.turn_rate_radps);
    internal::RequireFinite(c, "command.climb_rate_mps", commands[i].command.climb_rate_mps);
  }
}

}  // namespace daasim::sim

#include "daasim/airspace/engagement.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "daasim/core/error.h"
#include "daasim/core/units.h"

namespace daasim::airspace {
namespace {

std::string Field(std::string_view where, std::string_view name) {
  return std::string(where) + "." + std::string(name);
}

// The reference kinematics cap the vertical rate at 45 deg of flight path.
constexpr double kMaxFlightPathRad = kPi / 4;

int FirstStep(const CorrelatedEncounter& e, double look_ahead_s) {
  return e.cpa_step - static_cast<int>(std::lround(look_ahead_s));
}

double NeededAccel(const AircraftTrack& a, int first, int steps) {
  double need = 0;
  const int n = static_cast<int>(a.speed_mps.size());
  for (int k = first; k < first + steps && k + 1 < n; ++k) {
    need = std::max(need, std::abs(a.speed_mps[k + 1] - a.speed_mps[k]));
  }
  return need;  // per model step of 1 s
}

// Aircraft i's schedule from model step `first` on (sim t = 0 there), placed later.
sim::ScheduledFlightConfig Schedule(const AircraftTrack& a, int first, double duration_s,
                                    double max_accel) {
  sim::ScheduledFlightConfig s;
  const int n = static_cast<int>(a.speed_mps.size());
  s.max_accel_mps2 = max_accel;
  for (int k = first; k < n && k - first <= duration_s; ++k) {
    sim::ScheduledCommand c;
    c.t_s = k - first;
    const double v_next = a.speed_mps[std::min(k + 1, n - 1)];
    c.command.speed_mps = v_next;
    const double v_low = std::min(a.speed_mps[k], v_next);
    const double cap = v_low * std::sin(kMaxFlightPathRad);
    c.command.climb_rate_mps = std::clamp(a.vertical_rate_mps[k], -cap, cap);
    c.command.turn_rate_radps = a.turn_rate_radps[k];
    s.commands.push_back(c);
  }
  s.initial.speed_mps = a.speed_mps[first];
  return s;
}

void SetHeading(double heading_rad, sim::ScheduledFlightConfig* s) {
  sim::AircraftState& x = s->initial;
  x.heading_rad = heading_rad;
  const sim::FlightCommand& c = s->commands.front().command;
  x.flight_path_rad =
      std::asin(std::clamp(c.climb_rate_mps / std::max(x.speed_mps, 1e-6), -1.0, 1.0));
  x.turn_rate_radps = c.turn_rate_radps;
  x.bank_rad = std::atan(x.speed_mps * c.turn_rate_radps / kGravity_mps2);
  x.v_W = x.speed_mps * Eigen::Vector3d(std::sin(heading_rad) * std::cos(x.flight_path_rad),
                                        std::cos(heading_rad) * std::cos(x.flight_path_rad),
                                        std::sin(x.flight_path_rad));
}

// The state at sim time steps*dt, integrated exactly as sim::Simulation does.
sim::AircraftState Fly(const sim::ScheduledFlightConfig& s, double dt, long steps) {
  sim::AircraftState x = s.initial;
  for (long k = 0; k < steps; ++k)
    sim::StepKinematics(s.CommandAt(k * dt), s.max_accel_mps2, dt, &x);
  return x;
}

}  // namespace

void EngagementOptions::Validate(const CorrelatedEncounter& e, std::string_view where) const {
  DAASIM_REQUIRE(
      std::isfinite(look_ahead_s) && look_ahead_s >= 0 && look_ahead_s == std::floor(look_ahead_s),
      Field(where, "look_ahead_s"), look_ahead_s,
      "must be a whole number of seconds >= 0 (model steps are 1 s)");
  DAASIM_REQUIRE(look_ahead_s <= e.cpa_step, Field(where, "look_ahead_s"), look_ahead_s,
                 "must be <= the CPA's model time (" + std::to_string(e.cpa_step) + " s)");
  DAASIM_REQUIRE(std::isfinite(look_past_s) && look_past_s >= 0, Field(where, "look_past_s"),
                 look_past_s, "must be finite and >= 0");
  DAASIM_REQUIRE(look_ahead_s + look_past_s > 0, Field(where, "look_past_s"), look_past_s,
                 "the run must last > 0 s");
  DAASIM_REQUIRE(std::isfinite(frame_rate_hz) && frame_rate_hz > 0, Field(where, "frame_rate_hz"),
                 frame_rate_hz, "must be finite and > 0");
  DAASIM_REQUIRE(ownship_aircraft == 1 || ownship_aircraft == 2, Field(where, "ownship_aircraft"),
                 ownship_aircraft, "must be 1 or 2");
  DAASIM_REQUIRE(std::isfinite(ownship_max_accel_mps2) && ownship_max_accel_mps2 >= 0,
                 Field(where, "ownship_max_accel_mps2"), ownship_max_accel_mps2,
                 "must be finite and >= 0");
  if (aircraft1_cpa_altitude_m) {
    DAASIM_REQUIRE(std::isfinite(*aircraft1_cpa_altitude_m),
                   Field(where, "aircraft1_cpa_altitude_m"), *aircraft1_cpa_altitude_m,
                   "must be finite");
  }
  DAASIM_REQUIRE(std::isfinite(aircraft1_cpa_heading_deg) && std::isfinite(cpa_east_m) &&
                     std::isfinite(cpa_north_m),
                 Field(where, "cpa"), "", "heading and position must be finite");
  const double dt = base.integration_step_s;
  DAASIM_REQUIRE(std::isfinite(dt) && dt > 0 && dt <= 1 &&
                     std::abs(1 / dt - std::round(1 / dt)) < 1e-9 * (1 / dt),
                 Field(where, "base.integration_step_s"), dt,
                 "must divide 1 s (the model step) into a whole number of steps");
  const int first = FirstStep(e, look_ahead_s);
  DAASIM_REQUIRE(first >= 0 && first < e.num_steps(), Field(where, "look_ahead_s"), look_ahead_s,
                 "starts outside the sample's series");
  if (ownship_max_accel_mps2 > 0) {
    const double need =
        NeededAccel(e.aircraft[ownship_aircraft - 1], first, static_cast<int>(look_ahead_s));
    DAASIM_REQUIRE(ownship_max_accel_mps2 >= need, Field(where, "ownship_max_accel_mps2"),
                   ownship_max_accel_mps2,
                   "is below what the sample's speed profile needs before the CPA (" +
                       ToText(need) + " m/s^2)");
  }
}

sim::SimConfig ToSimConfig(const CorrelatedEncounter& e, const EngagementOptions& o) {
  o.Validate(e);
  const int first = FirstStep(e, o.look_ahead_s);
  const double duration = o.look_ahead_s + o.look_past_s;
  const double dt = o.base.integration_step_s;
  const long cpa_steps = std::lround(o.look_ahead_s / dt);

  sim::ScheduledFlightConfig s[2];
  for (int i = 0; i < 2; ++i) {
    double accel = NeededAccel(e.aircraft[i], first, e.num_steps());
    if (i + 1 == o.ownship_aircraft && o.ownship_max_accel_mps2 > 0)
      accel = o.ownship_max_accel_mps2;
    s[i] = Schedule(e.aircraft[i], first, duration, accel);
  }
  // Headings: fly once from north to learn the turn up to the CPA, then start where that
  // turn ends on the wanted CPA heading. The kinematics commute with a rotation about the
  // vertical and with a translation, so the second flight meets the geometry exactly (to
  // rounding) after the shift below.
  const double h1 = DegToRad(o.aircraft1_cpa_heading_deg);
  const double want[2] = {h1, h1 + e.beta_rad};
  sim::AircraftState at_cpa[2];
  for (int i = 0; i < 2; ++i) {
    SetHeading(0, &s[i]);
    const double turned = Fly(s[i], dt, cpa_steps).heading_rad;
    SetHeading(std::remainder(want[i] - turned, 2 * kPi), &s[i]);
    at_cpa[i] = Fly(s[i], dt, cpa_steps);
  }
  // The miss vector: perpendicular to the horizontal relative velocity (so t_cpa is the
  // horizontal closest approach), on aircraft 1's front (chi = 1) or back (chi = 2) side.
  const Eigen::Vector2d fwd1(std::sin(at_cpa[0].heading_rad), std::cos(at_cpa[0].heading_rad));
  const Eigen::Vector2d vr = at_cpa[1].v_W.head<2>() - at_cpa[0].v_W.head<2>();
  Eigen::Vector2d m = vr.norm() > 1e-9 ? Eigen::Vector2d(vr.y(), -vr.x()).normalized() : fwd1;
  const bool front = e.chi == CpaSide::kFront;
  if (front ? m.dot(fwd1) < 0 : m.dot(fwd1) >= 0) m = -m;
  const double z1 = o.aircraft1_cpa_altitude_m.value_or(e.altitude_m);
  const Eigen::Vector3d target1(o.cpa_east_m, o.cpa_north_m, z1);
  const Eigen::Vector3d target2 = target1 + Eigen::Vector3d(e.hmd_m * m.x(), e.hmd_m * m.y(),
                                                            o.aircraft2_above ? e.vmd_m : -e.vmd_m);
  s[0].initial.p_W += target1 - at_cpa[0].p_W;
  s[1].initial.p_W += target2 - at_cpa[1].p_W;

  sim::SimConfig c = o.base;
  c.trajectory = sim::TrajectoryMode::kSchedule;
  c.ownship_schedule = s[o.ownship_aircraft - 1];
  c.intruder_schedule = s[2 - o.ownship_aircraft];
  c.frame_rate_hz = o.frame_rate_hz;
  c.duration_s = duration;
  c.Validate();
  return c;
}

}  // namespace daasim::airspace

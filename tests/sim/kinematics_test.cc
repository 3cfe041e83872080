#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <vector>

#include "daasim/core/rng.h"
#include "daasim/core/units.h"
#include "daasim/sim/aircraft.h"
#include "daasim/sim/encounter.h"
#include "daasim/sim/frames.h"
#include "daasim/sim/simulation.h"

namespace daasim::sim {
namespace {

SimConfig NoJitter(SimConfig c) {
  c.jitter.level = JitterLevel::kNone;
  return c;
}

TEST(KinematicsTest, BodyAndWorldConventions) {
  // Heading north, level: body x = north, y = east, z = down.
  Eigen::Matrix3d r = R_WB_FromEuler(0, 0, 0);
  EXPECT_TRUE(r.col(0).isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_TRUE(r.col(1).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(r.col(2).isApprox(Eigen::Vector3d(0, 0, -1)));
  // Heading east, nose up 10 deg, right wing down 30 deg.
  r = R_WB_FromEuler(kPi / 2, DegToRad(10), DegToRad(30));
  EXPECT_NEAR(r.col(0).x(), std::cos(DegToRad(10)), 1e-12);
  EXPECT_NEAR(r.col(0).z(), std::sin(DegToRad(10)), 1e-12);
  EXPECT_LT(r.col(1).z(), 0);  // right wing below the horizon
}

// Closed form: r(t) = r0 + v t, t* = -r0.v/|v|^2, d* = |r0 + v t*|.
TEST(KinematicsTest, CpaMatchesClosedFormForStraightLineEncounters) {
  Rng rng(11);
  for (int i = 0; i < 50; ++i) {
    EncounterConfig e;
    e.encounter_angle_deg = rng.Uniform(-180, 180);
    e.ownship_speed_mps = rng.Uniform(15, 60);
    e.intruder_speed_mps = rng.Uniform(15, 60);
    e.horizontal_miss_m = rng.Uniform(-300, 300);
    e.vertical_miss_m = rng.Uniform(-50, 50);
    e.time_to_cpa_s = rng.Uniform(10, 60);
    e.ownship_heading_deg = rng.Uniform(0, 360);
    e.ownship_climb_mps = rng.Uniform(-3, 3);
    e.intruder_climb_mps = rng.Uniform(-3, 3);
    SimConfig cfg = NoJitter({});
    cfg.encounter = e;
    cfg.duration_s = e.time_to_cpa_s + 5;
    if ((e.encounter_angle_deg > 175 || e.encounter_angle_deg < -175)) continue;
    Simulation sim(cfg, 3);
    const FrameTruth f0 = sim.Frame(0);
    const Eigen::Vector3d r0 = f0.intruder.p_W - f0.ownship.p_W;
    const Eigen::Vector3d v = f0.intruder.v_W - f0.ownship.v_W;
    const double t_star = -r0.dot(v) / v.squaredNorm();
    const double d_star = (r0 + v * t_star).norm();
    EXPECT_NEAR(f0.cpa.time_s, t_star, 1e-9);
    EXPECT_NEAR(f0.cpa.distance_m, d_star, 1e-9);
    // The horizontal CPA is where the geometry put it: horizontal miss at time_to_cpa.
    const Eigen::Vector2d rh = r0.head<2>(), vh = v.head<2>();
    const double th = -rh.dot(vh) / vh.squaredNorm();
    EXPECT_NEAR(th, e.time_to_cpa_s, 1e-6);
    EXPECT_NEAR((rh + vh * th).norm(), std::abs(e.horizontal_miss_m), 1e-6);
    // Integrated positions follow the straight lines: the minimum sampled range is the
    // closed-form d* (within what frame sampling and the closing speed allow).
    double min_range = 1e18;
    FrameTruth f;
    while (sim.Step(&f)) min_range = std::min(min_range, f.range_m);
    const double sample_bound = v.norm() / cfg.frame_rate_hz;
    EXPECT_GE(min_range, d_star - 1e-6);
    EXPECT_LE(min_range, std::hypot(d_star, sample_bound / 2) + 1e-6);
    // And at the frame nearest the stated time the vertical miss is as stated.
    const FrameTruth at = sim.Frame(static_cast<int>(std::lround(e.time_to_cpa_s * 15)));
    const double dt = at.t_s - e.time_to_cpa_s;
    EXPECT_NEAR(at.vertical_sep_m, e.vertical_miss_m + v.z() * dt, 1e-6);
  }
}

TEST(KinematicsTest, HeadOnGeometryPutsTheMissOnTheRight) {
  EncounterConfig e;
  e.horizontal_miss_m = 50;
  e.vertical_miss_m = -10;
  e.time_to_cpa_s = 20;
  const EncounterStart s = MakeEncounter(e);
  const Eigen::Vector3d own_cpa = s.ownship.p_W + s.ownship.v_W * 20;
  const Eigen::Vector3d int_cpa = s.intruder.p_W + s.intruder.v_W * 20;
  EXPECT_NEAR(own_cpa.x(), 0, 1e-9);
  EXPECT_NEAR(own_cpa.z(), 450, 1e-9);
  EXPECT_NEAR(int_cpa.x() - own_cpa.x(), 50, 1e-9);  // east = right of a north heading
  EXPECT_NEAR(int_cpa.z() - own_cpa.z(), -10, 1e-9);
  EXPECT_NEAR(s.intruder.heading_rad, kPi, 1e-12);
}

// Constant turn at rate w from heading north: circle centred R = V/w to the right.
double TurnError(double dt_s) {
  const double v = 25, w = DegToRad(12), t_end = 20;
  AircraftState s;
  s.speed_mps = v;
  const FlightCommand cmd{v, w, 0};
  const int n = static_cast<int>(std::lround(t_end / dt_s));
  for (int i = 0; i < n; ++i) StepKinematics(cmd, 0, dt_s, &s);
  const double r = v / w, psi = w * t_end;
  const Eigen::Vector3d exact(r * (1 - std::cos(psi)), r * std::sin(psi), 0);
  return (s.p_W - exact).norm();
}

TEST(KinematicsTest, TurnIntegrationErrorShrinksWithTheStep) {
  const std::vector<double> steps = {0.2, 0.1, 0.05, 0.025, 0.0125};
  double prev = TurnError(steps[0]);
  EXPECT_GT(prev, 1e-4);  // the test can fail: the coarse step is visibly wrong
  for (size_t i = 1; i < steps.size(); ++i) {
    const double e = TurnError(steps[i]);
    EXPECT_LT(e, prev / 3.5) << "dt " << steps[i];  // second order: ~4x per halving
    prev = e;
  }
  EXPECT_LT(prev, 1e-3);
}

// A waypoint flight with fly-by turns, climbs and speed changes, at several steps,
// against a fine-step reference: the guidance is sampled once per step (first order)
// and leg switches are located inside the step, so the error halves with the step.
TEST(KinematicsTest, WaypointFlightConvergesAsTheStepShrinks) {
  auto config = [](double dt_s) {
    SimConfig c = NoJitter({});
    c.trajectory = TrajectoryMode::kWaypoints;
    c.ownship_path.points = {
        {{0, 0, 450}, 25}, {{0, 800, 450}, 25}, {{600, 1200, 480}, 28}, {{0, 2000, 450}, 25}};
    c.intruder_path.points = {{{300, 2000, 460}, 22}, {{300, 0, 460}, 22}};
    c.integration_step_s = dt_s;
    c.duration_s = 100;
    return c;
  };
  Simulation reference(config(0.0003125), 1);
  const std::vector<int> frames = {600, 900, 1200};
  std::vector<Eigen::Vector3d> ref;
  for (int k : frames) ref.push_back(reference.Frame(k).ownship.p_W);
  double prev_err = 0;
  for (double dt : {0.04, 0.02, 0.01, 0.005}) {
    Simulation sim(config(dt), 1);
    double err = 0;
    for (size_t i = 0; i < frames.size(); ++i)
      err = std::max(err, (sim.Frame(frames[i]).ownship.p_W - ref[i]).norm());
    if (prev_err > 0) {
      EXPECT_LT(err, prev_err / 1.6) << "dt " << dt;
    }
    prev_err = err;
  }
  EXPECT_LT(prev_err, 5e-3);
}

TEST(KinematicsTest, CoordinatedTurnBank) {
  AircraftState s;
  s.speed_mps = 30;
  StepKinematics({30, DegToRad(10), 0}, 0, 0.01, &s);
  EXPECT_NEAR(std::tan(s.bank_rad), 30 * DegToRad(10) / kGravity_mps2, 1e-12);
  EXPECT_GT(s.bank_rad, 0);  // right turn, right wing down
}

TEST(KinematicsTest, FramesDoNotDependOnFrameRate) {
  SimConfig a = NoJitter({});
  a.trajectory = TrajectoryMode::kWaypoints;
  a.ownship_path.points = {{{0, 0, 450}, 25}, {{0, 800, 450}, 25}, {{600, 1200, 480}, 28}};
  a.intruder_path.points = {{{300, 2000, 460}, 22}, {{300, 0, 460}, 22}};
  SimConfig b = a;
  b.frame_rate_hz = 30;
  Simulation sa(a, 5), sb(b, 5);
  for (int k = 0; k < 600; k += 37) {
    const FrameTruth fa = sa.Frame(k), fb = sb.Frame(2 * k);
    EXPECT_NEAR((fa.ownship.p_W - fb.ownship.p_W).norm(), 0, 1e-9);
    EXPECT_NEAR((fa.intruder.p_W - fb.intruder.p_W).norm(), 0, 1e-9);
  }
}

TEST(KinematicsTest, WaypointPathIsFlownWithRateLimitedTurns) {
  WaypointPathConfig path;
  path.turn_rate_deg_s = 6;
  path.points = {
      {{0, 0, 400}, 25}, {{0, 1500, 400}, 25}, {{1500, 1500, 450}, 30}, {{1500, 0, 450}, 30}};
  path.Validate();
  WaypointGuidance g(path);
  AircraftState s = g.InitialState();
  const double dt = 0.01, r_turn = 30 / DegToRad(6);
  double max_rate = 0, closest1 = 1e9, closest2 = 1e9;
  for (int i = 0; i < 20000 && !g.finished(); ++i) {
    const FlightCommand c = g.Command(s);
    max_rate = std::max(max_rate, std::abs(c.turn_rate_radps));
    StepKinematics(c, path.max_accel_mps2, dt, &s);
    closest1 = std::min(closest1, (s.p_W - path.points[1].p_W).head<2>().norm());
    closest2 = std::min(closest2, (s.p_W - path.points[2].p_W).head<2>().norm());
  }
  EXPECT_TRUE(g.finished());
  EXPECT_LE(max_rate, DegToRad(6) + 1e-12);
  // Fly-by: a 90 deg turn cuts the corner by R (sqrt 2 - 1).
  EXPECT_LT(closest1, 0.5 * r_turn);
  EXPECT_LT(closest2, 0.5 * r_turn);
  EXPECT_NEAR(s.p_W.z(), 450, 1.0);
  EXPECT_NEAR(s.speed_mps, 30, 1e-6);
  EXPECT_NEAR(WrapPi(s.heading_rad - kPi), 0, DegToRad(2));  // last leg flies south
  EXPECT_LT(std::abs(s.p_W.x() - 1500), 30);                 // on the last leg's line
}

TEST(KinematicsTest, CameraFollowsTheBankInATurn) {
  // Waypoint dog-leg: during the right turn the camera's x axis (image right) tips
  // down by the bank angle, the horizon tilts in the image.
  SimConfig c = NoJitter({});
  c.trajectory = TrajectoryMode::kWaypoints;
  c.ownship_path.turn_rate_deg_s = 10;
  c.ownship_path.points = {{{0, 0, 450}, 25}, {{0, 1000, 450}, 25}, {{1000, 1000, 450}, 25}};
  c.intruder_path.points = {{{0, 3000, 450}, 25}, {{0, 2000, 450}, 25}};
  c.duration_s = 80;
  Simulation sim(c, 1);
  FrameTruth f;
  double max_bank = 0;
  while (sim.Step(&f)) {
    max_bank = std::max(max_bank, f.ownship.roll_rad);
    EXPECT_NEAR(f.camera.R_WC.col(0).z(), -std::sin(f.ownship.roll_rad), 1e-9);
    EXPECT_NEAR(f.ownship.roll_rad, f.ownship.bank_rad, 1e-12);  // no turbulence
  }
  EXPECT_NEAR(max_bank, std::atan(25 * DegToRad(10) / kGravity_mps2), 1e-9);
}

TEST(KinematicsTest, TurbulenceDisturbsAttitudeNotPathAndIsSeeded) {
  SimConfig cfg = NoJitter({});
  cfg.ownship_turbulence.enabled = true;
  cfg.ownship_turbulence.roll_sigma_deg = 2;
  Simulation a(cfg, 9), b(cfg, 9), c(cfg, 10);
  cfg.ownship_turbulence.enabled = false;
  Simulation calm(cfg, 9);
  double sum2 = 0;
  int n = 0;
  bool differs = false;
  for (int k = 0; k < 500; ++k) {
    const FrameTruth fa = a.Frame(k), fb = b.Frame(k), fc = c.Frame(k), fq = calm.Frame(k);
    EXPECT_EQ(fa.ownship.roll_rad, fb.ownship.roll_rad);
    differs |= fa.ownship.roll_rad != fc.ownship.roll_rad;
    EXPECT_NEAR((fa.ownship.p_W - fq.ownship.p_W).norm(), 0, 1e-9);
    sum2 += fa.ownship.roll_rad * fa.ownship.roll_rad;
    ++n;
  }
  EXPECT_TRUE(differs);
  const double rms_deg = RadToDeg(std::sqrt(sum2 / n));
  EXPECT_GT(rms_deg, 0.8);
  EXPECT_LT(rms_deg, 4);
}

}  // namespace
}  // namespace daasim::sim

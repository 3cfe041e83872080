// AvoidanceManoeuvre flown on sim::StepKinematics: physics properties of the commands.
#include "daasim/daa/manoeuvre.h"

#include <gtest/gtest.h>

#include <cmath>

#include "daasim/core/error.h"
#include "daasim/core/units.h"
#include "daasim/sim/frames.h"

namespace daasim::daa {
namespace {

constexpr double kStep_s = 1.0 / 150;  // internal integration step
constexpr int kStepsPerFrame = 10;     // 15 Hz control
constexpr double kFrame_s = kStep_s * kStepsPerFrame;

struct Flight {
  std::vector<double> t, heading, turn_rate, climb_rate, z;
  std::vector<bool> commanded;
};

// Straight and level at 26 m/s heading 30 deg; one alert at frame alert_frame.
Flight Fly(const ManoeuvreConfig& cfg, int alert_frame, double bearing_rad, double elevation_rad,
           int frames) {
  sim::AircraftState s;
  s.p_W = {0, 0, 450};
  s.speed_mps = 26;
  s.heading_rad = DegToRad(30);
  sim::FlightCommand cmd{26, 0, 0};
  sim::StepKinematics(cmd, 0, 0, &s);  // sets the velocity from the path angles
  AvoidanceManoeuvre m(cfg);
  Flight f;
  for (int k = 0; k < frames; ++k) {
    const double t = k * kFrame_s;
    if (k == alert_frame) m.OnAlert(t, bearing_rad, elevation_rad);
    const auto c = m.Command(t, s);
    if (c) cmd = *c;
    f.t.push_back(t);
    f.heading.push_back(s.heading_rad);
    f.turn_rate.push_back(s.turn_rate_radps);
    f.climb_rate.push_back(s.v_W.z());
    f.z.push_back(s.p_W.z());
    f.commanded.push_back(c.has_value());
    for (int i = 0; i < kStepsPerFrame; ++i)
      sim::StepKinematics(cmd, m.max_accel_mps2(), kStep_s, &s);
  }
  return f;
}

void ExpectTurnsAndClimbsAfterExactlyTheDelay(double bearing_deg, double elevation_deg,
                                              int turn_sign, int climb_sign) {
  ManoeuvreConfig cfg;             // defaults: 5 s delay, 15 deg/s, 10 deg/s^2, 2.5 m/s, 0.25 g
  constexpr int kAlertFrame = 30;  // t = 2 s
  const int start_frame = kAlertFrame + static_cast<int>(std::lround(cfg.delay_s / kFrame_s));
  const Flight f =
      Fly(cfg, kAlertFrame, DegToRad(bearing_deg), DegToRad(elevation_deg), start_frame + 600);
  for (int k = 0; k < start_frame; ++k) {
    ASSERT_FALSE(f.commanded[k]) << "frame " << k << ": the plan is flown until the delay is up";
  }
  // Frame start_frame's state is the last one under the plan; the next shows the manoeuvre.
  EXPECT_TRUE(f.commanded[start_frame]);
  EXPECT_DOUBLE_EQ(f.heading[start_frame], f.heading[0]);
  EXPECT_DOUBLE_EQ(f.z[start_frame], f.z[0]);
  EXPECT_EQ(turn_sign * f.turn_rate[start_frame + 1] > 0, true);
  EXPECT_EQ(climb_sign * f.climb_rate[start_frame + 1] > 0, true);
  const int one_s = start_frame + 15;
  EXPECT_GT(turn_sign * sim::WrapPi(f.heading[one_s] - f.heading[0]), DegToRad(3));
  EXPECT_GT(climb_sign * (f.z[one_s] - f.z[0]), 0.5);

  const double max_rate = DegToRad(cfg.turn_rate_deg_s),
               max_accel = DegToRad(cfg.turn_accel_deg_s2);
  double peak_rate = 0, peak_climb = 0;
  for (size_t k = 1; k < f.t.size(); ++k) {
    EXPECT_LE(std::abs(f.turn_rate[k]), max_rate * (1 + 1e-12)) << "frame " << k;
    EXPECT_LE(std::abs(f.turn_rate[k] - f.turn_rate[k - 1]), max_accel * kFrame_s * (1 + 1e-9))
        << "frame " << k;
    EXPECT_LE(std::abs(f.climb_rate[k]), cfg.vertical_rate_mps * (1 + 1e-9)) << "frame " << k;
    EXPECT_LE(std::abs(f.climb_rate[k] - f.climb_rate[k - 1]),
              cfg.vertical_accel_mps2 * kFrame_s * (1 + 1e-9))
        << "frame " << k;
    peak_rate = std::max(peak_rate, std::abs(f.turn_rate[k]));
    peak_climb = std::max(peak_climb, std::abs(f.climb_rate[k]));
  }
  EXPECT_NEAR(peak_rate, max_rate, 1e-9) << "the escape turn reaches its rate";
  EXPECT_NEAR(peak_climb, cfg.vertical_rate_mps, 1e-9);
  // Rolled out and levelled off near the limits, holding the escape heading.
  const double turned = turn_sign * sim::WrapPi(f.heading.back() - f.heading[0]);
  EXPECT_NEAR(turned, DegToRad(cfg.max_heading_change_deg), DegToRad(2.0));
  EXPECT_NEAR(f.turn_rate.back(), 0, 1e-12);
  EXPECT_NEAR(climb_sign * (f.z.back() - f.z[0]), cfg.max_altitude_change_m, 1.0);
  EXPECT_NEAR(f.climb_rate.back(), 0, 1e-9);
}

TEST(AvoidanceManoeuvreTest, ThreatRightAndBelowTurnsLeftAndClimbsAfterExactlyTheDelay) {
  ExpectTurnsAndClimbsAfterExactlyTheDelay(25, -3, -1, +1);
}

TEST(AvoidanceManoeuvreTest, ThreatLeftAndAboveTurnsRightAndDescends) {
  ExpectTurnsAndClimbsAfterExactlyTheDelay(-40, 2, +1, -1);
}

TEST(AvoidanceManoeuvreTest, HeadOnTurnsRightAndFixedRulesOverrideTheThreatSide) {
  AvoidanceManoeuvre head_on{ManoeuvreConfig{}};
  head_on.OnAlert(0, 0.0, 0.0);
  EXPECT_EQ(head_on.turn_sign(), +1);
  EXPECT_EQ(head_on.vertical_sign(), -1);
  ManoeuvreConfig fixed;
  fixed.turn_rule = TurnRule::kRight;
  fixed.vertical_rule = VerticalRule::kClimb;
  AvoidanceManoeuvre m(fixed);
  m.OnAlert(0, DegToRad(10), DegToRad(5));
  EXPECT_EQ(m.turn_sign(), +1);
  EXPECT_EQ(m.vertical_sign(), +1);
  // Bearings are wrapped: 350 deg is 10 deg to the left.
  AvoidanceManoeuvre wrapped{ManoeuvreConfig{}};
  wrapped.OnAlert(0, DegToRad(350), 0);
  EXPECT_EQ(wrapped.turn_sign(), +1);
}

TEST(AvoidanceManoeuvreTest, TurnOnlyKeepsTheClimbRateAndClimbOnlyKeepsTheHeading) {
  ManoeuvreConfig turn;
  turn.mode = ManoeuvreMode::kTurn;
  turn.delay_s = 0;
  Flight f = Fly(turn, 0, DegToRad(20), DegToRad(-5), 200);
  for (double c : f.climb_rate) EXPECT_NEAR(c, 0, 1e-12);
  EXPECT_LT(sim::WrapPi(f.heading.back() - f.heading[0]), DegToRad(-80));
  ManoeuvreConfig climb;
  climb.mode = ManoeuvreMode::kClimb;
  climb.delay_s = 0;
  f = Fly(climb, 0, DegToRad(20), DegToRad(-5), 450);  // 30 s
  for (double h : f.heading) EXPECT_DOUBLE_EQ(h, f.heading[0]);
  EXPECT_NEAR(f.z.back() - f.z[0], climb.max_altitude_change_m, 1.0);
}

TEST(AvoidanceManoeuvreTest, TheEscapeIsReleasedAfterTheHoldTimeOnceAlertsStop) {
  ManoeuvreConfig cfg;
  cfg.mode = ManoeuvreMode::kTurn;
  cfg.delay_s = 0;
  cfg.max_heading_change_deg = 180;
  cfg.turn_rate_deg_s = 5;  // 180 deg would take 36 s
  cfg.min_hold_s = 4;
  cfg.release_after_s = 1;
  const Flight f = Fly(cfg, 0, DegToRad(20), 0, 200);  // 13.3 s
  const double turned = -sim::WrapPi(f.heading.back() - f.heading[0]);
  // Turning for ~4 s at 5 deg/s (plus roll-in/out): about 20 deg, far from 180.
  EXPECT_GT(turned, DegToRad(15));
  EXPECT_LT(turned, DegToRad(25));
  EXPECT_NEAR(f.turn_rate.back(), 0, 1e-12);
}

TEST(AvoidanceManoeuvreTest, BadConfigAndBadCallsAreErrors) {
  ManoeuvreConfig c;
  c.delay_s = -1;
  EXPECT_THROW(c.Validate(), Error);
  c = {};
  c.turn_rate_deg_s = 0;
  EXPECT_THROW(c.Validate(), Error);
  c = {};
  c.max_heading_change_deg = 200;
  EXPECT_THROW(c.Validate(), Error);
  c = {};
  c.vertical_accel_mps2 = std::nan("");
  EXPECT_THROW(AvoidanceManoeuvre{c}, Error);
  c = {};
  c.speed_change_mps = -30;
  c.delay_s = 0;
  AvoidanceManoeuvre m(c);
  EXPECT_THROW(m.OnAlert(1, std::nan(""), 0), Error);
  m.OnAlert(1, 0.1, 0);
  EXPECT_THROW(m.OnAlert(0.5, 0.1, 0), Error) << "alerts out of time order";
  sim::AircraftState s;
  s.speed_mps = 20;
  EXPECT_THROW(m.Command(1, s), Error) << "a speed change that leaves no forward speed";
  AvoidanceManoeuvre n{ManoeuvreConfig{}};
  EXPECT_FALSE(n.Command(2, s).has_value());
  EXPECT_THROW(n.Command(1, s), Error) << "time going backwards";
  EXPECT_TRUE(std::isinf(n.t_alert_s()));
}

}  // namespace
}  // namespace daasim::daa

#include "daasim/sim/simulation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "daasim/core/error.h"
#include "daasim/core/units.h"
#include "daasim/sim/frames.h"
#include "validate.h"

namespace daasim::sim {

int SimConfig::NumFrames() const {
  return static_cast<int>(std::floor(duration_s * frame_rate_hz + 1e-9)) + 1;
}

void SimConfig::Validate(std::string_view where) const {
  using internal::Field;
  internal::RequirePositive(where, "frame_rate_hz", frame_rate_hz);
  internal::RequireNonNegative(where, "duration_s", duration_s);
  DAASIM_REQUIRE(duration_s * frame_rate_hz < 1e8, Field(where, "duration_s"), duration_s,
                 "gives more than 1e8 frames");
  internal::RequirePositive(where, "integration_step_s", integration_step_s);
  DAASIM_REQUIRE(integration_step_s <= 1, Field(where, "integration_step_s"), integration_step_s,
                 "must be <= 1 s");
  internal::RequirePositive(where, "tti_window_s", tti_window_s);
  DAASIM_REQUIRE(tti_window_s / integration_step_s <= 1e6, Field(where, "tti_window_s"),
                 tti_window_s, "needs more than 1e6 history steps; use a larger step");
  if (trajectory == TrajectoryMode::kEncounter) {
    encounter.Validate(Field(where, "encounter"));
  } else if (trajectory == TrajectoryMode::kWaypoints) {
    ownship_path.Validate(Field(where, "ownship_path"));
    intruder_path.Validate(Field(where, "intruder_path"));
  } else {
    ownship_schedule.Validate(Field(where, "ownship_schedule"));
    intruder_schedule.Validate(Field(where, "intruder_schedule"));
  }
  ownship_airframe.Validate(Field(where, "ownship_airframe"));
  intruder_airframe.Validate(Field(where, "intruder_airframe"));
  ownship_turbulence.Validate(Field(where, "ownship_turbulence"));
  intruder_turbulence.Validate(Field(where, "intruder_turbulence"));
  camera.Validate(Field(where, "camera"));
  jitter.Validate(Field(where, "jitter"));
  gyro.Validate(frame_rate_hz, Field(where, "gyro"));
  well_clear.Validate(Field(where, "well_clear"));
  for (size_t i = 0; i < traffic.size(); ++i) {
    const std::string w = Field(where, "traffic") + "[" + std::to_string(i) + "]";
    traffic[i].Validate(w);
    for (size_t j = 0; j < i; ++j) {
      DAASIM_REQUIRE(traffic[j].id != traffic[i].id, Field(w, "id"), traffic[i].id,
                     "duplicate object id");
    }
  }
  birds.Validate(Field(where, "birds"));
  DAASIM_REQUIRE(traffic.size() <= static_cast<size_t>(kMaxTraffic), Field(where, "traffic"),
                 traffic.size(), "at most " + std::to_string(kMaxTraffic) + " further intruders");
  DAASIM_REQUIRE(birds.count <= kMaxBirds, Field(where, "birds.count"), birds.count,
                 "at most " + std::to_string(kMaxBirds) + " birds");
  horizon.Validate(Field(where, "horizon"));
  if (jitter.level != JitterLevel::kNone && jitter.model == JitterModel::kBandLimited) {
    // A vibration near a multiple of the frame rate barely moves between frames.
    const double chord = std::abs(std::sin(kPi * jitter.vibration_hz / frame_rate_hz));
    DAASIM_REQUIRE(chord >= 0.2, Field(where, "jitter.vibration_hz"), jitter.vibration_hz,
                   "aliases with " + Field(where, "frame_rate_hz") + " = " + ToText(frame_rate_hz) +
                       " (too close to a multiple of it)");
  }
}

namespace {

// The image-plane truth of an object of dimensions d at state s: centre, box, area, and
// whether the sky is behind it.
void ProjectObject(const CameraIntrinsics& k, const CameraPose& camera,
                   const HorizonConfig& horizon, const AircraftState& s, const AirframeDims& d,
                   ObjectImage* o) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d los_W = s.p_W - camera.p_WC;
  const Eigen::Vector3d p_C = camera.R_WC.transpose() * los_W;
  const auto centre = Project(k, p_C);
  o->in_front = centre.has_value();
  o->centre_px = centre.value_or(PixelPos{nan, nan});
  o->in_view = centre && InImage(k, *centre);
  o->above_horizon =
      std::atan2(los_W.z(), los_W.head<2>().norm()) > horizon.HorizonElevationRad(camera.p_WC.z());
  o->bbox_px = {nan, nan, nan, nan};
  o->area_px2 = nan;
  if (o->in_front) {
    const Eigen::Matrix3d R_CB = camera.R_WC.transpose() * s.R_WB();
    PixelBox box{1e300, 1e300, -1e300, -1e300};
    bool all_in_front = true;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner_B(((c & 1) ? 0.5 : -0.5) * d.length_m,
                                     ((c & 2) ? 0.5 : -0.5) * d.span_m,
                                     ((c & 4) ? 0.5 : -0.5) * d.height_m);
      const auto px = Project(k, p_C + R_CB * corner_B);
      if (!px) {
        all_in_front = false;
        break;
      }
      box = {std::min(box.u_min, px->u), std::min(box.v_min, px->v), std::max(box.u_max, px->u),
             std::max(box.v_max, px->v)};
    }
    if (all_in_front) o->bbox_px = box;
    const double rho = p_C.norm();
    const Eigen::Vector3d l_B = R_CB.transpose() * (p_C / rho);
    const double area_m2 = std::abs(l_B.x()) * d.front_area_m2 +
                           std::abs(l_B.y()) * d.side_area_m2 + std::abs(l_B.z()) * d.top_area_m2;
    // Solid angle A/rho^2 times pixels per steradian off-axis, fx*fy/cos^3(theta).
    const double cos_theta = p_C.z() / rho;
    o->area_px2 = area_m2 / (rho * rho) * k.fx * k.fy / (cos_theta * cos_theta * cos_theta);
  }
}

}  // namespace

struct Simulation::Impl {
  SimConfig config;
  uint64_t seed;
  CameraIntrinsics k;
  Eigen::Matrix3d R_BC;
  double dt_s;
  int window_steps;

  // Grid state at t = step * dt_s.
  long step = 0;
  AircraftState own, intr;
  std::optional<WaypointGuidance> own_guide, intr_guide;
  FlightCommand own_cmd, intr_cmd;  // encounter mode: fixed
  // Set by CommandOwnship: replaces the ownship's plan from then on.
  std::optional<FlightCommand> own_override;
  double own_override_accel_mps2 = 0;
  Turbulence own_turb, intr_turb;
  JitterProcess jitter;
  JitterSample jitter_sample;
  int next_jitter_frame = 0;
  Gyro gyro;
  // The last frame computed, for the next frame's motion (FrameMotion).
  int last_frame = -1;
  Eigen::Matrix3d last_R_WC = Eigen::Matrix3d::Identity();
  FrameMotion last_motion;
  int next_step_frame = 0;
  // Odometers at the last window_steps + 1 grid times (ring).
  std::vector<double> own_odo, intr_odo;
  // Further objects: closed-form in time from the ownship's t = 0 state.
  AircraftState own0;
  std::vector<BirdTrack> birds;
  AirframeDims bird_dims;

  Impl(const SimConfig& c, uint64_t s)
      : config(c),
        seed(s),
        k(c.camera.Intrinsics()),
        R_BC(c.camera.mount.R_BC()),
        dt_s(c.integration_step_s),
        window_steps(std::max(1, static_cast<int>(std::lround(c.tti_window_s / dt_s)))),
        own_turb(c.ownship_turbulence, dt_s, Rng::DeriveSeed(s, 2)),
        intr_turb(c.intruder_turbulence, dt_s, Rng::DeriveSeed(s, 3)),
        jitter(c.jitter, k, c.frame_rate_hz, Rng::DeriveSeed(s, 1)),
        gyro(c.gyro, c.frame_rate_hz, Rng::DeriveSeed(s, 4)),
        own_odo(window_steps + 1),
        intr_odo(window_steps + 1) {
    Reset();
  }

  void Reset() {
    step = 0;
    if (config.trajectory == TrajectoryMode::kEncounter) {
      const EncounterStart e = MakeEncounter(config.encounter);
      own = e.ownship;
      intr = e.intruder;
      own_cmd = e.ownship_cmd;
      intr_cmd = e.intruder_cmd;
      own_guide.reset();
      intr_guide.reset();
    } else if (config.trajectory == TrajectoryMode::kSchedule) {
      own = config.ownship_schedule.initial;
      intr = config.intruder_schedule.initial;
      own_guide.reset();
      intr_guide.reset();
    } else {
      own_guide.emplace(config.ownship_path);
      intr_guide.emplace(config.intruder_path);
      own = own_guide->InitialState();
      intr = intr_guide->InitialState();
    }
    own_turb = Turbulence(config.ownship_turbulence, dt_s, Rng::DeriveSeed(seed, 2));
    intr_turb = Turbulence(config.intruder_turbulence, dt_s, Rng::DeriveSeed(seed, 3));
    jitter.Reset();
    next_jitter_frame = 0;
    gyro.Reset();
    last_frame = -1;
    last_motion = FrameMotion();
    next_step_frame = 0;
    std::fill(own_odo.begin(), own_odo.end(), 0.0);
    std::fill(intr_odo.begin(), intr_odo.end(), 0.0);
    own0 = own;
    for (size_t i = 0; i < config.traffic.size(); ++i) {
      try {
        TrafficState(config.traffic[i], own0, 0);  // geometry the ownship's track allows
      } catch (const Error& e) {
        throw Error(e.problem(), e.value(),
                    "SimConfig.traffic[" + std::to_string(i) + "].encounter_angle_deg");
      }
    }
    birds = MakeBirdTracks(config.birds, own0, Rng::DeriveSeed(seed, 5));
    bird_dims = config.birds.Dims();
  }

  double MaxAccel(bool ownship) const {
    if (config.trajectory == TrajectoryMode::kEncounter) return 0;
    if (config.trajectory == TrajectoryMode::kSchedule) {
      return ownship ? config.ownship_schedule.max_accel_mps2
                     : config.intruder_schedule.max_accel_mps2;
    }
    return ownship ? config.ownship_path.max_accel_mps2 : config.intruder_path.max_accel_mps2;
  }

  bool scheduled() const { return config.trajectory == TrajectoryMode::kSchedule; }

  void Commands(FlightCommand* own_c, FlightCommand* intr_c) {
    const double t = step * dt_s;
    *own_c = own_override  ? *own_override
             : own_guide   ? own_guide->Command(own)
             : scheduled() ? config.ownship_schedule.CommandAt(t)
                           : own_cmd;
    *intr_c = intr_guide    ? intr_guide->Command(intr)
              : scheduled() ? config.intruder_schedule.CommandAt(t)
                            : intr_cmd;
  }

  void AdvanceGrid(long target_step) {
    while (step < target_step) {
      if (own_override) {
        StepKinematics(*own_override, own_override_accel_mps2, dt_s, &own);
      } else if (own_guide) {
        own_guide->Step(dt_s, &own);
      } else if (scheduled()) {
        StepKinematics(config.ownship_schedule.CommandAt(step * dt_s),
                       config.ownship_schedule.max_accel_mps2, dt_s, &own);
      } else {
        StepKinematics(own_cmd, 0, dt_s, &own);
      }
      if (intr_guide) {
        intr_guide->Step(dt_s, &intr);
      } else if (scheduled()) {
        StepKinematics(config.intruder_schedule.CommandAt(step * dt_s),
                       config.intruder_schedule.max_accel_mps2, dt_s, &intr);
      } else {
        StepKinematics(intr_cmd, 0, dt_s, &intr);
      }
      own_turb.Step();
      intr_turb.Step();
      ++step;
      const size_t slot = static_cast<size_t>(step % (window_steps + 1));
      own_odo[slot] = own.odometer_m;
      intr_odo[slot] = intr.odometer_m;
    }
  }

  double MeanSpeed(const AircraftState& now, double t_s, const std::vector<double>& odo) const {
    const long back = std::max(0L, step - window_steps);
    const double span_s = t_s - back * dt_s;
    if (span_s <= 1e-9) return now.speed_mps;
    return (now.odometer_m - odo[static_cast<size_t>(back % (window_steps + 1))]) / span_s;
  }

  // Fills *out with frame k's truth; out->objects keeps its capacity (no allocation per
  // frame once it has held a frame's objects).
  void Frame(int k_frame, FrameTruth* out);
};

void Simulation::Impl::Frame(int kf, FrameTruth* out) {
  DAASIM_REQUIRE(kf >= 0, "Simulation::Frame", kf, "frame index must be >= 0");
  // Going back replays from the start; asking for the same frame again does not.
  if (kf < next_jitter_frame - 1) {
    DAASIM_REQUIRE(!own_override, "Simulation::Frame", kf,
                   "a commanded ownship flight cannot be replayed (frames go forward only)");
    Reset();
  }
  while (next_jitter_frame <= kf) {
    jitter_sample = jitter.Next();
    ++next_jitter_frame;
  }
  const double t = kf / config.frame_rate_hz;
  AdvanceGrid(static_cast<long>(std::floor(t / dt_s + 1e-9)));

  std::vector<ObjectTruth> objects = std::move(out->objects);
  objects.clear();
  FrameTruth& f = *out;
  f = FrameTruth();
  f.objects = std::move(objects);
  f.frame = kf;
  f.t_s = t;
  f.ownship = own;
  f.intruder = intr;
  const double frac_s = t - step * dt_s;
  if (frac_s > 1e-12) {  // partial step on copies: the grid stays frame-rate independent
    FlightCommand oc, ic;
    Commands(&oc, &ic);
    StepKinematics(oc, own_override ? own_override_accel_mps2 : MaxAccel(true), frac_s, &f.ownship);
    StepKinematics(ic, MaxAccel(false), frac_s, &f.intruder);
  }
  SetAttitude(own_turb, &f.ownship);
  SetAttitude(intr_turb, &f.intruder);
  f.jitter = jitter_sample;

  // Camera.
  const Eigen::Matrix3d R_WB_own = f.ownship.R_WB();
  f.camera.R_WC = R_WB_own * R_BC * f.jitter.R_CJ;
  f.camera.p_WC = f.ownship.p_W + R_WB_own * config.camera.mount.offset_B_m;
  if (kf != last_frame) {
    const Eigen::Matrix3d R_prev_cur = last_R_WC.transpose() * f.camera.R_WC;
    std::optional<Eigen::Matrix3d> measured;
    if (config.gyro.simulated) {
      measured = gyro.Measure(kf, f.camera.R_WC);
    } else if (last_frame >= 0 && kf == last_frame + 1) {
      measured = R_prev_cur;
    }
    last_motion = FrameMotion();
    if (kf == last_frame + 1 && measured) {
      last_motion = BackgroundMotion(k, R_prev_cur);
      last_motion.gyro_R_prev_cur = *measured;
    }
    last_frame = kf;
    last_R_WC = f.camera.R_WC;
  }
  f.motion = last_motion;

  // Relative geometry.
  const Eigen::Vector3d r = f.intruder.p_W - f.ownship.p_W;
  const Eigen::Vector3d v = f.intruder.v_W - f.ownship.v_W;
  f.range_m = r.norm();
  f.range_rate_mps = f.range_m > 0 ? r.dot(v) / f.range_m : 0;
  f.closing_speed_mps = -f.range_rate_mps;
  f.horizontal_sep_m = r.head<2>().norm();
  f.vertical_sep_m = r.z();
  f.los_azimuth_deg = RadToDeg(std::atan2(r.x(), r.y()));
  f.los_elevation_deg = RadToDeg(std::atan2(r.z(), f.horizontal_sep_m));

  // Image.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ProjectObject(k, f.camera, config.horizon, f.intruder, config.intruder_airframe, &f);
  for (const TrafficConfig& tc : config.traffic) {
    ObjectTruth& o = f.objects.emplace_back();
    o.id = tc.id;
    o.state = TrafficState(tc, own0, t);
    o.range_m = (o.state.p_W - f.ownship.p_W).norm();
    ProjectObject(k, f.camera, config.horizon, o.state, tc.airframe, &o);
  }
  for (size_t i = 0; i < birds.size(); ++i) {
    ObjectTruth& o = f.objects.emplace_back();
    o.id = kFirstBirdId + static_cast<int>(i);
    o.object_class = ObjectClass::kBird;
    o.state = BirdState(birds[i], t);
    o.range_m = (o.state.p_W - f.ownship.p_W).norm();
    o.dihedral_rad = BirdDihedralRad(config.birds, birds[i], t);
    // The silhouette's centroid: the two wings' centres (a quarter span out, turned up by
    // the dihedral; body z is down), weighted by the area each shows along the line of
    // sight, |n·l| (each wing is a uniform plate).
    AircraftState centroid = o.state;
    {
      const Eigen::Matrix3d R = o.state.R_WB();
      const double a = o.dihedral_rad, r = kBirdWingCentroidSpan * config.birds.wingspan_m;
      const Eigen::Vector3d c_port(0, -r * std::cos(a), -r * std::sin(a));
      const Eigen::Vector3d c_star(0, r * std::cos(a), -r * std::sin(a));
      const Eigen::Vector3d n_port(0, -std::sin(a), std::cos(a)),
          n_star(0, std::sin(a), std::cos(a));
      const Eigen::Vector3d l_B = R.transpose() * (o.state.p_W - f.camera.p_WC).normalized();
      const double w_port = std::abs(n_port.dot(l_B)), w_star = std::abs(n_star.dot(l_B));
      const Eigen::Vector3d c_B =
          w_port + w_star > 1e-9
              ? Eigen::Vector3d((w_port * c_port + w_star * c_star) / (w_port + w_star))
              : Eigen::Vector3d(0.5 * (c_port + c_star));
      centroid.p_W += R * c_B;
    }
    ProjectObject(k, f.camera, config.horizon, centroid, bird_dims, &o);
  }

  // Closest approach, time to impact, NMAC, well clear.
  f.cpa = StraightLineCpa(r, v);
  const Eigen::Vector3d r_cpa = r + v * f.cpa.time_s;
  f.cpa_horizontal_m = r_cpa.head<2>().norm();
  f.cpa_vertical_m = r_cpa.z();
  const double mean_speeds = MeanSpeed(f.ownship, t, own_odo) + MeanSpeed(f.intruder, t, intr_odo);
  f.tti_s = mean_speeds > 0 ? f.range_m / mean_speeds : nan;
  f.nmac = f.horizontal_sep_m < kNmacHorizontal_m && std::abs(f.vertical_sep_m) < kNmacVertical_m;
  const WellClearConfig& wc = config.well_clear;
  const Eigen::Vector2d rh = r.head<2>(), vh = v.head<2>();
  const double rh_n = rh.norm();
  const double rh_dot_vh = rh.dot(vh);
  double tau_mod = std::numeric_limits<double>::infinity();
  if (rh_n <= wc.dmod_m) {
    tau_mod = 0;
  } else if (rh_dot_vh < 0) {
    tau_mod = (wc.dmod_m * wc.dmod_m - rh_n * rh_n) / rh_dot_vh;
  }
  const double t_h = vh.squaredNorm() > 0 ? std::max(0.0, -rh_dot_vh / vh.squaredNorm()) : 0;
  const double hmd = (rh + vh * t_h).norm();
  f.well_clear_lost =
      std::abs(f.vertical_sep_m) <= wc.vertical_m && hmd <= wc.hmd_m && tau_mod <= wc.tau_mod_s;
}

Simulation::Simulation(const SimConfig& config, uint64_t seed) {
  config.Validate();
  impl_ = std::make_unique<Impl>(config, seed);
}
Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

const SimConfig& Simulation::config() const { return impl_->config; }
const CameraIntrinsics& Simulation::intrinsics() const { return impl_->k; }
uint64_t Simulation::seed() const { return impl_->seed; }
int Simulation::num_frames() const { return impl_->config.NumFrames(); }
FrameTruth Simulation::Frame(int k) {
  FrameTruth f;
  impl_->Frame(k, &f);
  impl_->next_step_frame = k + 1;
  return f;
}
bool Simulation::Step(FrameTruth* out) {
  const int k = impl_->next_step_frame;
  if (k >= num_frames()) return false;
  impl_->Frame(k, out);  // in place: out's objects keep their capacity
  impl_->next_step_frame = k + 1;
  return true;
}
void Simulation::Reset() {
  impl_->own_override.reset();
  impl_->Reset();
}
void Simulation::CommandOwnship(const FlightCommand& command, double max_accel_mps2) {
  DAASIM_REQUIRE(std::isfinite(command.speed_mps) && command.speed_mps > 0,
                 "Simulation::CommandOwnship", command.speed_mps, "speed must be finite and > 0");
  DAASIM_REQUIRE(std::isfinite(command.turn_rate_radps) && std::isfinite(command.climb_rate_mps),
                 "Simulation::CommandOwnship", command.turn_rate_radps,
                 "turn and climb rates must be finite");
  DAASIM_REQUIRE(std::isfinite(max_accel_mps2) && max_accel_mps2 >= 0, "Simulation::CommandOwnship",
                 max_accel_mps2, "max_accel_mps2 must be >= 0");
  impl_->own_override = command;
  impl_->own_override_accel_mps2 = max_accel_mps2;
}

// ---- Presets ------------------------------------------------------------------------

namespace {
SimConfig PaperBase() {
  SimConfig c;
  c.ownship_airframe = PresetAirframe("flamingo");
  c.intruder_airframe = PresetAirframe("boomerang");
  // The paper's detection runs saw moderate residual jitter after compensation (§4.2.1);
  // set kExtreme to reproduce the raw footage.
  c.jitter.level = JitterLevel::kModerate;
  c.encounter.ownship_altitude_m = 450;
  return c;
}
}  // namespace

SimConfig PresetEngagement(std::string_view name) {
  SimConfig c = PaperBase();
  EncounterConfig& e = c.encounter;
  if (name == "paper1_head_on") {
    e.encounter_angle_deg = 0;
    e.ownship_speed_mps = 26;
    e.intruder_speed_mps = 25;  // 51 m/s closing
    e.horizontal_miss_m = 20;
    e.vertical_miss_m = 15;
    e.ownship_heading_deg = 60;
    e.time_to_cpa_s = 39.2;  // ~2 km apart at t = 0
  } else if (name == "paper2_head_on") {
    e.encounter_angle_deg = 0;
    e.ownship_speed_mps = 27;
    e.intruder_speed_mps = 26;  // 53 m/s closing
    e.horizontal_miss_m = -15;
    e.vertical_miss_m = 10;
    e.ownship_heading_deg = 240;
    e.time_to_cpa_s = 37.7;
  } else if (name == "paper3_right_angle") {
    // Paper §4.2.1-4.2.2, Fig. 9, Table III: the aircraft converge at right angles on a
    // near-collision course ("adequate height and time separation"), the target emerging
    // gradually (not entering the field of view suddenly), detected at 881 m (HMM) /
    // 893 m (Viterbi) and seen from the side (0.25 m2). The paper gives no speeds or miss
    // distances for it; these are ours (docs/sim.md, "Engagement 3"):
    // - The fixed forward camera (half-angle 25.7 deg) sees a right-angle intruder from
    //   far away only if its asymptotic bearing atan(v_i / v_o) is inside the field of
    //   view, so the intruder flies 12 m/s against the ownship's 26 m/s (engagement 1's
    //   speed): bearing atan(12/26) = 24.8 deg. At 25 m/s it would sit at 43.9 deg and
    //   enter the image only once close, crossing it at > 1 px/frame.
    // - It crosses the ownship's track 8.3 s ahead of it: 90 m horizontal miss (passes
    //   ahead), 20 m above. Image rate = miss x |v_rel| / r^2 = 90 x 28.6 / r^2 rad/s, i.e.
    //   <= 1 px/frame (the filters' design limit) for r >= 427 m, 0.23 px/frame at the
    //   paper's ~890 m; in view from the start (2 km, bearing 22.2 deg) down to ~120 m.
    e.encounter_angle_deg = 90;
    e.ownship_speed_mps = 26;
    e.intruder_speed_mps = 12;
    e.horizontal_miss_m = -90;
    e.vertical_miss_m = 20;
    e.ownship_heading_deg = 0;
    e.time_to_cpa_s = 69.9;  // |v_rel| = 28.64 m/s: 2001 m apart at t = 0
  } else {
    std::string valid;
    for (const auto& n : PresetEngagementNames()) valid += (valid.empty() ? "" : ", ") + n;
    throw Error("unknown engagement preset; valid: " + valid, std::string(name), "engagement");
  }
  c.duration_s = e.time_to_cpa_s + 3;
  return c;
}

std::vector<std::string> PresetEngagementNames() {
  return {"paper1_head_on", "paper2_head_on", "paper3_right_angle"};
}

}  // namespace daasim::sim

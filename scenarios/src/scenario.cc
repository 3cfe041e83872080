#include "daasim/scenarios/scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>

#include "camera_preset.h"
#include "daasim/airspace/correlated.h"
#include "daasim/airspace/engagement.h"
#include "daasim/airspace/model.h"
#include "daasim/core/error.h"
#include "daasim/core/rng.h"

namespace daasim::scenarios {
namespace fs = std::filesystem;
namespace {

const Range kAngle = Range::Between(-360, 360);
const Range kProbability = Range::Between(0, 1);

Schema<sim::EncounterConfig> EncounterSchema() {
  using E = sim::EncounterConfig;
  Schema<E> s("Straight-line encounter geometry, defined at the closest point of approach");
  s.Value("encounter_angle_deg", &E::encounter_angle_deg, "deg",
          "angle between the two tracks: 0 head-on, 90 right angle, 180 overtaking", kAngle);
  s.Value("ownship_speed_mps", &E::ownship_speed_mps, "m/s", "camera aircraft speed",
          Range::Positive());
  s.Value("intruder_speed_mps", &E::intruder_speed_mps, "m/s", "intruder speed", Range::Positive());
  s.Value("horizontal_miss_m", &E::horizontal_miss_m, "m",
          "horizontal miss distance at CPA (signed: + passes right)");
  s.Value("vertical_miss_m", &E::vertical_miss_m, "m", "intruder above ownship at CPA (signed)");
  s.Value("time_to_cpa_s", &E::time_to_cpa_s, "s", "time from the start to the CPA",
          Range::Positive());
  s.Value("ownship_altitude_m", &E::ownship_altitude_m, "m", "ownship altitude AMSL at the CPA");
  s.Value("ownship_climb_mps", &E::ownship_climb_mps, "m/s",
          "ownship climb rate (negative: descent)");
  s.Value("intruder_climb_mps", &E::intruder_climb_mps, "m/s", "intruder climb rate");
  s.Value("ownship_heading_deg", &E::ownship_heading_deg, "deg",
          "ownship heading, clockwise from north", kAngle);
  s.Value("cpa_east_m", &E::cpa_east_m, "m", "ownship east position at the CPA");
  s.Value("cpa_north_m", &E::cpa_north_m, "m", "ownship north position at the CPA");
  return s;
}

Schema<sim::WaypointPathConfig> PathSchema() {
  using P = sim::WaypointPathConfig;
  Schema<sim::Waypoint> wp("A waypoint: ENU position and the speed of the leg that leaves it");
  wp.Numbers("p_W", &sim::Waypoint::p_W, 3, "m", "ENU position [east, north, up]");
  wp.Value("speed_mps", &sim::Waypoint::speed_mps, "m/s", "speed on the leg leaving this point",
           Range::Positive());
  Schema<P> s("Waypoint flight plan (trajectory: waypoints)");
  s.List("points", &P::points, wp);
  s.Value("turn_rate_deg_s", &P::turn_rate_deg_s, "deg/s", "turn rate used at waypoints",
          Range::Positive());
  s.Value("max_climb_mps", &P::max_climb_mps, "m/s", "climb/descent rate limit", Range::Positive());
  s.Value("max_accel_mps2", &P::max_accel_mps2, "m/s^2", "speed change limit", Range::Positive());
  s.Value("heading_time_constant_s", &P::heading_time_constant_s, "s",
          "heading error to turn rate, before the limit", Range::Positive());
  return s;
}

Schema<sim::TurbulenceConfig> TurbulenceSchema() {
  using T = sim::TurbulenceConfig;
  Schema<T> s("Seeded attitude disturbances (first-order Gauss-Markov)");
  s.Value("enabled", &T::enabled, "", "turn turbulence on");
  s.Value("roll_sigma_deg", &T::roll_sigma_deg, "deg", "roll disturbance sigma", Range::AtLeast(0));
  s.Value("pitch_sigma_deg", &T::pitch_sigma_deg, "deg", "pitch disturbance sigma",
          Range::AtLeast(0));
  s.Value("yaw_sigma_deg", &T::yaw_sigma_deg, "deg", "yaw disturbance sigma", Range::AtLeast(0));
  s.Value("time_constant_s", &T::time_constant_s, "s", "correlation time", Range::Positive());
  return s;
}

Schema<sim::WellClearConfig> WellClearSchema() {
  using W = sim::WellClearConfig;
  Schema<W> s("Well-clear volume (DAA MOPS-style thresholds)");
  s.Value("dmod_m", &W::dmod_m, "m", "distance modifier", Range::Positive());
  s.Value("hmd_m", &W::hmd_m, "m", "horizontal miss distance threshold", Range::Positive());
  s.Value("vertical_m", &W::vertical_m, "m", "vertical threshold", Range::Positive());
  s.Value("tau_mod_s", &W::tau_mod_s, "s", "modified tau threshold", Range::Positive());
  return s;
}

Schema<sim::SimConfig> EngagementSchema() {
  using S = sim::SimConfig;
  Schema<S> s("The two-aircraft engagement (sim/)");
  s.Enum("trajectory", &S::trajectory,
         {{"encounter", sim::TrajectoryMode::kEncounter},
          {"waypoints", sim::TrajectoryMode::kWaypoints},
          {"schedule", sim::TrajectoryMode::kSchedule}},
         "how the trajectories are defined (schedule: set by encounter_model)");
  s.Struct("encounter", &S::encounter, EncounterSchema());
  s.Struct("ownship_path", &S::ownship_path, PathSchema());
  s.Struct("intruder_path", &S::intruder_path, PathSchema());
  s.Struct("ownship_turbulence", &S::ownship_turbulence, TurbulenceSchema());
  s.Struct("intruder_turbulence", &S::intruder_turbulence, TurbulenceSchema());
  s.Struct("well_clear", &S::well_clear, WellClearSchema());
  s.Value("frame_rate_hz", &S::frame_rate_hz, "Hz", "camera frame rate", Range::Positive());
  s.Value("duration_s", &S::duration_s, "s", "simulated time", Range::Positive());
  s.Value("integration_step_s", &S::integration_step_s, "s", "fixed kinematics step",
          Range::Positive());
  s.Value("tti_window_s", &S::tti_window_s, "s",
          "window of the mean speeds in the time-to-impact estimate", Range::Positive());
  return s;
}

Schema<sim::CameraConfig> CameraSchema() {
  using C = sim::CameraConfig;
  Schema<sim::MountConfig> mount(
      "Camera mounting on the airframe (body x forward, y right, z down)");
  mount.Value("yaw_deg", &sim::MountConfig::yaw_deg, "deg", "yaw of the optical axis from body x",
              kAngle);
  mount.Value("pitch_deg", &sim::MountConfig::pitch_deg, "deg", "pitch up of the optical axis",
              kAngle);
  mount.Value("roll_deg", &sim::MountConfig::roll_deg, "deg", "roll about the optical axis",
              kAngle);
  mount.Numbers("offset_B_m", &sim::MountConfig::offset_B_m, 3, "m",
                "camera centre in the body frame");
  Schema<C> s("Pinhole camera (defaults: the paper's Basler Scout, 1024x768, 51.4 x 39.5 deg)");
  s.Value("width", &C::width, "px", "image width", Range::Between(8, render::kMaxImageSide));
  s.Value("height", &C::height, "px", "image height", Range::Between(8, render::kMaxImageSide));
  s.Value("fov_h_deg", &C::fov_h_deg, "deg", "horizontal field of view", Range::Open(0, 180));
  s.Value("fov_v_deg", &C::fov_v_deg, "deg", "vertical field of view", Range::Open(0, 180));
  s.Value("preset", &C::preset, "",
          "start from a camera people fly (paper, aot, small_uas): sets width, height, fov, "
          "k1/k2, engagement.frame_rate_hz and scene.sensor.vignetting; keys given in the file "
          "override it wherever they stand");
  s.Value("k1", &C::k1, "",
          "radial distortion d = 1 + k1 r^2 + k2 r^4 on normalised coordinates (rendered and "
          "in truth; r -> r d(r) must increase out to the image corner)");
  s.Value("k2", &C::k2, "", "radial distortion, r^4 term");
  s.Struct("mount", &C::mount, mount);
  return s;
}

Schema<sim::JitterConfig> JitterSchema() {
  using J = sim::JitterConfig;
  Schema<J> s("Camera jitter: apparent inter-frame background motion in px/frame");
  s.Enum("level", &J::level,
         {{"none", sim::JitterLevel::kNone},
          {"low", sim::JitterLevel::kLow},
          {"moderate", sim::JitterLevel::kModerate},
          {"extreme", sim::JitterLevel::kExtreme},
          {"custom", sim::JitterLevel::kCustom}},
         "low 0-1, moderate 1-3, extreme 4-extreme_max_px, custom min_px-max_px");
  s.Enum("model", &J::model,
         {{"independent", sim::JitterModel::kIndependent},
          {"band_limited", sim::JitterModel::kBandLimited}},
         "independent random-direction steps, or vibration plus gust");
  s.Value("extreme_max_px", &J::extreme_max_px, "px/frame", "upper bound of the extreme band",
          Range{4, std::numeric_limits<double>::infinity(), true, false});
  s.Value("min_px", &J::min_px, "px/frame", "custom band lower bound", Range::AtLeast(0));
  s.Value("max_px", &J::max_px, "px/frame", "custom band upper bound", Range::AtLeast(0));
  s.Value("leash_px", &J::leash_px, "px", "pull back towards the boresight (0: automatic)",
          Range::AtLeast(0));
  s.Value("vibration_hz", &J::vibration_hz, "Hz", "band-limited model: vibration frequency",
          Range::Positive());
  s.Value("gust_time_constant_s", &J::gust_time_constant_s, "s",
          "band-limited model: gust correlation time", Range::Positive());
  s.Value("roll_max_deg", &J::roll_max_deg, "deg", "roll jitter amplitude (0: none)",
          Range::AtLeast(0));
  s.Value("roll_hz", &J::roll_hz, "Hz", "band-limited model: roll oscillation", Range::Positive());
  return s;
}

Schema<sim::GyroConfig> GyroSchema() {
  using G = sim::GyroConfig;
  Schema<G> s(
      "Rate gyro on the camera mount, for stabilization.method gyro and hybrid (defaults: a "
      "Bosch BMI088-class MEMS gyro, docs/sim.md)");
  s.Value("sample_rate_hz", &G::sample_rate_hz, "Hz", "output data rate (>= the frame rate)",
          Range::Positive());
  s.Value("noise_density_dps_per_sqrt_hz", &G::noise_density_dps_per_sqrt_hz, "deg/s/sqrt(Hz)",
          "white rate noise density", Range::AtLeast(0));
  s.Value("bias_sigma_dps", &G::bias_sigma_dps, "deg/s",
          "bias at start (per axis, 1 sigma) left after a start-up calibration", Range::AtLeast(0));
  s.Value("bias_random_walk_dps_per_sqrt_s", &G::bias_random_walk_dps_per_sqrt_s, "deg/s/sqrt(s)",
          "bias random walk", Range::AtLeast(0));
  s.Value("scale_factor_sigma", &G::scale_factor_sigma, "",
          "scale-factor error per axis (1 sigma, fixed per run)", Range::Between(0, 0.5));
  s.Value("time_offset_s", &G::time_offset_s, "s",
          "latency: a sample stamped t measured the rate at t minus this (< one frame)",
          Range::AtLeast(0));
  s.Value("quantum_dps", &G::quantum_dps, "deg/s", "output resolution (0: none)",
          Range::AtLeast(0));
  return s;
}

Schema<stabilize::StabilizerConfig> StabilizationSchema() {
  using St = stabilize::StabilizerConfig;
  using Im = stabilize::ImageMethodConfig;
  using Ph = stabilize::PhaseMethodConfig;
  Schema<Im> image("The image method: templates and Lucas-Kanade features in textured tiles");
  image.Value("tile_px", &Im::tile_px, "px", "tile side (multiple of 8)", Range::Between(32, 256));
  image.Value("max_tiles", &Im::max_tiles, "", "tiles used per frame (the most textured)",
              Range::Between(1, 64));
  image.Value("min_tiles", &Im::min_tiles, "", "fewer textured tiles: no estimate",
              Range::Between(1, 64));
  image.Value("min_texture", &Im::min_texture, "DN^2",
              "smaller structure-tensor eigenvalue above which a tile counts as textured",
              Range::AtLeast(0));
  image.Value("features_per_tile", &Im::features_per_tile, "", "corners tracked per tile",
              Range::Between(0, 64));
  image.Value("lk_window_px", &Im::lk_window_px, "px", "Lucas-Kanade window side (odd)",
              Range::Between(5, 63));
  image.Value("lk_iterations", &Im::lk_iterations, "", "Lucas-Kanade iterations per level",
              Range::Between(1, 100));
  image.Value("min_ncc", &Im::min_ncc, "", "template peaks below this correlation are dropped",
              Range::Between(-1, 1));
  image.Value("max_shift_px", &Im::max_shift_px, "px", "search range; larger: no estimate",
              Range::Positive());
  image.Value("inlier_px", &Im::inlier_px, "px", "agreement: votes within this of the median agree",
              Range::Positive());
  image.Value("average_px", &Im::average_px, "px",
              "the result averages the votes within this of the median (<= inlier_px)",
              Range::Positive());
  image.Value("min_support", &Im::min_support, "", "fewer agreeing estimates: no estimate",
              Range::AtLeast(1));
  image.Value("min_inlier_fraction", &Im::min_inlier_fraction, "",
              "fewer agreeing: the estimates disagree, no estimate", Range::Between(0, 1));
  Schema<Ph> phase("The phase method: windowed phase correlation on textured patches");
  phase.Value("patch_px", &Ph::patch_px, "px", "patch side (power of two)",
              Range::Between(32, 512));
  phase.Value("patches", &Ph::patches, "", "patches per frame (2+ must agree)",
              Range::Between(1, 4));
  phase.Value("min_response", &Ph::min_response, "", "weaker correlation peak: no estimate",
              Range::Between(0, 1));
  phase.Value("presmooth_sigma_px", &Ph::presmooth_sigma_px, "px",
              "Gaussian presmoothing of the patches (0: none)", Range::AtLeast(0));
  phase.Value("refine", &Ph::refine, "", "refine each patch's peak with one Lucas-Kanade window");
  phase.Value("min_texture", &Ph::min_texture, "DN^2", "as image.min_texture", Range::AtLeast(0));
  phase.Value("agree_px", &Ph::agree_px, "px", "patches must lie within this of their median",
              Range::Positive());
  phase.Value("max_shift_px", &Ph::max_shift_px, "px", "larger: no estimate", Range::Positive());
  Schema<St> s("Ego-motion compensation between render and CMO (docs/stabilize.md)");
  s.Enum("method", &St::method,
         {{"none", stabilize::Method::kNone},
          {"image", stabilize::Method::kImage},
          {"phase", stabilize::Method::kPhase},
          {"gyro", stabilize::Method::kGyro},
          {"hybrid", stabilize::Method::kHybrid}},
         "none; image (LK features + template matching, the paper's); phase (phase "
         "correlation); gyro (the mount gyro's rotation); hybrid (gyro refined by image)");
  s.Value("correction_decay", &St::correction_decay, "",
          "per frame, the applied correction decays by this factor towards zero",
          Range::Between(0, 1));
  s.Value("max_correction_px", &St::max_correction_px, "px",
          "a larger accumulated correction resets to zero", Range::Positive());
  s.Value("hybrid_search_px", &St::hybrid_search_px, "px",
          "hybrid: image search within this of the gyro's prediction", Range::Positive());
  s.Struct("image", &St::image, image);
  s.Struct("phase", &St::phase, phase);
  return s;
}

Schema<render::View> SceneSchema() {
  using render::View;
  Schema<render::Sun> sun("Sun direction and lighting");
  sun.Value("azimuth_deg", &render::Sun::azimuth_deg, "deg", "from north towards east", kAngle);
  sun.Value("elevation_deg", &render::Sun::elevation_deg, "deg", "above the horizon",
            Range::Between(-90, 90));
  sun.Value("irradiance", &render::Sun::irradiance, "", "direct term on a surface facing the sun",
            Range::AtLeast(0));
  sun.Value("ambient", &render::Sun::ambient, "", "sky-fill term", Range::AtLeast(0));
  Schema<render::Sky> sky(
      "Sky radiance by elevation and sun direction (relative radiance, 1 = white)");
  sky.Value("horizon_radiance", &render::Sky::horizon_radiance, "", "radiance at the horizon",
            Range::AtLeast(0));
  sky.Value("zenith_radiance", &render::Sky::zenith_radiance, "", "radiance at the zenith",
            Range::AtLeast(0));
  sky.Value("horizon_scale_deg", &render::Sky::horizon_scale_deg, "deg",
            "elevation scale of the gradient", Range::Positive());
  sky.Value("sun_glow", &render::Sky::sun_glow, "", "brightening around the sun",
            Range::AtLeast(0));
  sky.Value("sun_glow_width_deg", &render::Sky::sun_glow_width_deg, "deg",
            "angular width of the glow", Range::Positive());
  sky.Value("sun_side", &render::Sky::sun_side, "", "broad brightening on the sun's side",
            Range::AtLeast(0));
  sky.Enum("model", &render::Sky::model,
           {{"gradient", render::SkyModel::kGradient}, {"analytic", render::SkyModel::kAnalytic}},
           "gradient (the keys above); analytic (Perez/Preetham clear sky by the sun's position, "
           "zenith_radiance at the zenith, with sun disc and glare)");
  sky.Value("turbidity", &render::Sky::turbidity, "", "analytic: atmospheric turbidity T",
            Range::Between(1.7, 10));
  sky.Value("sun_disc_radiance", &render::Sky::sun_disc_radiance, "",
            "analytic: radiance of the sun's disc", Range::AtLeast(0));
  sky.Value("sun_disc_deg", &render::Sky::sun_disc_deg, "deg", "analytic: the disc's diameter",
            Range::Between(0.01, 10));
  sky.Value("glare", &render::Sky::glare, "", "analytic: glare radiance at the sun's centre",
            Range::AtLeast(0));
  sky.Value("glare_width_deg", &render::Sky::glare_width_deg, "deg",
            "analytic: angular scale of the glare's exponential fall-off",
            Range::Between(0.05, 20));
  Schema<render::CloudLayer> cloud("A procedural cloud layer (seeded)");
  cloud.Value("altitude_m", &render::CloudLayer::altitude_m, "m", "height of the layer plane");
  cloud.Value("coverage", &render::CloudLayer::coverage, "", "0 clear .. 1 overcast", kProbability);
  cloud.Value("contrast", &render::CloudLayer::contrast, "",
              "relative brightness vs the sky (< 0: dark)", Range::Between(-1, 1));
  cloud.Value("feature_size_m", &render::CloudLayer::feature_size_m, "m", "typical cloud size",
              Range::Positive());
  cloud.Value("softness", &render::CloudLayer::softness, "", "edge softness", Range::Positive());
  cloud.Enum("style", &render::CloudLayer::style,
             {{"flat", render::CloudStyle::kFlat}, {"cumulus", render::CloudStyle::kCumulus}},
             "flat (sky radiance x (1 + contrast)); cumulus (sunlit edges, dark bases, lit tops)");
  cloud.Value("base_darkening", &render::CloudLayer::base_darkening, "",
              "cumulus: the base is the sky's radiance x (1 - this)", kProbability);
  cloud.Value("edge_brightness", &render::CloudLayer::edge_brightness, "",
              "cumulus: sunlit edges are the sky's radiance x (1 + this x phase)",
              Range::Between(0, 10));
  Schema<render::Terrain> terrain("Terrain below the horizon: field patchwork");
  terrain.Value("enabled", &render::Terrain::enabled, "", "draw terrain");
  terrain.Enum(
      "style", &render::Terrain::style,
      {{"mosaic", render::TerrainStyle::kMosaic}, {"landcover", render::TerrainStyle::kLandcover}},
      "mosaic (rows of fields with hedgerows); landcover (Voronoi fields, crops, woods, "
      "water, villages, roads)");
  terrain.Value("ground_z_m", &render::Terrain::ground_z_m, "m", "ground height AMSL");
  terrain.Value("curved_earth", &render::Terrain::curved_earth, "", "horizon dip sqrt(2h/R)");
  terrain.Value("earth_radius_m", &render::Terrain::earth_radius_m, "m", "earth radius",
                Range::Positive());
  terrain.Value("field_size_m", &render::Terrain::field_size_m, "m", "typical field side",
                Range::Positive());
  terrain.Value("mean_albedo", &render::Terrain::mean_albedo, "", "mean ground albedo",
                kProbability);
  terrain.Value("field_contrast", &render::Terrain::field_contrast, "",
                "relative spread of field albedos", kProbability);
  Schema<render::Atmosphere> atmosphere("Haze: transmittance t = exp(-3.912 d / V)");
  atmosphere.Value("visibility_km", &render::Atmosphere::visibility_km, "km",
                   "meteorological visibility V", Range::Positive());
  atmosphere.Value("haze", &render::Atmosphere::haze, "", "apply haze");
  Schema<render::Sensor> sensor("Sensor model after the optics");
  sensor.Value("psf_sigma_px", &render::Sensor::psf_sigma_px, "px", "Gaussian optics PSF (0: none)",
               Range::AtLeast(0));
  sensor.Value("exposure", &render::Sensor::exposure, "", "scales radiance before the gain",
               Range::Positive());
  sensor.Value("gain_dn", &render::Sensor::gain_dn, "DN", "DN per unit radiance at exposure 1",
               Range::Positive());
  sensor.Value("black_level_dn", &render::Sensor::black_level_dn, "DN", "offset",
               Range::Between(0, 255));
  sensor.Value("shot_noise_dn_per_e", &render::Sensor::shot_noise_dn_per_e, "DN/e",
               "conversion gain: shot variance = K signal", Range::AtLeast(0));
  sensor.Value("read_noise_dn", &render::Sensor::read_noise_dn, "DN", "read noise sigma",
               Range::AtLeast(0));
  sensor.Value("prnu_sigma", &render::Sensor::prnu_sigma, "", "fixed-pattern relative gain sigma",
               Range::AtLeast(0));
  sensor.Value("dsnu_sigma_dn", &render::Sensor::dsnu_sigma_dn, "DN", "fixed-pattern offset sigma",
               Range::AtLeast(0));
  sensor.Value("vignetting", &render::Sensor::vignetting, "", "0 off, 1 full cos^4 fall-off",
               kProbability);
  sensor.Value("gamma", &render::Sensor::gamma, "", "out = 255 (x/255)^(1/gamma)",
               Range::Positive());
  sensor.Value("noise", &render::Sensor::noise, "", "add shot and read noise");
  sensor.Value("exposure_time_s", &render::Sensor::exposure_time_s, "s",
               "exposure for motion blur from the camera's rotation (0: none)", Range::AtLeast(0));
  sensor.Value("motion_samples", &render::Sensor::motion_samples, "",
               "sub-exposures for motion blur", Range::Between(1, 64));
  Schema<render::AutoExposure> ae(
      "Auto exposure (off by default): meters each frame and moves the next one's exposure "
      "towards target_dn, e <- e (target/metered)^(1 - exp(-1/tau))");
  ae.Value("enabled", &render::AutoExposure::enabled, "", "follow the scene's brightness");
  ae.Value("target_dn", &render::AutoExposure::target_dn, "DN", "metered level it drives towards",
           Range::Between(1, 254));
  ae.Value("percentile", &render::AutoExposure::percentile, "",
           "0: meter the mean; (0, 1): that quantile of the frame's DN", Range::Between(0, 0.999));
  ae.Value("time_constant_frames", &render::AutoExposure::time_constant_frames, "frames",
           "tau of the controller", Range::Between(0.1, 1000));
  ae.Value("min_exposure", &render::AutoExposure::min_exposure, "", "lower bound",
           Range::Positive());
  ae.Value("max_exposure", &render::AutoExposure::max_exposure, "", "upper bound",
           Range::Positive());
  ae.Value("max_step", &render::AutoExposure::max_step, "",
           "largest factor between two frames' exposures", Range::Between(1.01, 100));
  sensor.Struct("auto_exposure", &render::Sensor::auto_exposure, ae);
  Schema<render::TargetModel> target("Point-target model of the distant intruder");
  target.Value("point_threshold_px", &render::TargetModel::point_threshold_px, "px",
               "projected extent below which the intruder is a point source", Range::Positive());
  target.Value("band_ratio", &render::TargetModel::band_ratio, "",
               "blend band: threshold .. threshold x ratio", Range::AtLeast(1));
  target.Value("min_supersample", &render::TargetModel::min_supersample, "",
               "mesh supersampling per pixel side", Range::Between(1, 16));
  Schema<render::AircraftShading> aircraft("Aircraft surface finish (all intruders)");
  aircraft.Value("specular", &render::AircraftShading::specular, "",
                 "Blinn-Phong sun glint strength (0: matte)", Range::Between(0, 100));
  aircraft.Value("shininess", &render::AircraftShading::shininess, "",
                 "Blinn-Phong exponent (larger: smaller, sharper glint)", Range::Between(1, 10000));
  Schema<View> s("The rendered scene (render/)");
  s.Struct("sun", &View::sun, sun);
  s.Struct("sky", &View::sky, sky);
  s.List("clouds", &View::clouds, cloud);
  s.Struct("terrain", &View::terrain, terrain);
  s.Struct("atmosphere", &View::atmosphere, atmosphere);
  s.Struct("sensor", &View::sensor, sensor);
  s.Struct("target_model", &View::target_model, target);
  s.Struct("aircraft", &View::aircraft, aircraft);
  return s;
}

Schema<DetectorSettings> DetectorSchema() {
  Schema<detector::CmoConfig> cmo("Close-minus-open preprocessing");
  cmo.Value("length", &detector::CmoConfig::length, "px", "structuring element length (odd)",
            Range::Between(3, 63));
  Schema<detector::HmmConfig> hmm("HMM filter bank");
  hmm.Value("patch_radius", &detector::HmmConfig::patch_radius, "px",
            "transition patch radius: 1, 2 (5x5) or 3",
            Range::Between(1, detector::kHmmMaxPatchRadius));
  // The bound the detector enforces with any radius; Validate checks the radius in use.
  hmm.Value("patch_bias_px", &detector::HmmConfig::patch_bias_px, "px/frame",
            "mean motion of each quadrant's patch, at most patch_radius (checked with it)",
            Range::Between(0, detector::kHmmMaxPatchRadius));
  hmm.Value("patch_sigma_px", &detector::HmmConfig::patch_sigma_px, "px",
            "patch spread (0: radius/2)", Range::AtLeast(0));
  hmm.Value("ewma_length", &detector::HmmConfig::ewma_length, "frames",
            "L of the test statistic's EWMA", Range::AtLeast(1));
  hmm.Value("floor_relative", &detector::HmmConfig::floor_relative, "",
            "posterior floor relative to uniform", Range::Between(1e-30, 1e-2));
  Schema<detector::ViterbiConfig> viterbi("Viterbi track-before-detect filter");
  viterbi.Value("beta", &detector::ViterbiConfig::beta, "", "memory factor", Range::Open(0, 1));
  viterbi.Value("nms_radius", &detector::ViterbiConfig::nms_radius, "px",
                "non-maximal suppression radius", Range::Between(0, 32));
  Schema<DetectorSettings> s("The detector (detector/)");
  s.Enum("algorithms", &DetectorSettings::algorithms,
         {{"both", Algorithms::kBoth},
          {"hmm", Algorithms::kHmm},
          {"viterbi", Algorithms::kViterbi},
          {"external", Algorithms::kExternal},
          {"hmm+external", Algorithms::kHmmExternal},
          {"viterbi+external", Algorithms::kViterbiExternal},
          {"all", Algorithms::kAll}},
         "which detectors run (both: hmm and viterbi; all: both and external)");
  s.Struct("cmo", &DetectorSettings::cmo, cmo);
  s.Struct("hmm", &DetectorSettings::hmm, hmm);
  s.Value("likelihood_file", &DetectorSettings::likelihood_file, "",
          "HMM likelihood table CSV (empty: the shipped trained table)");
  s.Value("hmm_threshold", &DetectorSettings::hmm_threshold, "", "operational threshold on eta",
          Range::AtLeast(0));
  s.Struct("viterbi", &DetectorSettings::viterbi, viterbi);
  s.Value("viterbi_threshold", &DetectorSettings::viterbi_threshold, "",
          "operational threshold on lambda", Range::AtLeast(0));
  using X = ExternalDetectorSettings;
  Schema<X> ext("A user's detector program (docs/external_detector.md)");
  ext.Strings("command", &X::command,
              "program and arguments, no shell; relative paths: the scenario's folder");
  ext.Enum("input", &X::input, {{"frame", X::Input::kFrame}, {"cmo", X::Input::kCmo}},
           "what it is sent: the grey frame the CMO is taken of, or the CMO output");
  ext.Value("timeout_s", &X::timeout_s, "s", "per-frame limit for its answer", Range::Positive());
  ext.Value("startup_timeout_s", &X::startup_timeout_s, "s",
            "added to the first frame's limit (program start)", Range::AtLeast(0));
  ext.Value("threshold", &X::threshold, "", "declare when the best score exceeds this");
  ext.Value("name", &X::name, "", "algorithm name in the outputs (not hmm or viterbi)");
  s.Struct("external", &DetectorSettings::external, ext);
  return s;
}

Schema<eval::EvalConfig> EvalSchema() {
  using E = eval::EvalConfig;
  Schema<E> s("Evaluation against the truth (eval/)");
  s.Value("track_radius_px", &E::track_radius_px, "px", "successful tracking radius",
          Range::Positive());
  s.Value("target_radius_min_px", &E::target_radius_min_px, "px",
          "target pixels: within max(this, projected half-extent) of the truth", Range::Positive());
  s.Value("consistent_frames", &E::consistent_frames, "frames", "consistent-detection window",
          Range::Between(1, 10000));
  s.Enum("target_value", &E::target_value,
         {{eval::TargetValueName(E::TargetValue::kMean), E::TargetValue::kMean},
          {eval::TargetValueName(E::TargetValue::kPeak), E::TargetValue::kPeak}},
         "P_T in TDSNR/dDSNR: maximum (peak) or mean of the output over the target pixels");
  s.Enum("hmm_min_value", &E::hmm_min_value,
         {{eval::HmmMinValueName(E::HmmMinValue::kFloor), E::HmmMinValue::kFloor},
          {eval::HmmMinValueName(E::HmmMinValue::kUniform), E::HmmMinValue::kUniform}},
         "lowest HMM posterior value P_T/P_N/P_F see: the posterior floor, or the uniform prior "
         "1/N (below it counts as 1/N)");
  s.Enum("viterbi_map", &E::viterbi_map,
         {{eval::ViterbiMapName(E::ViterbiMap::kDmax), E::ViterbiMap::kDmax},
          {eval::ViterbiMapName(E::ViterbiMap::kNms), E::ViterbiMap::kNms}},
         "Viterbi map scored: D_max, or D_max after non-maximum suppression");
  return s;
}

Schema<AircraftSetup> AircraftSchema(const std::string& doc) {
  Schema<AircraftSetup> s(doc);
  s.Value("airframe", &AircraftSetup::airframe, "",
          "dimension preset (boomerang, cessna172, flamingo, quadcopter)");
  s.Value("model", &AircraftSetup::model, "",
          "shipped model name or a .glb/.gltf path (empty: the airframe's model; ownship: unused)");
  return s;
}

Schema<TrafficSetup> TrafficSchema() {
  using T = TrafficSetup;
  Schema<T> s(
      "A further intruder: straight line relative to the ownship's initial track (conventions "
      "as engagement.encounter)");
  s.Value(
      "id", [](auto& t) -> auto& { return t.geometry.id; }, "",
      "object id in the truth (unique; 1 is the intruder, birds from 1000)",
      Range::Between(2, sim::kMaxTrafficId));
  s.Value(
      "airframe", [](auto& t) -> auto& { return t.aircraft.airframe; }, "",
      "dimension preset (boomerang, cessna172, flamingo, quadcopter)");
  s.Value(
      "model", [](auto& t) -> auto& { return t.aircraft.model; }, "",
      "shipped model name or a .glb/.gltf path (empty: the airframe's model)");
  s.Value(
      "encounter_angle_deg", [](auto& t) -> auto& { return t.geometry.encounter_angle_deg; }, "deg",
      "0 head-on, 90 from the right, 180 overtaking", kAngle);
  s.Value(
      "speed_mps", [](auto& t) -> auto& { return t.geometry.speed_mps; }, "m/s", "speed",
      Range::Positive());
  s.Value(
      "climb_mps", [](auto& t) -> auto& { return t.geometry.climb_mps; }, "m/s", "climb rate");
  s.Value(
      "horizontal_miss_m", [](auto& t) -> auto& { return t.geometry.horizontal_miss_m; }, "m",
      "horizontal miss at its CPA (signed as encounter.horizontal_miss_m)");
  s.Value(
      "vertical_miss_m", [](auto& t) -> auto& { return t.geometry.vertical_miss_m; }, "m",
      "height above the ownship at its CPA (signed)");
  s.Value(
      "time_to_cpa_s", [](auto& t) -> auto& { return t.geometry.time_to_cpa_s; }, "s",
      "time from the start to its CPA", Range::AtLeast(0));
  return s;
}

Schema<sim::BirdsConfig> BirdsSchema() {
  using B = sim::BirdsConfig;
  Schema<B> s("Birds wandering in a box along the ownship's initial track (docs/sim.md)");
  s.Value("count", &B::count, "", "number of birds (ids 1000, 1001, ...)",
          Range::Between(0, sim::kMaxBirds));
  s.Value("wingspan_m", &B::wingspan_m, "m", "wing span", Range::Positive());
  s.Value("speed_mps", &B::speed_mps, "m/s", "mean flight speed", Range::AtLeast(0));
  s.Value("along_min_m", &B::along_min_m, "m", "box start ahead of the ownship's t = 0 position");
  s.Value("along_max_m", &B::along_max_m, "m", "box end ahead of the ownship's t = 0 position");
  s.Value("half_width_m", &B::half_width_m, "m", "box half width across the track",
          Range::AtLeast(0));
  s.Value("half_height_m", &B::half_height_m, "m", "box half height about the track",
          Range::AtLeast(0));
  s.Value("wander_m", &B::wander_m, "m", "amplitude of the seeded wander", Range::AtLeast(0));
  s.Value("flap_hz", &B::flap_hz, "Hz", "wing-beat frequency", Range::AtLeast(0));
  s.Value("flap_amplitude_deg", &B::flap_amplitude_deg, "deg", "wing-beat dihedral amplitude",
          Range::Between(0, 80));
  return s;
}

Schema<DaaSettings> DaaSchema() {
  using D = DaaSettings;
  using track::AlertLevel;
  Schema<track::TrackerConfig> tr("Bearings-only tracker (docs/track.md)");
  using T = track::TrackerConfig;
  tr.Value("accel_psd_rad2_s3", &T::accel_psd_rad2_s3, "rad^2/s^3",
           "PSD of the white angular acceleration (process noise)", Range::Positive());
  tr.Value("init_rate_sigma_rad_s", &T::init_rate_sigma_rad_s, "rad/s",
           "sigma of a new track's rates", Range::Positive());
  tr.Value("gate_chi2", &T::gate_chi2, "",
           "association gate on the innovation's squared "
           "Mahalanobis distance (2 dof)",
           Range::Positive());
  tr.Value("confirm_m", &T::confirm_m, "frames", "M of M-of-N confirmation", Range::AtLeast(1));
  tr.Value("confirm_n", &T::confirm_n, "frames", "N of M-of-N confirmation", Range::Between(1, 32));
  tr.Value("max_coast_s", &T::max_coast_s, "s", "a track not updated for longer is deleted",
           Range::Positive());
  tr.Value("max_tracks", &T::max_tracks, "", "live tracks at most", Range::AtLeast(1));
  Schema<track::ThreatConfig> th("Threat assessment and alerting without range (docs/track.md)");
  using H = track::ThreatConfig;
  th.Value("max_los_rate_rad_s", &H::max_los_rate_rad_s, "rad/s",
           "collision course when |LOS rate| - k sigma is below this", Range::AtLeast(0));
  th.Value("rate_sigma_k", &H::rate_sigma_k, "", "k of the collision-course test",
           Range::AtLeast(0));
  th.Value("min_resolved_size_rad", &H::min_resolved_size_rad, "rad",
           "angular size from which tau = theta / theta_dot is used", Range::Positive());
  th.Value("tau_corrective_s", &H::tau_corrective_s, "s", "corrective alert when tau is below",
           Range::Positive());
  th.Value("tau_warning_s", &H::tau_warning_s, "s", "warning alert when tau is below",
           Range::Positive());
  th.Value("corrective_when_unresolved", &H::corrective_when_unresolved, "",
           "a confirmed collision-course track without tau (unresolved) is corrective");
  th.Value("alert_while_coasting", &H::alert_while_coasting, "", "a coasting track keeps alerting");
  Schema<track::ExtentConfig> ex("The target's apparent size in the CMO output");
  using X = track::ExtentConfig;
  ex.Value("window_radius_px", &X::window_radius_px, "px", "the blob must fit in (2r+1)^2",
           Range::Between(1, 64));
  ex.Value("threshold_fraction", &X::threshold_fraction, "",
           "pixels above this fraction of the peak belong to the blob", Range::Open(0, 1));
  ex.Value("min_diameter_px", &X::min_diameter_px, "px", "below this: unresolved",
           Range::Positive());
  Schema<daa::ManoeuvreConfig> mv("The avoidance manoeuvre (docs/daa.md)");
  using M = daa::ManoeuvreConfig;
  mv.Value("delay_s", &M::delay_s, "s", "alert to the start of the manoeuvre (pilot/autopilot)",
           Range::AtLeast(0));
  mv.Enum("mode", &M::mode,
          {{"turn", daa::ManoeuvreMode::kTurn},
           {"climb", daa::ManoeuvreMode::kClimb},
           {"turn_and_climb", daa::ManoeuvreMode::kTurnAndClimb}},
          "what the escape does");
  mv.Enum("turn_rule", &M::turn_rule,
          {{"away", daa::TurnRule::kAwayFromThreat},
           {"left", daa::TurnRule::kLeft},
           {"right", daa::TurnRule::kRight}},
          "turn direction: away from the threat's side (dead ahead: right)");
  mv.Value("turn_rate_deg_s", &M::turn_rate_deg_s, "deg/s", "escape turn rate", Range::Positive());
  mv.Value("turn_accel_deg_s2", &M::turn_accel_deg_s2, "deg/s^2",
           "turn-rate change limit (roll-in)", Range::Positive());
  mv.Value("max_heading_change_deg", &M::max_heading_change_deg, "deg",
           "roll out when turned this far", Range::Between(0, 180));
  mv.Enum("vertical_rule", &M::vertical_rule,
          {{"away", daa::VerticalRule::kAwayFromThreat},
           {"climb", daa::VerticalRule::kClimb},
           {"descend", daa::VerticalRule::kDescend}},
          "climb when the threat is below, else descend (away), or always one way");
  mv.Value("vertical_rate_mps", &M::vertical_rate_mps, "m/s", "escape climb/descent rate",
           Range::Positive());
  mv.Value("vertical_accel_mps2", &M::vertical_accel_mps2, "m/s^2", "climb-rate change limit",
           Range::Positive());
  mv.Value("max_altitude_change_m", &M::max_altitude_change_m, "m",
           "level off this far from the start altitude", Range::Positive());
  mv.Value("min_hold_s", &M::min_hold_s, "s", "the escape lasts at least this", Range::AtLeast(0));
  mv.Value("release_after_s", &M::release_after_s, "s",
           "then ends when no alert came for this long", Range::AtLeast(0));
  Schema<D> s("Closed-loop detect and avoid: tracker, alerting, avoidance (docs/daa.md)");
  s.Value("enabled", &D::enabled, "",
          "fly the closed loop (outputs gain tracks.csv and the "
          "paired unequipped outcome)");
  s.Enum("sensor", &D::sensor,
         {{"image", DaaSensor::kImage}, {"parametric", DaaSensor::kParametric}},
         "image: rendered frames through the detectors; parametric: a sensor model fitted on "
         "image-in-the-loop runs (no rendering)");
  s.Value("sensor_model_file", &D::sensor_model_file, "",
          "parametric: fitted model JSON (relative to the scenario; empty: the shipped fit)");
  s.Strings("sources", &D::sources,
            "the detectors whose declarations feed the tracker (empty: every one that runs)");
  s.Value("measurement_sigma_px", &D::measurement_sigma_px, "px",
          "bearing sigma of one declaration", Range::Positive());
  s.Value("avoid", &D::avoid, "", "manoeuvre on an alert (false: alert only)");
  s.Enum("trigger", &D::trigger,
         {{"advisory", AlertLevel::kAdvisory},
          {"corrective", AlertLevel::kCorrective},
          {"warning", AlertLevel::kWarning}},
         "the alert level that starts the manoeuvre");
  s.Struct("tracker", &D::tracker, tr);
  s.Struct("threat", &D::threat, th);
  s.Struct("extent", &D::extent, ex);
  s.Struct("manoeuvre", &D::manoeuvre, mv);
  return s;
}

Schema<EncounterModelSettings> EncounterModelSchema() {
  using E = EncounterModelSettings;
  Schema<E> s("An engagement sampled from MIT LL's correlated encounter model (docs/airspace.md)");
  s.Value("enabled", &E::enabled, "",
          "replace the engagement's trajectories by a sampled encounter");
  s.Value("file", &E::file, "",
          "model file (relative to the scenario; empty: the shipped cor_v1.txt)");
  s.Value("seed", &E::seed, "", "seed of the encounter stream (not the run's seed)");
  s.Value("sample", &E::sample, "", "which encounter of the stream", Range::AtLeast(0));
  s.Value("look_ahead_s", &E::look_ahead_s, "s", "run start before the CPA", Range::Between(1, 40));
  s.Value("look_past_s", &E::look_past_s, "s", "run end after the CPA", Range::AtLeast(0));
  s.Value("ownship_aircraft", &E::ownship_aircraft, "",
          "the model's aircraft (1 or 2) that carries the camera", Range::Between(1, 2));
  s.Enum("intruder_side", &E::intruder_side,
         {{"random", VerticalSide::kRandom},
          {"above", VerticalSide::kAbove},
          {"below", VerticalSide::kBelow}},
         "which side of the ownship the intruder passes vertically (random: drawn per encounter)");
  s.Numbers("hmd_bin_factors", &E::hmd_bin_factors, 0, "",
            "importance sampling: proposal factor per hmd bin (empty: none)");
  s.Numbers("vmd_bin_factors", &E::vmd_bin_factors, 0, "",
            "importance sampling: proposal factor per vmd bin (empty: none)");
  return s;
}

Schema<ScenarioConfig> MakeScenarioSchema() {
  using S = ScenarioConfig;
  Schema<OutputSettings> out(
      "What `daasim run` writes besides truth.csv, detections.csv, summary.json");
  out.Value("video", &OutputSettings::video, "", "MP4 of the frames with overlays");
  out.Value("frames_png", &OutputSettings::frames_png, "", "every camera frame as PNG");
  out.Value("maps", &OutputSettings::maps, "", "32-bit float TIFF maps of the filter outputs");
  out.Value("plots", &OutputSettings::plots, "", "PNG plots (python3-matplotlib)");
  Schema<S> s;
  s.Value("name", &S::name, "", "run name: output folder out/<name>");
  s.Value("description", &S::description, "", "free text");
  s.Value("seed", &S::seed, "", "master seed: sim, jitter, scene and noise streams derive from it");
  s.Value("max_frames", &S::max_frames, "frames", "stop after this many frames (0: whole duration)",
          Range::AtLeast(0));
  s.Value("engagement_preset", &S::engagement_preset, "",
          "start from a sim preset (paper1_head_on, paper2_head_on, paper3_right_angle); keys "
          "below override it");
  s.Struct("engagement", &S::sim, EngagementSchema());
  s.Struct("ownship", &S::ownship, AircraftSchema("The camera aircraft"));
  s.Struct("intruder", &S::intruder, AircraftSchema("The intruder"));
  s.List("traffic", &S::traffic, TrafficSchema());
  s.Struct(
      "birds", [](auto& c) -> auto& { return c.sim.birds; }, BirdsSchema());
  s.Struct(
      "camera", [](auto& c) -> auto& { return c.sim.camera; }, CameraSchema());
  s.Struct(
      "jitter", [](auto& c) -> auto& { return c.sim.jitter; }, JitterSchema());
  s.Struct(
      "gyro", [](auto& c) -> auto& { return c.sim.gyro; }, GyroSchema());
  s.Struct("scene", &S::scene, SceneSchema());
  s.Struct("stabilization", &S::stabilization, StabilizationSchema());
  s.Struct("detector", &S::detector, DetectorSchema());
  s.Struct("eval", &S::eval, EvalSchema());
  s.Struct("output", &S::output, out);
  s.Struct("encounter_model", &S::encounter_model, EncounterModelSchema());
  s.Struct("daa", &S::daa, DaaSchema());
  return s;
}

const Schema<ScenarioConfig>& ScenarioSchema() {
  static const Schema<ScenarioConfig> schema = MakeScenarioSchema();
  return schema;
}

// The encounter model's sampler for a model file, read once per process: a study loads
// it for thousands of cases.
const airspace::CorrelatedSampler& SamplerFor(const std::string& path,
                                              const airspace::CorrelatedSamplerOptions& options) {
  static std::mutex mu;
  static std::map<std::string, airspace::BayesNetModel> models;
  static std::map<std::string, std::unique_ptr<airspace::CorrelatedSampler>> samplers;
  std::string key = path + "|";
  for (double f : options.hmd.bin_factors) key += FormatDouble(f) + ",";
  key += "|";
  for (double f : options.vmd.bin_factors) key += FormatDouble(f) + ",";
  std::lock_guard<std::mutex> lock(mu);
  auto it = samplers.find(key);
  if (it != samplers.end()) return *it->second;
  auto m = models.find(path);
  if (m == models.end()) m = models.emplace(path, airspace::ReadEncounterModelFile(path)).first;
  return *samplers.emplace(key, std::make_unique<airspace::CorrelatedSampler>(m->second, options))
              .first->second;
}

}  // namespace

// The truth's above/below-horizon flag must use the same ground as the picture; the
// traffic's dimensions are its airframe's.
void SyncDerived(ScenarioConfig* c) {
  c->sim.horizon.ground_altitude_m = c->scene.terrain.ground_z_m;
  c->sim.horizon.curved_earth = c->scene.terrain.curved_earth;
  c->sim.horizon.earth_radius_m = c->scene.terrain.earth_radius_m;
  c->sim.traffic.clear();
  for (size_t i = 0; i < c->traffic.size(); ++i) {
    sim::TrafficConfig t = c->traffic[i].geometry;
    try {
      t.airframe = sim::PresetAirframe(c->traffic[i].aircraft.airframe);
    } catch (const Error& e) {
      throw Error(e.problem(), e.value(), "traffic[" + std::to_string(i) + "].airframe");
    }
    c->sim.traffic.push_back(t);
  }
}

std::string ScenarioDataPath(const ScenarioConfig& config, const std::string& file,
                             const std::string& shipped) {
  if (file.empty()) return shipped;
  const fs::path p(file);
  return p.is_absolute() ? file : (fs::path(config.source_dir) / p).string();
}

std::string EncounterModelPath(const ScenarioConfig& config) {
  return ScenarioDataPath(config, config.encounter_model.file,
                          airspace::ShippedCorrelatedModelPath());
}

void ApplyEncounterModel(ScenarioConfig* c) {
  const EncounterModelSettings& em = c->encounter_model;
  airspace::CorrelatedSamplerOptions options;
  options.hmd.bin_factors = em.hmd_bin_factors;
  options.vmd.bin_factors = em.vmd_bin_factors;
  const airspace::CorrelatedSampler& sampler = [&]() -> const airspace::CorrelatedSampler& {
    try {
      return SamplerFor(EncounterModelPath(*c), options);
    } catch (const Error& e) {
      // The sampler names its own option; say which scenario key set it.
      if (e.where().rfind("CorrelatedSamplerOptions.", 0) != 0) throw;
      const std::string field = e.where().substr(std::string("CorrelatedSamplerOptions.").size());
      throw Error(e.problem(), e.value(), "encounter_model." + field.substr(0, 3) + "_bin_factors");
    }
  }();
  // Encounter i of the stream is the same whatever else the case varies, so the tiers of
  // a study and its parts see the same encounters.
  Rng rng(Rng::DeriveSeed(em.seed, static_cast<uint64_t>(em.sample)));
  const airspace::CorrelatedEncounter e = sampler.Sample(rng);
  airspace::EngagementOptions o;
  o.look_ahead_s = em.look_ahead_s;
  o.look_past_s = em.look_past_s;
  o.frame_rate_hz = c->sim.frame_rate_hz;
  o.ownship_aircraft = em.ownship_aircraft;
  o.aircraft2_above = em.intruder_side == VerticalSide::kRandom
                          ? rng.Uniform() < 0.5
                          : em.intruder_side == VerticalSide::kAbove;
  o.base = c->sim;
  c->sim = airspace::ToSimConfig(e, o);
  c->encounter_weight = e.weight;
}

namespace {

ScenarioConfig LoadNode(const YAML::Node& root, const std::string& name,
                        const std::string& source_dir) {
  ScenarioConfig c = DefaultScenario();
  c.source_dir = source_dir;
  if (root.IsMap()) {
    // The preset sets the whole engagement first, so the file's keys override it wherever
    // they stand in the file.
    if (const YAML::Node preset = root["engagement_preset"]; preset && preset.IsScalar()) {
      const std::string p = preset.Scalar();
      try {
        if (!p.empty()) {
          const sim::SimConfig base = sim::PresetEngagement(p);
          c.sim = base;
        }
      } catch (const Error& e) {
        throw Error(e.problem(), p, Where(name, preset) + ": engagement_preset");
      }
    }
  }
  if (root.IsMap()) {
    // The camera preset likewise comes before the keys (camera.*, frame_rate_hz, vignetting).
    const YAML::Node cam = root["camera"];
    if (const YAML::Node preset = cam && cam.IsMap() ? cam["preset"] : YAML::Node();
        preset && preset.IsScalar() && !preset.Scalar().empty()) {
      try {
        ApplyCameraPreset(preset.Scalar(), &c);
      } catch (const Error& e) {
        throw Error(e.problem(), preset.Scalar(), Where(name, preset) + ": camera.preset");
      }
    }
  }
  ScenarioSchema().Load(root, c, {name}, "");
  try {
    SyncDerived(&c);
    if (c.encounter_model.enabled) ApplyEncounterModel(&c);
    c.Validate();
  } catch (const Error& e) {
    throw e.WithContext(name);
  }
  return c;
}

}  // namespace

bool RunsHmm(Algorithms a) {
  return a == Algorithms::kBoth || a == Algorithms::kHmm || a == Algorithms::kHmmExternal ||
         a == Algorithms::kAll;
}
bool RunsViterbi(Algorithms a) {
  return a == Algorithms::kBoth || a == Algorithms::kViterbi || a == Algorithms::kViterbiExternal ||
         a == Algorithms::kAll;
}
bool RunsExternal(Algorithms a) {
  return a == Algorithms::kExternal || a == Algorithms::kHmmExternal ||
         a == Algorithms::kViterbiExternal || a == Algorithms::kAll;
}

bool DaaSettings::Listens(const std::string& source) const {
  return sources.empty() || std::find(sources.begin(), sources.end(), source) != sources.end();
}

void DaaSettings::Validate(std::string_view where) const {
  const std::string w(where);
  tracker.Validate(w + ".tracker");
  threat.Validate(w + ".threat");
  extent.Validate(w + ".extent");
  manoeuvre.Validate(w + ".manoeuvre");
  DAASIM_REQUIRE(std::isfinite(measurement_sigma_px) && measurement_sigma_px > 0,
                 w + ".measurement_sigma_px", measurement_sigma_px, "must be > 0");
  DAASIM_REQUIRE(trigger != track::AlertLevel::kNone, w + ".trigger", "none",
                 "expected advisory, corrective or warning");
}

namespace {
// The key a user wrote for a field sim validates under `engagement`: the camera, traffic,
// birds, jitter and gyro keys sit at the top level of a scenario file, their sim fields
// inside the engagement.
std::string UserKey(const std::string& sim_where) {
  const std::string engagement = "engagement.";
  for (const char* top : {"camera", "traffic", "birds", "jitter", "gyro"}) {
    const std::string inner = engagement + top;
    const size_t n = inner.size();
    if (sim_where.starts_with(inner) &&
        (sim_where.size() == n || sim_where[n] == '.' || sim_where[n] == '[')) {
      return sim_where.substr(engagement.size());
    }
  }
  return sim_where;
}
}  // namespace

void ScenarioConfig::Validate() const {
  DAASIM_REQUIRE(!name.empty() && name.find('/') == std::string::npos, "name", name,
                 "must be a non-empty name without '/'");
  // One validation of the engagement, the top-level keys' fields included, each error
  // named by the key a user wrote.
  try {
    sim.Validate("engagement");
  } catch (const Error& e) {
    throw Error(e.problem(), e.value(), UserKey(e.where()));
  }
  render::View v = scene;
  v.intrinsics = {};
  v.Validate("scene");
  stabilization.Validate("stabilization");
  detector.cmo.Validate();
  detector.hmm.Validate("detector.hmm");
  detector.viterbi.Validate();
  if (RunsExternal(detector.algorithms)) {
    DAASIM_REQUIRE(!detector.external.command.empty(), "detector.external.command", "",
                   "detector.algorithms runs the external detector: give its command");
    const std::string& n = detector.external.name;
    DAASIM_REQUIRE(!n.empty() && n != "hmm" && n != "viterbi" && n != "cmo" &&
                       n.find_first_of("/,\"\n") == std::string::npos,
                   "detector.external.name", n,
                   "must be a non-empty name, not hmm, viterbi or cmo, without '/', ',', '\"'");
  }
  eval.Validate();
  sim::PresetAirframe(ownship.airframe);
  sim::PresetAirframe(intruder.airframe);
  const std::string model = IntruderModelPath(*this);
  std::error_code ec;  // e.g. a name too long for the file system: no such file, no throw
  DAASIM_REQUIRE(fs::exists(model, ec), "intruder.model", model, "no such model file");
  for (size_t i = 0; i < traffic.size(); ++i) {
    const std::string w = "traffic[" + std::to_string(i) + "]";
    const std::string path = AircraftModelPath(traffic[i].aircraft, source_dir);
    DAASIM_REQUIRE(fs::exists(path, ec), w + ".model", path, "no such model file");
    DAASIM_REQUIRE(i < sim.traffic.size() && sim.traffic[i].id == traffic[i].geometry.id, w,
                   traffic[i].geometry.id, "sim.traffic out of step (call SyncDerived)");
  }
  if (daa.enabled) {
    daa.Validate("daa");
    for (const std::string& source : daa.sources) {
      const bool runs = (source == "hmm" && RunsHmm(detector.algorithms)) ||
                        (source == "viterbi" && RunsViterbi(detector.algorithms)) ||
                        (source == detector.external.name && RunsExternal(detector.algorithms));
      DAASIM_REQUIRE(runs, "daa.sources", source,
                     "not a detector this scenario runs (detector.algorithms)");
    }
  }
}

int ScenarioConfig::NumFrames() const {
  const int n = sim.NumFrames();
  return max_frames > 0 ? std::min(n, max_frames) : n;
}

ScenarioConfig DefaultScenario() {
  ScenarioConfig c;
  c.name = "default";
  c.description = "The paper's head-on engagement 1 (51 m/s closing) with moderate jitter";
  c.engagement_preset = "paper1_head_on";
  c.sim = sim::PresetEngagement(c.engagement_preset);
  c.sim.jitter.level = sim::JitterLevel::kModerate;
  c.scene.clouds = {render::CloudLayer{}};
  SyncDerived(&c);
  return c;
}

ScenarioConfig LoadScenarioFile(const std::string& path) {
  const YAML::Node root = LoadYamlFile(path, "a scenario YAML file");
  std::string dir = fs::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  return LoadNode(root, path, dir);
}

ScenarioConfig LoadScenarioString(const std::string& text, const std::string& name,
                                  const std::string& source_dir) {
  return LoadNode(LoadYamlString(text, name), name, source_dir);
}

std::string EmitScenario(const ScenarioConfig& config) {
  YAML::Emitter out;
  out.SetIndent(2);
  ScenarioSchema().Emit(out, config);
  return std::string("# daasim scenario: every key with its value; units in brackets.\n") +
         out.c_str() + "\n";
}

std::vector<DocRow> DocumentScenario() {
  std::vector<DocRow> rows;
  const ScenarioConfig defaults = DefaultScenario();
  ScenarioSchema().Document(rows, defaults, "");
  return rows;
}

std::string ScenarioDocMarkdown() {
  std::string md;
  md += "| key | type | unit | default | range | meaning |\n|---|---|---|---|---|---|\n";
  for (const DocRow& r : DocumentScenario()) {
    auto cell = [](std::string s) {
      for (size_t p = 0; (p = s.find('|', p)) != std::string::npos; p += 2) s.replace(p, 1, "\\|");
      return s;
    };
    md += "| `" + r.key + "` | " + cell(r.type) + " | " + r.unit + " | " +
          (r.default_value.empty() ? "" : "`" + cell(r.default_value) + "`") + " | " +
          (r.range.IsAny() ? "" : r.range.ToString()) + " | " + cell(r.doc) + " |\n";
  }
  return md;
}

std::string AssetDir() {
  if (const char* env = std::getenv("DAASIM_ASSETS"); env && *env) return env;
  return DAASIM_DEFAULT_ASSET_DIR;
}

std::string IntruderModelPath(const ScenarioConfig& config) {
  return AircraftModelPath(config.intruder, config.source_dir);
}

std::string AircraftModelPath(const AircraftSetup& aircraft, const std::string& source_dir) {
  std::string model = aircraft.model;
  if (model.empty()) model = aircraft.airframe == "boomerang" ? "uav_boomerang" : aircraft.airframe;
  return ResolveModelPath(model, source_dir);
}

std::string BirdModelPath(bool port) {
  return ResolveModelPath(port ? "bird_port" : "bird_starboard", ".");
}

std::string ResolveModelPath(const std::string& model, const std::string& source_dir) {
  const fs::path p(model);
  const std::string ext = p.extension().string();
  if (ext == ".glb" || ext == ".gltf" || model.find('/') != std::string::npos) {
    return p.is_absolute() ? model : (fs::path(source_dir) / p).string();
  }
  return (fs::path(AssetDir()) / "models" / (model + ".glb")).string();
}

}  // namespace daasim::scenarios

#pragma once
// Camera jitter: a rotation of the camera about its own centre, added on top of the
// airframe attitude, so that the apparent inter-frame background motion has a
// magnitude (px/frame) in a band. Pixels become angles through the camera's focal
// lengths (the per-pixel angle), so background and target move together.

#include <Eigen/Core>
#include <string_view>

#include "daasim/core/rng.h"
#include "daasim/sim/camera.h"

namespace daasim::sim {

// The paper's levels (§4.1.1): low 0-1, moderate 1-3, extreme > 4 (here 4 to
// extreme_max_px); kCustom uses min_px..max_px.
enum class JitterLevel { kNone, kLow, kModerate, kExtreme, kCustom };

// kIndependent: each frame a displacement of uniform magnitude in the band and a
// uniform random direction (the paper's characterisation). kBandLimited: a circular
// airframe vibration at vibration_hz (its per-frame chord has constant length, the
// band's middle) plus a gust term (Ornstein-Uhlenbeck velocity, time constant
// gust_time_constant_s) limited to the band's half-width, so every frame stays in band.
enum class JitterModel { kIndependent, kBandLimited };

struct JitterBand {
  double min_px = 0, max_px = 0;
};

struct JitterConfig {
  JitterLevel level = JitterLevel::kNone;
  JitterModel model = JitterModel::kIndependent;
  double extreme_max_px = 8;
  double min_px = 0, max_px = 0;  // kCustom only
  // The pointing error is kept within leash_px of the unjittered boresight (0: auto,
  // max(10, 3 * band max)): otherwise a random walk would drift off the scene.
  double leash_px = 0;
  double vibration_hz = 4.3;
  double gust_time_constant_s = 0.4;
  double roll_max_deg = 0;  // 0: no roll jitter
  double roll_hz = 1.3;     // band-limited model's roll oscillation

  JitterBand Band() const;
  void Validate(std::string_view where = "JitterConfig") const;
};

// One frame of jitter. offset: where the unjittered boresight appears relative to the
// principal point, px; dx, dy: offset change since the previous frame = the apparent
// background displacement there (0 at frame 0).
struct JitterSample {
  double offset_u_px = 0, offset_v_px = 0;
  double roll_rad = 0;
  double dx_px = 0, dy_px = 0;
  double droll_rad = 0;
  // R_CJ: jittered camera J in the unjittered camera C (R_WJ = R_WC * R_CJ).
  Eigen::Matrix3d R_CJ = Eigen::Matrix3d::Identity();
};

class JitterProcess {
 public:
  JitterProcess(const JitterConfig& config, const CameraIntrinsics& intrinsics,
                double frame_rate_hz, uint64_t seed);
  // The next frame's sample (the first call gives frame 0).
  JitterSample Next();
  void Reset();

 private:
  Eigen::Matrix3d Rotation(double ou, double ov, double roll) const;

  JitterConfig config_;
  CameraIntrinsics k_;
  double frame_dt_s_;
  uint64_t seed_;
  JitterBand band_;  // after the safety margin
  double leash_px_;
  Rng rng_;
  int frame_ = 0;
  double ou_ = 0, ov_ = 0, roll_ = 0;
  double gust_ou_ = 0, gust_ov_ = 0, gust_wu_ = 0, gust_wv_ = 0;
  double vib_phase_ = 0, vib_amp_px_ = 0, roll_phase_ = 0;
};

// The rotation R_CJ whose jittered camera sees the unjittered boresight at
// (cx + offset_u, cy + offset_v) exactly, then rolled by roll_rad about the new axis.
Eigen::Matrix3d JitterRotation(const CameraIntrinsics& k, double offset_u_px, double offset_v_px,
                               double roll_rad);

}  // namespace daasim::sim

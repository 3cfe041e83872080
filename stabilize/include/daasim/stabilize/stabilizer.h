#pragma once
// Jitter compensation before detection (paper §4.2.1): estimate the inter-frame
// background motion of the raw frames and warp each frame so that it lines up with the
// previous stabilised frame. Depends on core and OpenCV only; knows nothing of the
// simulation or of truth. Conventions and measured figures: docs/stabilize.md.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <string_view>

#include "daasim/core/image.h"

namespace daasim::stabilize {

// kNone: pass through. kImage: pyramidal Lucas-Kanade on tracked features + template
// matching (the paper's method). kPhase: windowed phase correlation. kGyro: the measured
// inter-frame rotation (roll included). kHybrid: gyro prediction refined by the image.
enum class Method { kNone, kImage, kPhase, kGyro, kHybrid };
const char* MethodName(Method m);  // "none", "image", "phase", "gyro", "hybrid"
// Throws daasim::Error naming the value and the allowed names; `where` is the config key.
Method ParseMethod(std::string_view name, std::string_view where);

// Camera x right, y down, z forward; the centre of pixel (row r, col c) is (u, v) = (c, r).
struct PinholeIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

// The inter-frame background motion at the image centre: where a background point (at
// infinity) seen at the principal point of the PREVIOUS raw frame appears in the CURRENT
// raw frame, minus the principal point, px. A scene that moves right in the picture has
// dx > 0; one that moves down has dy > 0.
struct MotionEstimate {
  bool valid = false;
  double dx_px = 0, dy_px = 0;
  double droll_rad = 0;   // gyro/hybrid: roll about the optical axis, previous -> current
  double confidence = 0;  // 0..1
  int support = 0;        // features/templates that agreed
  std::string reason;     // when !valid: why (e.g. "too few features: 3 < 12")
};

// The image method. The frame is cut into square tiles; the most textured ones (by the
// smaller eigenvalue of the structure tensor on a 4x-reduced copy, where sensor noise is
// 4x weaker) carry a template and a few Shi-Tomasi features. A coarse template match on
// the reduced frames gives the initial shift, full-resolution template matching (sub-pixel
// peak) and Lucas-Kanade refine it, and a median + MAD consensus combines them.
struct ImageMethodConfig {
  int tile_px = 64;   // tile side, px (multiple of 8, 32..256)
  int max_tiles = 8;  // tiles used per frame (the most textured, not adjacent)
  int min_tiles = 2;  // fewer textured tiles: no estimate ("featureless")
  // Smaller structure-tensor eigenvalue of a tile (mean per pixel of the reduced frame's
  // Sobel/8 gradients, DN^2) above which it counts as textured. Sensor noise of 3.5 DN
  // gives ~0.1; the rendered terrain's field edges give 1..50.
  double min_texture = 0.5;
  int features_per_tile = 8;  // Shi-Tomasi corners tracked by Lucas-Kanade per tile
  int lk_window_px = 15;      // Lucas-Kanade window side (odd)
  int lk_iterations = 10;     // Lucas-Kanade iterations per level
  double min_ncc = 0.6;       // template peaks with a lower normalised correlation are dropped
  double max_shift_px = 16;   // larger estimated shifts: no estimate (also the search range)
  // Consensus: |estimate - median| within max(this, 3 * MAD sigma). 1 px because the
  // terrain's translation parallax spreads the features by up to ~0.5 px/frame at 26 m/s,
  // 450 m AGL (docs/stabilize.md); checked on the jitter-study scene, not the engagements.
  double inlier_px = 1.0;
  // The result is the mean of the votes within this of the median (Lucas-Kanade ones when
  // there are 3 or more): tighter than inlier_px, so parallax tails do not pull it.
  double average_px = 0.5;
  int min_support = 6;               // fewer agreeing features + templates: no estimate
  double min_inlier_fraction = 0.4;  // fewer agreeing: "estimates disagree", no estimate
  void Validate(std::string_view where = "stabilization.image") const;
};

// The phase method: cv::phaseCorrelate with a Hann window on `patches` square patches at
// the most textured places (tile texture as in the image method).
struct PhaseMethodConfig {
  int patch_px = 128;          // patch side, px (power of two, 32..512)
  int patches = 2;             // patches correlated per frame (1..4); with 2+ they must agree
  double min_response = 0.15;  // phaseCorrelate's peak response below this: no estimate
  // Gaussian pre-smoothing of both patches (0: none). phaseCorrelate whitens the spectrum,
  // so without it the sensor noise's high frequencies weigh as much as the texture.
  double presmooth_sigma_px = 1.0;
  // Refine each patch's shift with one Lucas-Kanade window over its central half
  // (phaseCorrelate's own sub-pixel centroid is off by up to 0.5 px under noise).
  bool refine = true;
  double min_texture = 0.5;  // as ImageMethodConfig::min_texture, for the patch's tiles
  double agree_px = 1.0;     // patches' estimates must lie within this of their median
  double max_shift_px = 16;  // larger estimated shifts: no estimate
  void Validate(std::string_view where = "stabilization.phase") const;
};

struct StabilizerConfig {
  Method method = Method::kNone;
  ImageMethodConfig image;
  PhaseMethodConfig phase;
  // The applied correction follows the estimated motion and decays towards zero by this
  // factor each frame (correction_k = decay * (correction_{k-1} composed with the undone
  // motion)): jitter is removed, a slow intended pointing change (a pan of v px/frame)
  // passes through with a steady offset of decay/(1-decay) * v, and the stage never
  // drifts off. 0.9: a time constant of ~10 frames, residual from the decay <= 10% of
  // the motion since the previous frame. 1: no decay (the correction accumulates until
  // max_correction_px resets it).
  double correction_decay = 0.9;
  // An accumulated correction larger than this (translation, or the displacement of the
  // image centre / a corner for gyro/hybrid) is reset to 0: that frame passes on raw and
  // the output jumps once. 64 px keeps the unusable border below ~8% of the width.
  double max_correction_px = 64;
  // hybrid: the image search is centred on the gyro's prediction and limited to +- this.
  double hybrid_search_px = 3;
  void Validate(std::string_view where = "stabilization") const;
};

struct StabilizedFrame {
  MotionEstimate
      estimate;  // this frame's inter-frame motion estimate (raw frames); invalid at frame 0
  Eigen::Matrix3d H_out_from_raw =
      Eigen::Matrix3d::Identity();  // out pixel (u,v,1) ~ H * raw pixel
  int invalid_pixels = 0;
};

class ImageMotion;
class PhaseMotion;

class Stabilizer {
 public:
  Stabilizer(const StabilizerConfig& config, const PinholeIntrinsics& k);
  ~Stabilizer();
  Stabilizer(const Stabilizer&) = delete;
  Stabilizer& operator=(const Stabilizer&) = delete;

  // raw: this frame. gyro_R_prev_cur: the measured rotation from the previous frame's
  // camera to this one (maps vectors in the current camera frame into the previous camera
  // frame, R_W_prev^T * R_W_cur); needed by gyro/hybrid (nullptr there: no estimate this
  // frame, frame passed on with the previous correction decayed). An invalid estimate in
  // any method does the same. out: the stabilised frame, aligned with the previous
  // stabilised frame; valid: 255 where out has source data, 0 where not (out there holds
  // the nearest edge pixel). Method none: out = raw exactly, valid all 255, H identity.
  // Throws daasim::Error when the frame is empty or its size differs from the first frame's.
  StabilizedFrame Process(const Image8& raw, const Eigen::Matrix3d* gyro_R_prev_cur, Image8* out,
                          Image8* valid);
  // Forgets the previous frame, the correction and the frame size.
  void Reset();

  const StabilizerConfig& config() const { return config_; }

 private:
  StabilizerConfig config_;
  PinholeIntrinsics k_;
  std::unique_ptr<ImageMotion> image_;
  std::unique_ptr<PhaseMotion> phase_;
  int width_ = 0, height_ = 0;
  long frame_ = 0;
  double tx_ = 0, ty_ = 0;                           // image/phase: translation correction
  Eigen::Matrix3d Q_ = Eigen::Matrix3d::Identity();  // gyro/hybrid: out camera from raw camera
};

// Valid pixels whose square neighbourhood of this radius is all valid (for keeping CMO's
// footprint off the border of the valid region). Outside the frame counts as valid (the
// detector replicates the frame edge there), so an all-valid mask stays all valid.
void ErodeValid(const Image8& valid, int radius_px, Image8* out);

// K * dR * K^-1: maps a pixel of the current frame to the previous frame's pixel for a
// pure rotation R_prev_cur (vectors in the current camera frame -> previous camera frame).
Eigen::Matrix3d RotationHomography(const PinholeIntrinsics& k, const Eigen::Matrix3d& R_prev_cur);

}  // namespace daasim::stabilize

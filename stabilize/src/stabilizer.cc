// gcc 12 flags AVX-512 intrinsics' internal "undefined" operands inside Eigen as
// maybe-uninitialized once inlined at -O3 (a false positive located in the header).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#pragma GCC diagnostic pop

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "cv_view.h"
#include "daasim/core/error.h"
#include "daasim/stabilize/motion.h"
#include "daasim/stabilize/rotation.h"
#include "daasim/stabilize/stabilizer.h"
#include "daasim/stabilize/warp.h"

namespace daasim::stabilize {
namespace {

constexpr Method kMethods[] = {Method::kNone, Method::kImage, Method::kPhase, Method::kGyro,
                               Method::kHybrid};

std::string Field(std::string_view where, const char* name) {
  return std::string(where) + "." + name;
}

void RequireRange(std::string_view where, const char* name, double v, double lo, double hi) {
  DAASIM_REQUIRE(std::isfinite(v) && v >= lo && v <= hi, Field(where, name), v,
                 "must be in [" + ToText(lo) + ", " + ToText(hi) + "]");
}

std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

const char* MethodName(Method m) {
  switch (m) {
    case Method::kNone:
      return "none";
    case Method::kImage:
      return "image";
    case Method::kPhase:
      return "phase";
    case Method::kGyro:
      return "gyro";
    case Method::kHybrid:
      return "hybrid";
  }
  return "?";
}

Method ParseMethod(std::string_view name, std::string_view where) {
  std::string names;
  for (Method m : kMethods) {
    if (name == MethodName(m)) return m;
    names += names.empty() ? "" : ", ";
    names += MethodName(m);
  }
  throw Error("unknown stabilization method: expected one of " + names, std::string(name),
              std::string(where));
}

void ImageMethodConfig::Validate(std::string_view where) const {
  DAASIM_REQUIRE(tile_px >= 32 && tile_px <= 256 && tile_px % 8 == 0, Field(where, "tile_px"),
                 tile_px, "must be a multiple of 8 in [32, 256]");
  RequireRange(where, "max_tiles", max_tiles, 1, 64);
  RequireRange(where, "min_tiles", min_tiles, 1, max_tiles);
  RequireRange(where, "min_texture", min_texture, 0, 1e6);
  RequireRange(where, "features_per_tile", features_per_tile, 0, 64);
  DAASIM_REQUIRE(lk_window_px >= 5 && lk_window_px <= 41 && lk_window_px % 2 == 1,
                 Field(where, "lk_window_px"), lk_window_px, "must be odd and in [5, 41]");
  RequireRange(where, "lk_iterations", lk_iterations, 1, 100);
  RequireRange(where, "min_ncc", min_ncc, 0, 1);
  RequireRange(where, "max_shift_px", max_shift_px, 1, 64);
  RequireRange(where, "inlier_px", inlier_px, 0.01, 10);
  RequireRange(where, "average_px", average_px, 0.01, inlier_px);
  RequireRange(where, "min_support", min_support, 2, 10000);
  RequireRange(where, "min_inlier_fraction", min_inlier_fraction, 0, 1);
}

void PhaseMethodConfig::Validate(std::string_view where) const {
  DAASIM_REQUIRE(patch_px >= 32 && patch_px <= 512 && (patch_px & (patch_px - 1)) == 0,
                 Field(where, "patch_px"), patch_px, "must be a power of two in [32, 512]");
  RequireRange(where, "patches", patches, 1, 4);
  RequireRange(where, "min_response", min_response, 0, 1);
  RequireRange(where, "presmooth_sigma_px", presmooth_sigma_px, 0, 8);
  RequireRange(where, "min_texture", min_texture, 0, 1e6);
  RequireRange(where, "agree_px", agree_px, 0.01, 10);
  RequireRange(where, "max_shift_px", max_shift_px, 1, 64);
}

void StabilizerConfig::Validate(std::string_view where) const {
  image.Validate(Field(where, "image"));
  phase.Validate(Field(where, "phase"));
  DAASIM_REQUIRE(std::isfinite(correction_decay) && correction_decay >= 0 && correction_decay <= 1,
                 Field(where, "correction_decay"), correction_decay, "must be in [0, 1]");
  RequireRange(where, "max_correction_px", max_correction_px, 1, 10000);
  RequireRange(where, "hybrid_search_px", hybrid_search_px, 0.5, 32);
}

Stabilizer::Stabilizer(const StabilizerConfig& config, const PinholeIntrinsics& k)
    : config_(config), k_(k) {
  config_.Validate();
  if (config_.method == Method::kGyro || config_.method == Method::kHybrid) {
    DAASIM_REQUIRE(std::isfinite(k.fx) && std::isfinite(k.fy) && k.fx > 0 && k.fy > 0,
                   "stabilization.intrinsics", ToText(k.fx) + ", " + ToText(k.fy),
                   "focal lengths must be finite and > 0 for the gyro methods");
  }
  if (config_.method == Method::kImage || config_.method == Method::kHybrid)
    image_ = std::make_unique<ImageMotion>(config_.image);
  if (config_.method == Method::kPhase) phase_ = std::make_unique<PhaseMotion>(config_.phase);
}

Stabilizer::~Stabilizer() = default;

void Stabilizer::Reset() {
  width_ = height_ = 0;
  frame_ = 0;
  tx_ = ty_ = 0;
  Q_.setIdentity();
  if (image_) image_->Reset();
  if (phase_) phase_->Reset();
}

StabilizedFrame Stabilizer::Process(const Image8& raw, const Eigen::Matrix3d* gyro_R_prev_cur,
                                    Image8* out, Image8* valid) {
  DAASIM_REQUIRE(!raw.empty(), "stabilization", SizeText(raw.width(), raw.height()),
                 "frame must not be empty");
  DAASIM_CHECK(out != nullptr && valid != nullptr && out != &raw && valid != &raw && out != valid);
  if (width_ == 0) {
    width_ = raw.width();
    height_ = raw.height();
  }
  DAASIM_REQUIRE(raw.SameSize(width_, height_), "stabilization",
                 SizeText(raw.width(), raw.height()),
                 "frame size must stay " + SizeText(width_, height_) + " (the first frame's)");
  const bool first = frame_++ == 0;
  StabilizedFrame f;
  const double decay = config_.correction_decay;
  switch (config_.method) {
    case Method::kNone:
      *out = raw;
      if (!valid->SameSize(raw)) valid->Resize(raw.width(), raw.height());
      std::fill(valid->data(), valid->data() + valid->size(), uint8_t{255});
      f.estimate.reason = "method none";
      return f;
    case Method::kImage:
    case Method::kPhase: {
      f.estimate = image_ ? image_->Estimate(raw) : phase_->Estimate(raw);
      if (f.estimate.valid) {
        tx_ -= f.estimate.dx_px;
        ty_ -= f.estimate.dy_px;
      }
      tx_ *= decay;
      ty_ *= decay;
      if (std::hypot(tx_, ty_) > config_.max_correction_px) tx_ = ty_ = 0;
      f.H_out_from_raw(0, 2) = tx_;
      f.H_out_from_raw(1, 2) = ty_;
      f.invalid_pixels = WarpTranslate(raw, tx_, ty_, out, valid);
      return f;
    }
    case Method::kGyro:
    case Method::kHybrid: {
      MotionEstimate img;
      if (image_) {
        // The image stage always sees the frame, so its previous frame stays current.
        ShiftPrior prior;
        if (gyro_R_prev_cur != nullptr && !first) {
          prior.H_cur_from_prev = RotationHomography(k_, gyro_R_prev_cur->transpose());
          prior.cx = k_.cx;
          prior.cy = k_.cy;
          prior.radius_px = config_.hybrid_search_px;
        }
        img = image_->Estimate(raw, gyro_R_prev_cur != nullptr && !first ? &prior : nullptr);
      }
      MotionEstimate& e = f.estimate;
      if (first) {
        e.reason = "first frame";
      } else if (gyro_R_prev_cur == nullptr) {
        e.reason = "no gyro measurement";
      } else {
        Eigen::Matrix3d R = *gyro_R_prev_cur;
        e.valid = true;
        e.confidence = 1;
        e.support = 1;
        if (image_ && img.valid) {
          // Translation from the image, roll from the gyro.
          R = WithCentreShift(k_, R, Eigen::Vector2d(img.dx_px, img.dy_px));
          e.support = img.support;
          e.confidence = img.confidence;
        } else if (image_) {
          e.confidence = 0.5;  // gyro only this frame
          e.reason = "image: " + img.reason + " (gyro only)";
        }
        const Eigen::Vector2d d = CentreShift(k_, R);
        e.dx_px = d.x();
        e.dy_px = d.y();
        e.droll_rad = RollOf(R);
        Q_ = Q_ * R;
      }
      Q_ = ScaleRotation(Q_, decay);
      const Eigen::Matrix3d K = IntrinsicMatrix(k_);
      Eigen::Matrix3d H = K * Q_ * K.inverse();
      if (MaxDisplacement(H, width_, height_) > config_.max_correction_px) {
        Q_.setIdentity();
        H.setIdentity();
      }
      f.H_out_from_raw = H;
      f.invalid_pixels = WarpHomography(raw, H.inverse(), out, valid);
      return f;
    }
  }
  return f;
}

void ErodeValid(const Image8& valid, int radius_px, Image8* out) {
  DAASIM_REQUIRE(radius_px >= 0, "ErodeValid.radius_px", radius_px, "must be >= 0");
  DAASIM_CHECK(out != nullptr);
  if (!out->SameSize(valid)) out->Resize(valid.width(), valid.height());
  if (valid.empty()) return;
  if (radius_px == 0) {
    *out = valid;
    return;
  }
  const cv::Mat kernel =
      cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * radius_px + 1, 2 * radius_px + 1));
  cv::Mat dst = internal::View(*out);
  // The default border value of erode is the type's maximum: outside counts as valid.
  cv::erode(internal::View(valid), dst, kernel);
}

}  // namespace daasim::stabilize

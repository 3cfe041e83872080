#include "daasim/sim/jitter.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "daasim/core/units.h"
#include "validate.h"

namespace daasim::sim {
namespace {
// Scales (x, y) down to length `limit` when longer.
void Limit(double limit, double* x, double* y) {
  const double n = std::hypot(*x, *y);
  if (n > limit) {
    *x *= limit / n;
    *y *= limit / n;
  }
}
}  // namespace

JitterBand JitterConfig::Band() const {
  switch (level) {
    case JitterLevel::kNone:
      return {0, 0};
    case JitterLevel::kLow:
      return {0, 1};
    case JitterLevel::kModerate:
      return {1, 3};
    case JitterLevel::kExtreme:
      return {4, extreme_max_px};
    case JitterLevel::kCustom:
      return {min_px, max_px};
  }
  return {0, 0};
}

void JitterConfig::Validate(std::string_view where) const {
  using internal::Field;
  internal::RequireFinite(where, "extreme_max_px", extreme_max_px);
  DAASIM_REQUIRE(extreme_max_px > 4, Field(where, "extreme_max_px"), extreme_max_px,
                 "must be > 4 (extreme jitter is more than 4 px/frame)");
  internal::RequireNonNegative(where, "min_px", min_px);
  internal::RequireNonNegative(where, "max_px", max_px);
  if (level == JitterLevel::kCustom)
    DAASIM_REQUIRE(max_px >= min_px, Field(where, "max_px"), max_px, "must be >= min_px");
  internal::RequireNonNegative(where, "leash_px", leash_px);
  const JitterBand b = Band();
  if (leash_px > 0)
    DAASIM_REQUIRE(leash_px >= b.max_px, Field(where, "leash_px"), leash_px,
                   "must be 0 (auto) or at least the band's maximum");
  internal::RequirePositive(where, "vibration_hz", vibration_hz);
  internal::RequirePositive(where, "gust_time_constant_s", gust_time_constant_s);
  internal::RequireRange(where, "roll_max_deg", roll_max_deg, 0, 10, "must be within [0, 10]");
  internal::RequirePositive(where, "roll_hz", roll_hz);
}

Eigen::Matrix3d JitterRotation(const CameraIntrinsics& k, double offset_u_px, double offset_v_px,
                               double roll_rad) {
  const Eigen::Vector3d n = Eigen::Vector3d(offset_u_px / k.fx, offset_v_px / k.fy, 1).normalized();
  // Smallest rotation taking n onto the optical axis (n.z > 0, so never antiparallel).
  const Eigen::Vector3d axis = n.cross(Eigen::Vector3d::UnitZ());
  const double s = axis.norm();
  const Eigen::Matrix3d to_axis =
      s > 0 ? Eigen::AngleAxisd(std::atan2(s, n.z()), axis / s).toRotationMatrix()
            : Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * to_axis;
}

JitterProcess::JitterProcess(const JitterConfig& config, const CameraIntrinsics& intrinsics,
                             double frame_rate_hz, uint64_t seed)
    : config_(config), k_(intrinsics), frame_dt_s_(1 / frame_rate_hz), seed_(seed), rng_(seed) {
  const JitterBand b = config_.Band();
  // A small inward margin: the measured displacement away from the boresight is a
  // little larger (perspective), and this keeps it inside the band.
  const double margin = 0.03 * (b.max_px - b.min_px);
  band_ = {b.min_px + margin, b.max_px - margin};
  leash_px_ = config_.leash_px > 0 ? config_.leash_px : std::max(10.0, 3 * b.max_px);
  Reset();
}

void JitterProcess::Reset() {
  rng_ = Rng(seed_);
  frame_ = 0;
  ou_ = ov_ = roll_ = 0;
  gust_ou_ = gust_ov_ = gust_wu_ = gust_wv_ = 0;
  vib_phase_ = rng_.Uniform(0, 2 * kPi);
  roll_phase_ = rng_.Uniform(0, 2 * kPi);
  const double chord = 2 * std::sin(kPi * config_.vibration_hz * frame_dt_s_);
  const double mid = 0.5 * (band_.min_px + band_.max_px);
  // Vibration sense (clockwise or not) is random too.
  vib_amp_px_ = (rng_.Uniform() < 0.5 ? 1 : -1) * mid / chord;
}

Eigen::Matrix3d JitterProcess::Rotation(double ou, double ov, double roll) const {
  return JitterRotation(k_, ou, ov, roll);
}

JitterSample JitterProcess::Next() {
  JitterSample s;
  if (config_.level == JitterLevel::kNone) {
    ++frame_;
    return s;
  }
  const double prev_u = ou_, prev_v = ov_, prev_roll = roll_;
  const double roll_max = DegToRad(config_.roll_max_deg);
  const double t = frame_ * frame_dt_s_;
  if (config_.model == JitterModel::kIndependent) {
    if (frame_ > 0) {
      const double m = rng_.Uniform(band_.min_px, band_.max_px);
      double du = 0, dv = 0;
      bool placed = false;
      for (int attempt = 0; attempt < 8 && !placed; ++attempt) {
        const double dir = rng_.Uniform(0, 2 * kPi);
        du = m * std::cos(dir);
        dv = m * std::sin(dir);
        placed = std::hypot(ou_ + du, ov_ + dv) <= leash_px_;
      }
      if (!placed) {  // head back towards the boresight; |offset - m| <= leash holds
        const double r = std::hypot(ou_, ov_);
        du = -m * ou_ / r;
        dv = -m * ov_ / r;
      }
      ou_ += du;
      ov_ += dv;
    }
    if (roll_max > 0) roll_ = rng_.Uniform(-roll_max, roll_max);
  } else {
    const double w = 2 * kPi * config_.vibration_hz;
    const double vib_u = vib_amp_px_ * std::cos(vib_phase_ + w * t);
    const double vib_v = std::abs(vib_amp_px_) * std::sin(vib_phase_ + w * t);
    if (frame_ > 0) {
      const double half = 0.5 * (band_.max_px - band_.min_px);
      const double a = std::exp(-frame_dt_s_ / config_.gust_time_constant_s);
      const double q = half * std::sqrt(1 - a * a);
      gust_wu_ = a * gust_wu_ + q * rng_.Normal();
      gust_wv_ = a * gust_wv_ + q * rng_.Normal();
      // Gust step = gust velocity (limited to the band's half-width) minus a pull
      // towards the boresight that wins beyond the leash; the step is limited to the
      // half-width again, so vibration chord (the band's middle) + gust stays in band.
      const double pull = half > 0 ? 2 * half / leash_px_ : 0;
      double wu = gust_wu_, wv = gust_wv_;
      Limit(half, &wu, &wv);
      double gu = wu - pull * gust_ou_, gv = wv - pull * gust_ov_;
      Limit(half, &gu, &gv);
      gust_ou_ += gu;
      gust_ov_ += gv;
    }
    ou_ = vib_u + gust_ou_;
    ov_ = vib_v + gust_ov_;
    if (roll_max > 0) roll_ = roll_max * std::sin(roll_phase_ + 2 * kPi * config_.roll_hz * t);
  }
  s.offset_u_px = ou_;
  s.offset_v_px = ov_;
  s.roll_rad = roll_;
  if (frame_ > 0) {
    s.dx_px = ou_ - prev_u;
    s.dy_px = ov_ - prev_v;
    s.droll_rad = roll_ - prev_roll;
  }
  s.R_CJ = Rotation(ou_, ov_, roll_);
  ++frame_;
  return s;
}

}  // namespace daasim::sim

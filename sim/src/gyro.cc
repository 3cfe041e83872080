#include "daasim/sim/gyro.h"

#include <algorithm>
#include <cmath>

#include "daasim/core/error.h"
#include "daasim/core/units.h"
#include "validate.h"

namespace daasim::sim {

GyroConfig GyroConfig::Perfect() {
  GyroConfig c;
  c.noise_density_dps_per_sqrt_hz = 0;
  c.bias_sigma_dps = 0;
  c.bias_random_walk_dps_per_sqrt_s = 0;
  c.scale_factor_sigma = 0;
  c.time_offset_s = 0;
  c.quantum_dps = 0;
  return c;
}

void GyroConfig::Validate(double frame_rate_hz, std::string_view where) const {
  using internal::Field;
  internal::RequirePositive(where, "sample_rate_hz", sample_rate_hz);
  DAASIM_REQUIRE(sample_rate_hz <= 100000, Field(where, "sample_rate_hz"), sample_rate_hz,
                 "must be <= 100000 Hz");
  DAASIM_REQUIRE(sample_rate_hz >= frame_rate_hz, Field(where, "sample_rate_hz"), sample_rate_hz,
                 "must be at least the frame rate (" + ToText(frame_rate_hz) + " Hz)");
  internal::RequireNonNegative(where, "noise_density_dps_per_sqrt_hz",
                               noise_density_dps_per_sqrt_hz);
  internal::RequireNonNegative(where, "bias_sigma_dps", bias_sigma_dps);
  internal::RequireNonNegative(where, "bias_random_walk_dps_per_sqrt_s",
                               bias_random_walk_dps_per_sqrt_s);
  internal::RequireRange(where, "scale_factor_sigma", scale_factor_sigma, 0, 0.5,
                         "must be in [0, 0.5]");
  internal::RequireNonNegative(where, "time_offset_s", time_offset_s);
  DAASIM_REQUIRE(time_offset_s < 1 / frame_rate_hz, Field(where, "time_offset_s"), time_offset_s,
                 "must be shorter than one frame interval (" + ToText(1 / frame_rate_hz) + " s)");
  internal::RequireNonNegative(where, "quantum_dps", quantum_dps);
}

Gyro::Gyro(const GyroConfig& config, double frame_rate_hz, uint64_t seed)
    : config_(config), frame_dt_s_(1 / frame_rate_hz), seed_(seed), rng_(seed) {
  config_.Validate(frame_rate_hz);
  Reset();
}

void Gyro::Reset() {
  rng_ = Rng(seed_);
  for (int a = 0; a < 3; ++a) {
    scale_[a] = rng_.Normal(0, config_.scale_factor_sigma);
    bias_rad_s_[a] = DegToRad(rng_.Normal(0, config_.bias_sigma_dps));
  }
  last_frame_ = -1;
  R_WC_prev_.setIdentity();
  rate_cur_.setZero();
  rate_prev_.setZero();
  next_sample_ = 1;
  last_sample_.setZero();
}

Eigen::Vector3d Gyro::Sample(double t_s, double interval_start_s) {
  const double tau = t_s - config_.time_offset_s;
  // A rate at the boundary itself belongs to the interval it ends.
  const Eigen::Vector3d& w_true = tau > interval_start_s + 1e-12 ? rate_cur_ : rate_prev_;
  const double h = 1 / config_.sample_rate_hz;
  const double noise = DegToRad(config_.noise_density_dps_per_sqrt_hz) * std::sqrt(1 / h);
  const double walk = DegToRad(config_.bias_random_walk_dps_per_sqrt_s) * std::sqrt(h);
  const double q = DegToRad(config_.quantum_dps);
  Eigen::Vector3d w;
  for (int a = 0; a < 3; ++a) {
    double v = (1 + scale_[a]) * w_true[a] + bias_rad_s_[a];
    if (noise > 0) v += rng_.Normal(0, noise);
    if (q > 0) v = q * std::round(v / q);
    w[a] = v;
    if (walk > 0) bias_rad_s_[a] += rng_.Normal(0, walk);
  }
  return w;
}

std::optional<Eigen::Matrix3d> Gyro::Measure(int k, const Eigen::Matrix3d& R_WC) {
  const double h = 1 / config_.sample_rate_hz;
  if (k == 0 || k != last_frame_ + 1) {
    last_frame_ = k;
    R_WC_prev_ = R_WC;
    rate_cur_.setZero();
    next_sample_ = static_cast<long>(std::floor(k * frame_dt_s_ / h + 1e-9)) + 1;
    return std::nullopt;
  }
  last_frame_ = k;
  rate_prev_ = rate_cur_;
  rate_cur_ = RotationLog(R_WC_prev_.transpose() * R_WC) / frame_dt_s_;
  R_WC_prev_ = R_WC;
  const double t0 = (k - 1) * frame_dt_s_, t1 = k * frame_dt_s_;
  // Sample n holds its value over (t_n − h, t_n]; the stretch after the last sample
  // stamped by t1 is held at that sample (what a real integrator has at frame time).
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  double covered = t0;
  for (;; ++next_sample_) {
    const double t_n = next_sample_ * h;
    if (t_n > t1 + 1e-12) break;
    last_sample_ = Sample(t_n, t0);
    const double end = std::min(t_n, t1);
    if (end > covered) {
      R = R * RotationExp(last_sample_ * (end - covered));
      covered = end;
    }
  }
  if (t1 > covered) R = R * RotationExp(last_sample_ * (t1 - covered));
  return R;
}

}  // namespace daasim::sim

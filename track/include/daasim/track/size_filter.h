#pragma once
// The angular-size filter of one track. For a target of fixed span L closing at constant
// speed, θ = L / range and range = v·(t_c − t), so with y = log θ and s = dy/dt = θ̇/θ:
//   s = 1/τ,  τ = t_c − t = range / closing speed,  ds/dt = s².
// The filter's state is [y, s]; its prediction is that model's exact solution over dt
//   y' = y − log(1 − s·dt),  s' = s / (1 − s·dt),
// so a constant-speed closure is followed without lag (a constant-rate model of θ or log θ
// would lag as τ shrinks). Deviations from it (speed changes, aspect changes) enter as
// white noise on ds/dt. Filtering log θ makes the measurement noise relative, as the
// extent measurement's is, and keeps θ > 0.

#include <Eigen/Core>
#include <optional>
#include <string_view>

namespace daasim::track {

struct SizeFilterConfig {
  // PSD of ds/dt's white-noise part, 1/s³: how fast 1/τ may wander from the constant-speed
  // law. 1e-6 lets s drift ≈ 3e-3 /s (10 % at τ = 30 s) in 10 s.
  double inv_tau_psd = 1e-6;
  // Measurement σ of θ: relative part and absolute part (rad; ≈ 0.3 px of the paper's
  // 0.94 mrad pixels), combined as σ_y = hypot(rel_sigma, abs_sigma_rad / θ).
  double rel_sigma = 0.05;
  double abs_sigma_rad = 3e-4;
  // Prior σ of s = 1/τ at the first size measurement, 1/s (0.1: τ of 10 s is 1σ).
  double init_inv_tau_sigma = 0.1;

  void Validate(std::string_view where = "SizeFilterConfig") const;
};

struct SizeFilter {
  bool initialised = false;
  double log_theta = 0;      // y = log θ, θ in rad
  double inv_tau_per_s = 0;  // s = θ̇ / θ
  Eigen::Matrix2d P = Eigen::Matrix2d::Zero();
  int updates = 0;             // size measurements taken
  double t_last_update_s = 0;  // valid when updates > 0

  double theta_rad() const;         // θ
  double theta_rate_rad_s() const;  // θ̇ = θ·s
  // τ = 1/s when the target is growing (s > 0); nullopt otherwise or uninitialised.
  std::optional<double> tau_s() const;

  void Init(double t_s, double theta_rad, const SizeFilterConfig& c);
  void Predict(double dt_s, const SizeFilterConfig& c);
  void Update(double t_s, double theta_rad, const SizeFilterConfig& c);
};

}  // namespace daasim::track

#include "daasim/track/size_filter.h"

#include <algorithm>
#include <cmath>

#include "validate.h"

namespace daasim::track {

void SizeFilterConfig::Validate(std::string_view where) const {
  using internal::RequirePositive;
  using internal::RequireRange;
  RequireRange(where, "inv_tau_psd", inv_tau_psd, 0.0, 1.0);
  RequireRange(where, "rel_sigma", rel_sigma, 0.0, 1.0);
  RequireRange(where, "abs_sigma_rad", abs_sigma_rad, 0.0, 0.1);
  DAASIM_REQUIRE(rel_sigma > 0 || abs_sigma_rad > 0, internal::Field(where, "rel_sigma"), rel_sigma,
                 "rel_sigma and abs_sigma_rad must not both be 0");
  RequirePositive(where, "init_inv_tau_sigma", init_inv_tau_sigma, 10.0);
}

namespace {

double LogSigma(double theta, const SizeFilterConfig& c) {
  return std::hypot(c.rel_sigma, c.abs_sigma_rad / theta);
}

// s·dt is kept below this in the prediction: past s·dt = 1 the model's collision has
// happened, and near it the exact solution blows up.
constexpr double kMaxStep = 0.5;

}  // namespace

double SizeFilter::theta_rad() const { return std::exp(log_theta); }
double SizeFilter::theta_rate_rad_s() const { return theta_rad() * inv_tau_per_s; }

std::optional<double> SizeFilter::tau_s() const {
  if (!initialised || !(inv_tau_per_s > 0)) return std::nullopt;
  return 1.0 / inv_tau_per_s;
}

void SizeFilter::Init(double t_s, double theta, const SizeFilterConfig& c) {
  initialised = true;
  log_theta = std::log(theta);
  inv_tau_per_s = 0;
  const double sy = LogSigma(theta, c);
  P << sy * sy, 0, 0, c.init_inv_tau_sigma * c.init_inv_tau_sigma;
  updates = 1;
  t_last_update_s = t_s;
}

void SizeFilter::Predict(double dt, const SizeFilterConfig& c) {
  if (!initialised || dt <= 0) return;
  const double s = std::min(inv_tau_per_s, kMaxStep / dt);
  const double g = 1.0 - s * dt;  // τ'/τ
  log_theta -= std::log(g);
  inv_tau_per_s = s / g;
  Eigen::Matrix2d F;
  F << 1, dt / g, 0, 1 / (g * g);
  const double q = c.inv_tau_psd;
  Eigen::Matrix2d Q;
  Q << q * dt * dt * dt / 3, q * dt * dt / 2, q * dt * dt / 2, q * dt;
  P = F * P * F.transpose() + Q;
}

void SizeFilter::Update(double t_s, double theta, const SizeFilterConfig& c) {
  const double sy = LogSigma(theta, c);
  const double nu = std::log(theta) - log_theta;
  const double S = P(0, 0) + sy * sy;
  const Eigen::Vector2d K = P.col(0) / S;
  log_theta += K(0) * nu;
  inv_tau_per_s += K(1) * nu;
  // Joseph form with H = [1 0].
  Eigen::Matrix2d IKH = Eigen::Matrix2d::Identity();
  IKH.col(0) -= K;
  P = IKH * P * IKH.transpose() + K * K.transpose() * (sy * sy);
  ++updates;
  t_last_update_s = t_s;
}

}  // namespace daasim::track

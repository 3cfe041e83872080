#pragma once
// Synthetic bearings for the tracker tests: a line of sight perturbed by isotropic noise
// of σ per tangent axis, and the steady state of the per-axis Kalman filter the tracker
// runs (for tolerances derived from the model rather than guessed).

#include <Eigen/Core>
#include <cmath>

#include "daasim/core/rng.h"
#include "daasim/track/geometry.h"

namespace daasim::track::testing {

// los(az, el) + σ·(n1·e_az + n2·e_el), normalised; e_az, e_el: the unit tangents.
inline Eigen::Vector3d NoisyLos(double az, double el, double sigma, Rng& rng) {
  const Eigen::Vector3d los = AzElToLos_W({az, el});
  const Eigen::Vector3d e_az(std::cos(az), -std::sin(az), 0);
  const Eigen::Vector3d e_el(-std::sin(el) * std::sin(az), -std::sin(el) * std::cos(az),
                             std::cos(el));
  const double n1 = rng.Normal(), n2 = rng.Normal();
  return (los + sigma * (n1 * e_az + n2 * e_el)).normalized();
}

// Steady-state updated covariance of one axis of a constant-rate filter (white
// acceleration of PSD q, frame interval T, measurement σ): iterate the Riccati recursion.
inline Eigen::Matrix2d SteadyStateP(double q, double T, double sigma) {
  Eigen::Matrix2d F, Q, P;
  F << 1, T, 0, 1;
  Q << q * T * T * T / 3, q * T * T / 2, q * T * T / 2, q * T;
  P << sigma * sigma, 0, 0, 1;
  for (int k = 0; k < 20000; ++k) {
    const Eigen::Matrix2d M = F * P * F.transpose() + Q;
    const Eigen::Vector2d K = M.col(0) / (M(0, 0) + sigma * sigma);
    Eigen::Matrix2d IKH = Eigen::Matrix2d::Identity();
    IKH.col(0) -= K;
    P = IKH * M;
  }
  return P;
}

// The actual error covariance of that steady-state filter when the target has no
// acceleration (a constant-rate target): the Lyapunov recursion with the steady gain.
// Smaller than SteadyStateP, which includes the modelled process noise.
inline Eigen::Matrix2d ConstantRateErrorP(double q, double T, double sigma) {
  const Eigen::Matrix2d Pss = SteadyStateP(q, T, sigma);
  Eigen::Matrix2d F, Q;
  F << 1, T, 0, 1;
  Q << q * T * T * T / 3, q * T * T / 2, q * T * T / 2, q * T;
  const Eigen::Matrix2d M = F * Pss * F.transpose() + Q;
  const Eigen::Vector2d K = M.col(0) / (M(0, 0) + sigma * sigma);
  Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
  A.col(0) -= K;
  A = A * F;
  Eigen::Matrix2d E = Eigen::Matrix2d::Zero();
  for (int k = 0; k < 20000; ++k) E = A * E * A.transpose() + K * K.transpose() * sigma * sigma;
  return E;
}

}  // namespace daasim::track::testing

#include "daasim/track/tracker.h"

#include <Eigen/LU>
#include <algorithm>
#include <bit>
#include <cmath>

#include "daasim/core/error.h"
#include "daasim/track/geometry.h"
#include "validate.h"

namespace daasim::track {

namespace {

// cos(el) is floored here (el within ≈ ±87°): azimuth is singular at the zenith, and the
// tracker's az/el state is meant for lines of sight well below it.
constexpr double kMinCosEl = 0.05;

double CosEl(double el) { return std::max(std::cos(el), kMinCosEl); }

uint32_t WindowMask(int n) { return n >= 32 ? ~0u : (1u << n) - 1u; }

}  // namespace

void TrackerConfig::Validate(std::string_view where) const {
  using internal::Field;
  using internal::RequirePositive;
  using internal::RequireRange;
  RequireRange(where, "accel_psd_rad2_s3", accel_psd_rad2_s3, 0.0, 10.0);
  RequirePositive(where, "sigma_rad", sigma_rad, 0.1);
  RequirePositive(where, "init_rate_sigma_rad_s", init_rate_sigma_rad_s, 10.0);
  RequirePositive(where, "gate_chi2", gate_chi2, 1000.0);
  RequireRange(where, "confirm_n", confirm_n, 1, 32);
  RequireRange(where, "confirm_m", confirm_m, 1, confirm_n);
  RequirePositive(where, "max_coast_s", max_coast_s, 3600.0);
  RequireRange(where, "max_tracks", max_tracks, 1, 100000);
  size.Validate(Field(where, "size"));
}

std::string_view ToString(TrackStatus s) {
  switch (s) {
    case TrackStatus::kTentative:
      return "tentative";
    case TrackStatus::kConfirmed:
      return "confirmed";
    case TrackStatus::kCoasting:
      return "coasting";
  }
  return "?";
}

Eigen::Vector3d Track::los_W() const { return AzElToLos_W({az_rad, el_rad}); }

namespace {

// The world-frame rate vector r = [az_rate·cos el, el_rate] and its covariance from P
// (Jacobian over [el, az_rate, el_rate]).
void RateAndCov(const Track& t, Eigen::Vector2d* r, Eigen::Matrix2d* C) {
  const double c = CosEl(t.el_rad), s = std::sin(t.el_rad);
  *r = {t.az_rate_rad_s * c, t.el_rate_rad_s};
  Eigen::Matrix<double, 2, 4> J = Eigen::Matrix<double, 2, 4>::Zero();
  J(0, 1) = -t.az_rate_rad_s * s;
  J(0, 2) = c;
  J(1, 3) = 1;
  *C = J * t.P * J.transpose();
}

}  // namespace

double Track::los_rate_rad_s() const {
  return std::hypot(az_rate_rad_s * CosEl(el_rad), el_rate_rad_s);
}

double Track::los_rate_sigma_rad_s() const {
  Eigen::Vector2d r;
  Eigen::Matrix2d C;
  RateAndCov(*this, &r, &C);
  const double n = r.norm();
  // Below about a tenth of the rate's own σ its direction means nothing: take the
  // larger principal σ.
  const double half_diff = 0.5 * (C(0, 0) - C(1, 1));
  const double lambda_max = 0.5 * C.trace() + std::hypot(half_diff, C(0, 1));
  const double sigma_max = std::sqrt(std::max(0.0, lambda_max));
  if (n <= 0.1 * sigma_max) return sigma_max;
  const Eigen::Vector2d u = r / n;
  return std::sqrt(std::max(0.0, u.dot(C * u)));
}

Tracker::Tracker(const TrackerConfig& config) : config_(config) { config_.Validate(); }

const Track* Tracker::Find(int id) const {
  auto it = std::lower_bound(tracks_.begin(), tracks_.end(), id,
                             [](const Track& t, int i) { return t.id < i; });
  return it != tracks_.end() && it->id == id ? &*it : nullptr;
}

void Tracker::Predict(Track& tr, double dt) const {
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F(0, 2) = F(1, 3) = dt;
  tr.az_rad = WrapPi(tr.az_rad + tr.az_rate_rad_s * dt);
  tr.el_rad += tr.el_rate_rad_s * dt;
  // White angular acceleration of PSD q on the sphere: in azimuth it is q / cos² el.
  const double q = config_.accel_psd_rad2_s3;
  const double c = CosEl(tr.el_rad);
  const double q_axis[2] = {q / (c * c), q};
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  for (int i = 0; i < 2; ++i) {
    Q(i, i) = q_axis[i] * dt * dt * dt / 3;
    Q(i, i + 2) = Q(i + 2, i) = q_axis[i] * dt * dt / 2;
    Q(i + 2, i + 2) = q_axis[i] * dt;
  }
  tr.P = F * tr.P * F.transpose() + Q;
  tr.size.Predict(dt, config_.size);
  tr.updated = false;
}

namespace {

struct Gated {
  Eigen::Vector2d nu;  // [Δaz (wrapped), Δel]
  Eigen::Matrix2d S, R;
  double d2;
};

Gated Innovation(const Track& tr, const Eigen::Vector2d& z, double sigma) {
  const double c = CosEl(tr.el_rad);
  Gated g;
  g.nu = {WrapPi(z(0) - tr.az_rad), z(1) - tr.el_rad};
  g.R << sigma * sigma / (c * c), 0, 0, sigma * sigma;
  g.S = tr.P.topLeftCorner<2, 2>() + g.R;
  g.d2 = g.nu.dot(g.S.inverse() * g.nu);
  return g;
}

}  // namespace

void Tracker::Correct(Track& tr, const Eigen::Vector2d& z, double sigma) const {
  const Gated g = Innovation(tr, z, sigma);
  const Eigen::Matrix<double, 4, 2> K = tr.P.leftCols<2>() * g.S.inverse();
  const Eigen::Vector4d dx = K * g.nu;
  tr.az_rad = WrapPi(tr.az_rad + dx(0));
  tr.el_rad += dx(1);
  tr.az_rate_rad_s += dx(2);
  tr.el_rate_rad_s += dx(3);
  Eigen::Matrix4d IKH = Eigen::Matrix4d::Identity();
  IKH.leftCols<2>() -= K;
  tr.P = IKH * tr.P * IKH.transpose() + K * g.R * K.transpose();
  // Innovation in the tangent plane, where its covariance is comparable with σ².
  const Eigen::Vector2d T(CosEl(tr.el_rad - dx(1)), 1.0);
  tr.innovation = T.cwiseProduct(g.nu);
  tr.innovation_cov = T.asDiagonal() * g.S * T.asDiagonal();
  tr.measurement_cov = T.asDiagonal() * g.R * T.asDiagonal();
  tr.nis = g.d2;
  tr.updated = true;
}

Track Tracker::Spawn(double t_s, const BearingMeasurement& m, double sigma) {
  Track tr;
  tr.id = next_id_++;
  const AzEl a = LosToAzEl(m.los_W);
  tr.az_rad = a.az_rad;
  tr.el_rad = a.el_rad;
  const double c = CosEl(a.el_rad);
  const double rs = config_.init_rate_sigma_rad_s;
  tr.P.diagonal() << sigma * sigma / (c * c), sigma * sigma, rs * rs / (c * c), rs * rs;
  tr.t_first_s = tr.t_last_update_s = tr.t_s = t_s;
  tr.hits = 1;
  tr.frames = 1;
  tr.history = 1;
  if (m.angular_size_rad) tr.size.Init(t_s, *m.angular_size_rad, config_.size);
  return tr;
}

void Tracker::Update(double t_s, std::span<const BearingMeasurement> measurements) {
  DAASIM_REQUIRE(std::isfinite(t_s), "Tracker::Update", t_s, "time must be finite");
  DAASIM_REQUIRE(
      !t_prev_ || t_s > *t_prev_, "Tracker::Update", t_s,
      "time must increase from frame to frame (previous " + ToText(t_prev_.value_or(0)) + ")");
  // Checked and normalised measurements.
  const size_t n = measurements.size();
  std::vector<BearingMeasurement> ms(measurements.begin(), measurements.end());
  std::vector<Eigen::Vector2d> z(n);
  std::vector<double> sigma(n);
  for (size_t j = 0; j < n; ++j) {
    BearingMeasurement& m = ms[j];
    const double norm = m.los_W.norm();
    DAASIM_REQUIRE(m.los_W.allFinite() && norm > 0, "BearingMeasurement.los_W",
                   ToText(m.los_W.transpose()), "must be finite and non-zero");
    m.los_W /= norm;
    DAASIM_REQUIRE(std::isfinite(m.sigma_rad), "BearingMeasurement.sigma_rad", m.sigma_rad,
                   "must be finite (<= 0 for the tracker's default)");
    if (m.angular_size_rad) {
      DAASIM_REQUIRE(std::isfinite(*m.angular_size_rad) && *m.angular_size_rad > 0,
                     "BearingMeasurement.angular_size_rad", *m.angular_size_rad,
                     "must be finite and > 0");
    }
    sigma[j] = m.sigma_rad > 0 ? m.sigma_rad : config_.sigma_rad;
    const AzEl a = LosToAzEl(m.los_W);
    z[j] = {a.az_rad, a.el_rad};
  }

  const double dt = t_prev_ ? t_s - *t_prev_ : 0.0;
  t_prev_ = t_s;
  for (Track& tr : tracks_) {
    Predict(tr, dt);
    tr.t_s = t_s;
  }

  // Every track-measurement pair inside the gate; greedy assignment, confirmed and coasting
  // tracks first (a fresh tentative track's wide gate would otherwise take an established
  // track's measurements), best d² first within each.
  struct Pair {
    bool tentative;
    double d2;
    size_t track, meas;
  };
  std::vector<Pair> pairs;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    for (size_t j = 0; j < n; ++j) {
      const double d2 = Innovation(tracks_[i], z[j], sigma[j]).d2;
      if (d2 <= config_.gate_chi2) {
        pairs.push_back({tracks_[i].status == TrackStatus::kTentative, d2, i, j});
      }
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    if (a.tentative != b.tentative) return b.tentative;
    if (a.d2 != b.d2) return a.d2 < b.d2;
    return a.track != b.track ? a.track < b.track : a.meas < b.meas;
  });
  std::vector<int> meas_of_track(tracks_.size(), -1);
  std::vector<char> meas_used(n, 0), meas_gated(n, 0);
  for (const Pair& p : pairs) {
    meas_gated[p.meas] = 1;
    if (meas_of_track[p.track] >= 0 || meas_used[p.meas]) continue;
    meas_of_track[p.track] = static_cast<int>(p.meas);
    meas_used[p.meas] = 1;
  }

  const uint32_t window = WindowMask(config_.confirm_n);
  const int max_window_misses = config_.confirm_n - config_.confirm_m;
  std::vector<Track> kept;
  kept.reserve(tracks_.size() + n);
  for (size_t i = 0; i < tracks_.size(); ++i) {
    Track& tr = tracks_[i];
    ++tr.frames;
    tr.history <<= 1;
    if (const int j = meas_of_track[i]; j >= 0) {
      Correct(tr, z[j], sigma[j]);
      tr.history |= 1;
      ++tr.hits;
      tr.misses = 0;
      tr.t_last_update_s = t_s;
      if (const auto& size = ms[j].angular_size_rad) {
        if (tr.size.initialised) {
          tr.size.Update(t_s, *size, config_.size);
        } else {
          tr.size.Init(t_s, *size, config_.size);
        }
      }
      if (tr.status == TrackStatus::kCoasting) tr.status = TrackStatus::kConfirmed;
    } else {
      ++tr.misses;
      if (tr.status == TrackStatus::kConfirmed) tr.status = TrackStatus::kCoasting;
    }
    const int in_window = std::min(tr.frames, config_.confirm_n);
    const int window_hits = std::popcount(tr.history & window);
    if (tr.status == TrackStatus::kTentative) {
      if (window_hits >= config_.confirm_m) {
        tr.status = TrackStatus::kConfirmed;
        tr.t_confirmed_s = t_s;
        ++confirmed_total_;
      } else if (in_window - window_hits > max_window_misses) {
        continue;  // can no longer be confirmed within N
      }
    }
    if (t_s - tr.t_last_update_s > config_.max_coast_s) continue;
    kept.push_back(std::move(tr));
  }

  // Measurements gated by some track but not assigned are another detector's (or another
  // pixel's) declaration of a tracked target: absorbed. The rest spawn tentative tracks,
  // strongest first, one per cluster of measurements closer than the gate.
  std::vector<size_t> order;
  for (size_t j = 0; j < n; ++j) {
    if (meas_used[j]) continue;
    if (meas_gated[j]) {
      ++absorbed_total_;
      continue;
    }
    order.push_back(j);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return ms[a].statistic > ms[b].statistic; });
  std::vector<size_t> spawned;
  for (size_t j : order) {
    bool merged = false;
    for (size_t k : spawned) {
      const double ang = std::acos(std::clamp(ms[j].los_W.dot(ms[k].los_W), -1.0, 1.0));
      const double s2 = sigma[j] * sigma[j] + sigma[k] * sigma[k];
      if (ang * ang <= config_.gate_chi2 * s2) {
        merged = true;
        break;
      }
    }
    if (merged) {
      ++absorbed_total_;
      continue;
    }
    if (static_cast<int>(kept.size()) >= config_.max_tracks) continue;
    spawned.push_back(j);
    Track tr = Spawn(t_s, ms[j], sigma[j]);
    if (config_.confirm_m == 1) {
      tr.status = TrackStatus::kConfirmed;
      tr.t_confirmed_s = t_s;
      ++confirmed_total_;
    }
    kept.push_back(std::move(tr));
  }
  tracks_ = std::move(kept);  // ids increase: survivors in order, then the new ones
}

}  // namespace daasim::track

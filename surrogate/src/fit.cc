#include "daasim/surrogate/fit.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <unordered_map>

#include "daasim/core/error.h"
#include "observations.h"

namespace daasim::surrogate {

void SensorModelConfig::Validate() const {
  const std::string w = "SensorModelConfig.";
  for (size_t i = 0; i < features.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      DAASIM_REQUIRE(features[i] != features[j], w + "features[" + std::to_string(i) + "]",
                     FeatureName(features[i]), "listed twice");
    }
  }
  DAASIM_REQUIRE(std::isfinite(l2) && l2 >= 0, w + "l2", l2, "must be finite and >= 0");
  DAASIM_REQUIRE(std::isfinite(l2_intercept) && l2_intercept >= 0, w + "l2_intercept", l2_intercept,
                 "must be finite and >= 0");
  DAASIM_REQUIRE(max_iterations >= 1, w + "max_iterations", max_iterations, "must be >= 1");
  DAASIM_REQUIRE(std::isfinite(tolerance) && tolerance > 0, w + "tolerance", tolerance,
                 "must be finite and > 0");
  DAASIM_REQUIRE(std::isfinite(min_size_px) && min_size_px > 0, w + "min_size_px", min_size_px,
                 "must be finite and > 0");
  for (size_t i = 0; i < size_bin_edges_px.size(); ++i) {
    const double e = size_bin_edges_px[i];
    const std::string where = w + "size_bin_edges_px[" + std::to_string(i) + "]";
    DAASIM_REQUIRE(std::isfinite(e) && e > 0, where, e, "must be finite and > 0");
    DAASIM_REQUIRE(i == 0 || e > size_bin_edges_px[i - 1], where, e,
                   "must be greater than the edge before it");
  }
  DAASIM_REQUIRE(min_bin_count >= 1, w + "min_bin_count", min_bin_count, "must be >= 1");
}

std::vector<std::vector<size_t>> GroupRuns(std::span<const FrameObservation> observations) {
  std::unordered_map<int64_t, size_t> index;
  std::vector<std::vector<size_t>> runs;
  for (size_t i = 0; i < observations.size(); ++i) {
    const auto [it, added] = index.try_emplace(observations[i].run_id, runs.size());
    if (added) runs.emplace_back();
    runs[it->second].push_back(i);
  }
  for (auto& r : runs) {
    std::stable_sort(r.begin(), r.end(),
                     [&](size_t a, size_t b) { return observations[a].t_s < observations[b].t_s; });
  }
  return runs;
}

void CheckObservations(std::span<const FrameObservation> obs,
                       const std::vector<std::vector<size_t>>& runs) {
  const auto where = [](size_t i, const char* field) {
    return "observations[" + std::to_string(i) + "]." + field;
  };
  for (size_t i = 0; i < obs.size(); ++i) {
    const FrameObservation& o = obs[i];
    DAASIM_REQUIRE(std::isfinite(o.t_s), where(i, "t_s"), o.t_s, "must be finite");
    DAASIM_REQUIRE(std::isfinite(o.jitter_px) && o.jitter_px >= 0, where(i, "jitter_px"),
                   o.jitter_px, "must be finite and >= 0");
    DAASIM_REQUIRE(std::isfinite(o.contrast), where(i, "contrast"), o.contrast, "must be finite");
    if (!o.in_view) continue;
    DAASIM_REQUIRE(std::isfinite(o.range_m) && o.range_m > 0, where(i, "range_m"), o.range_m,
                   "must be finite and > 0 in view");
    DAASIM_REQUIRE(std::isfinite(o.target_size_px) && o.target_size_px >= 0,
                   where(i, "target_size_px"), o.target_size_px, "must be finite and >= 0 in view");
    if (o.declared) {
      DAASIM_REQUIRE(std::isfinite(o.bearing_error_u_px), where(i, "bearing_error_u_px"),
                     o.bearing_error_u_px, "must be finite when declared");
      DAASIM_REQUIRE(std::isfinite(o.bearing_error_v_px), where(i, "bearing_error_v_px"),
                     o.bearing_error_v_px, "must be finite when declared");
    }
  }
  for (const auto& r : runs) {
    for (size_t k = 1; k < r.size(); ++k) {
      DAASIM_REQUIRE(obs[r[k]].t_s != obs[r[k - 1]].t_s, where(r[k], "t_s"), obs[r[k]].t_s,
                     "repeats the time of another row of run " + std::to_string(obs[r[k]].run_id));
    }
  }
}

namespace {

// log(1 + e^eta) without overflow.
double Softplus(double eta) {
  return eta > 0 ? eta + std::log1p(std::exp(-eta)) : std::log1p(std::exp(eta));
}

// The penalised Bernoulli log-likelihood of a logistic model with design Z.
double PenalisedLogLik(const Eigen::MatrixXd& z, const Eigen::VectorXd& y,
                       const Eigen::VectorXd& beta, const Eigen::VectorXd& penalty) {
  const Eigen::VectorXd eta = z * beta;
  double ll = 0;
  for (Eigen::Index i = 0; i < eta.size(); ++i) ll += y[i] * eta[i] - Softplus(eta[i]);
  return ll - 0.5 * (penalty.array() * beta.array().square()).sum();
}

struct DesignRows {
  Eigen::MatrixXd x;  // n x features, raw regressor values
  Eigen::VectorXd y;  // 0/1
};

DesignRows BuildDesign(std::span<const FrameObservation> obs,
                       const std::vector<std::vector<size_t>>& runs,
                       const SensorModelConfig& config) {
  int64_t n = 0;
  for (const auto& r : runs) {
    for (const size_t i : r) n += obs[i].in_view ? 1 : 0;
  }
  DesignRows d{Eigen::MatrixXd(n, static_cast<Eigen::Index>(config.features.size())),
               Eigen::VectorXd(n)};
  Eigen::Index row = 0;
  for (const auto& r : runs) {
    bool prev = false;  // a run starts with the filters cold
    for (const size_t i : r) {
      const FrameObservation& o = obs[i];
      if (o.in_view) {
        const FrameFeatures x = FeaturesOf(o);
        for (size_t j = 0; j < config.features.size(); ++j) {
          d.x(row, static_cast<Eigen::Index>(j)) =
              FeatureValue(config.features[j], x, prev, config.min_size_px);
        }
        d.y[row] = o.declared ? 1.0 : 0.0;
        ++row;
      }
      prev = o.in_view && o.declared;
    }
  }
  return d;
}

std::vector<CalibrationBin> Calibration(const Eigen::VectorXd& p, const Eigen::VectorXd& y) {
  const Eigen::Index n = p.size();
  std::vector<Eigen::Index> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return p[a] < p[b]; });
  const Eigen::Index bins = std::min<Eigen::Index>(10, n);
  std::vector<CalibrationBin> out;
  for (Eigen::Index b = 0; b < bins; ++b) {
    const Eigen::Index lo = b * n / bins, hi = (b + 1) * n / bins;
    CalibrationBin c;
    c.n = hi - lo;
    for (Eigen::Index k = lo; k < hi; ++k) {
      c.mean_predicted += p[order[static_cast<size_t>(k)]];
      c.observed_rate += y[order[static_cast<size_t>(k)]];
    }
    c.mean_predicted /= static_cast<double>(c.n);
    c.observed_rate /= static_cast<double>(c.n);
    out.push_back(c);
  }
  return out;
}

// IRLS (Newton on the penalised log-likelihood, LDLT, step halving) on the standardised
// regressors, mapped back to raw units with the posterior-mode covariance H^-1.
void FitDeclaration(const DesignRows& d, const SensorModelConfig& config, SensorModel& m) {
  const Eigen::Index n = d.x.rows(), p = d.x.cols();
  DeclarationModel& dm = m.declaration;
  FitDiagnostics& diag = m.diagnostics;
  dm.min_size_px = config.min_size_px;
  dm.terms.clear();
  diag.n = n;
  diag.n_declared = static_cast<int64_t>(d.y.sum());

  // Standardise; a constant column is not estimable and is left out of the fit.
  std::vector<Eigen::Index> used;
  Eigen::VectorXd mean(p), sd(p);
  for (Eigen::Index j = 0; j < p; ++j) {
    mean[j] = d.x.col(j).mean();
    sd[j] = std::sqrt((d.x.col(j).array() - mean[j]).square().mean());
    if (sd[j] > 1e-9 * (1.0 + std::abs(mean[j]))) used.push_back(j);
  }
  const Eigen::Index q = static_cast<Eigen::Index>(used.size());
  Eigen::MatrixXd z(n, q + 1);
  z.col(0).setOnes();
  for (Eigen::Index k = 0; k < q; ++k) {
    const Eigen::Index j = used[static_cast<size_t>(k)];
    z.col(k + 1) = (d.x.col(j).array() - mean[j]) / sd[j];
  }
  Eigen::VectorXd penalty = Eigen::VectorXd::Constant(q + 1, config.l2);
  penalty[0] = config.l2_intercept;

  // Start at the base rate (clamped so that degenerate data starts finite).
  const double base = std::clamp(d.y.mean(), 1e-6, 1.0 - 1e-6);
  Eigen::VectorXd beta = Eigen::VectorXd::Zero(q + 1);
  beta[0] = std::log(base / (1.0 - base));
  double f = PenalisedLogLik(z, d.y, beta, penalty);
  Eigen::MatrixXd h(q + 1, q + 1);
  diag.converged = false;
  diag.iterations = 0;
  for (int it = 1; it <= config.max_iterations; ++it) {
    diag.iterations = it;
    const Eigen::ArrayXd pr = 1.0 / (1.0 + (-(z * beta).array()).exp());
    const Eigen::ArrayXd w = pr * (1.0 - pr);
    const Eigen::VectorXd g =
        z.transpose() * (d.y.array() - pr).matrix() - (penalty.array() * beta.array()).matrix();
    h = z.transpose() * (z.array().colwise() * w).matrix();
    h.diagonal() += penalty;
    const Eigen::VectorXd step = h.ldlt().solve(g);
    if (!step.allFinite()) break;
    const double full = step.cwiseAbs().maxCoeff();
    double scale = 1.0;
    Eigen::VectorXd next = beta + step;
    double f_next = PenalisedLogLik(z, d.y, next, penalty);
    // Near the optimum the gain g.step / 2 falls below the rounding of f itself: there the
    // Newton step is trusted as it is (else the halving would stall the iteration a hair
    // short of the tolerance). A divergent fit (separable, no penalty) keeps steps of O(1)
    // and so never passes the tolerance.
    if (g.dot(step) < 1e-10 * (1.0 + std::abs(f))) f_next = std::max(f_next, f);
    for (int halving = 0; halving < 40 && !(f_next >= f); ++halving) {
      scale *= 0.5;
      next = beta + scale * step;
      f_next = PenalisedLogLik(z, d.y, next, penalty);
    }
    if (f_next >= f) {
      beta = next;
      f = f_next;
    }
    if (full < config.tolerance) {
      diag.converged = true;
      break;
    }
  }
  // Curvature at the estimate for the standard errors.
  {
    const Eigen::ArrayXd pr = 1.0 / (1.0 + (-(z * beta).array()).exp());
    h = z.transpose() * (z.array().colwise() * (pr * (1.0 - pr))).matrix();
    h.diagonal() += penalty;
  }
  const Eigen::MatrixXd cov_std = h.ldlt().solve(Eigen::MatrixXd::Identity(q + 1, q + 1));
  // raw = A * std: slope_j = b_j / sd_j, intercept = b_0 - sum b_j mean_j / sd_j.
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(q + 1, q + 1);
  a(0, 0) = 1;
  for (Eigen::Index k = 0; k < q; ++k) {
    const Eigen::Index j = used[static_cast<size_t>(k)];
    a(k + 1, k + 1) = 1.0 / sd[j];
    a(0, k + 1) = -mean[j] / sd[j];
  }
  const Eigen::VectorXd raw = a * beta;
  Eigen::MatrixXd cov = a * cov_std * a.transpose();
  // A singular curvature (no penalty, separable rows) has no standard errors: 0 there,
  // with converged false, rather than a non-finite number the model file cannot hold.
  if (!cov.allFinite()) cov.setZero();
  dm.intercept = raw[0];
  dm.intercept_standard_error = std::sqrt(std::max(0.0, cov(0, 0)));
  for (Eigen::Index j = 0; j < p; ++j) {
    DeclarationTerm t;
    t.feature = config.features[static_cast<size_t>(j)];
    const auto it = std::find(used.begin(), used.end(), j);
    t.fitted = it != used.end();
    if (t.fitted) {
      const Eigen::Index k = (it - used.begin()) + 1;
      t.coefficient = raw[k];
      t.standard_error = std::sqrt(std::max(0.0, cov(k, k)));
    }
    dm.terms.push_back(t);
  }

  const Eigen::VectorXd eta = z * beta;
  const Eigen::VectorXd pr = (1.0 / (1.0 + (-eta.array()).exp())).matrix();
  diag.log_likelihood = 0;
  for (Eigen::Index i = 0; i < n; ++i) diag.log_likelihood += d.y[i] * eta[i] - Softplus(eta[i]);
  const double rate = d.y.mean();
  const double n1 = static_cast<double>(diag.n_declared), n0 = static_cast<double>(n) - n1;
  diag.null_log_likelihood =
      (n1 > 0 ? n1 * std::log(rate) : 0.0) + (n0 > 0 ? n0 * std::log(1.0 - rate) : 0.0);
  diag.calibration = Calibration(pr, d.y);
}

double Median(std::vector<double>& v) {
  const size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
  const double upper = v[h];
  if (v.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h)));
}

// Median and 1.4826 * MAD: robust to the occasional declaration on a neighbouring blob.
void RobustLocationScale(std::vector<double> v, double& location, double& scale) {
  location = Median(v);
  for (double& x : v) x = std::abs(x - location);
  scale = 1.4826 * Median(v);
}

BearingBin BearingOf(std::span<const FrameObservation> obs, const std::vector<size_t>& rows) {
  BearingBin b;
  b.n = static_cast<int64_t>(rows.size());
  if (rows.empty()) return b;
  std::vector<double> u, v;
  for (const size_t i : rows) {
    u.push_back(obs[i].bearing_error_u_px);
    v.push_back(obs[i].bearing_error_v_px);
  }
  RobustLocationScale(std::move(u), b.bias_u_px, b.sigma_u_px);
  RobustLocationScale(std::move(v), b.bias_v_px, b.sigma_v_px);
  return b;
}

void FitBearing(std::span<const FrameObservation> obs, const SensorModelConfig& config,
                SensorModel& m) {
  BearingModel& bm = m.bearing;
  bm.size_bin_edges_px = config.size_bin_edges_px;
  std::vector<size_t> all;
  std::vector<std::vector<size_t>> binned(config.size_bin_edges_px.size() + 1);
  for (size_t i = 0; i < obs.size(); ++i) {
    if (!obs[i].in_view || !obs[i].declared) continue;
    all.push_back(i);
    size_t b = 0;
    while (b < config.size_bin_edges_px.size() &&
           obs[i].target_size_px >= config.size_bin_edges_px[b]) {
      ++b;
    }
    binned[b].push_back(i);
  }
  bm.pooled = BearingOf(obs, all);
  bm.bins.clear();
  for (const auto& rows : binned) {
    BearingBin b = BearingOf(obs, rows);
    if (b.n < config.min_bin_count) {
      const int64_t n = b.n;
      b = bm.pooled;
      b.n = n;
      b.pooled = true;
    }
    bm.bins.push_back(b);
  }
}

void FitFalseDeclarations(std::span<const FrameObservation> obs, SensorModel& m) {
  FalseDeclarationRate above, below;
  for (const FrameObservation& o : obs) {
    FalseDeclarationRate& r = o.below_horizon ? below : above;
    ++r.frames;
    r.declarations += o.false_declaration ? 1 : 0;
  }
  for (FalseDeclarationRate* r : {&above, &below}) {
    r->rate =
        r->frames > 0 ? static_cast<double>(r->declarations) / static_cast<double>(r->frames) : 0.0;
  }
  m.false_declaration = {above, below};
}

}  // namespace

SensorModel FitSensorModel(std::span<const FrameObservation> observations,
                           const SensorModelConfig& config) {
  config.Validate();
  const auto runs = GroupRuns(observations);
  CheckObservations(observations, runs);
  const bool any_in_view = std::any_of(observations.begin(), observations.end(),
                                       [](const FrameObservation& o) { return o.in_view; });
  DAASIM_REQUIRE(any_in_view, "observations", observations.size(),
                 "need at least one in-view row to fit the declaration model");
  SensorModel m;
  FitDeclaration(BuildDesign(observations, runs, config), config, m);
  FitBearing(observations, config, m);
  FitFalseDeclarations(observations, m);
  return m;
}

}  // namespace daasim::surrogate

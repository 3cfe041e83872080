#include "daasim/daa/outcome.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "daasim/core/error.h"
#include "daasim/core/units.h"
#include "daasim/sim/truth.h"

namespace daasim::daa {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Where on s in [0, 1] the segment a + s b is closest to the origin.
template <class V>
double ClosestS(const V& a, const V& b) {
  const double bb = b.squaredNorm();
  return bb > 0 ? std::clamp(-a.dot(b) / bb, 0.0, 1.0) : 0.0;
}

struct Interval {
  double lo = kInf, hi = -kInf;  // empty by default
};

// {s : |a + s b| < radius}, an open interval (possibly unbounded), for 2-D a, b.
Interval InsideDisc(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius) {
  const double A = b.squaredNorm(), B = a.dot(b), C = a.squaredNorm() - radius * radius;
  if (A == 0) return C < 0 ? Interval{-kInf, kInf} : Interval{};
  const double disc = B * B - A * C;
  if (disc <= 0) return {};
  const double root = std::sqrt(disc);
  return {(-B - root) / A, (-B + root) / A};
}

// {s : |z + s dz| < half}.
Interval InsideSlab(double z, double dz, double half) {
  if (dz == 0) return std::abs(z) < half ? Interval{-kInf, kInf} : Interval{};
  const double s1 = (-half - z) / dz, s2 = (half - z) / dz;
  return {std::min(s1, s2), std::max(s1, s2)};
}

// First time inside the cylinder on the piecewise-linear relative track; nullopt: never.
std::optional<double> FirstEntry(std::span<const TrajectorySample> samples,
                                 std::span<const Eigen::Vector3d> r, double horizontal_m,
                                 double vertical_m) {
  if (samples.size() == 1) {
    const bool in = r[0].head<2>().norm() < horizontal_m && std::abs(r[0].z()) < vertical_m;
    return in ? std::optional<double>(samples[0].t_s) : std::nullopt;
  }
  for (size_t i = 0; i + 1 < samples.size(); ++i) {
    const Eigen::Vector3d d = r[i + 1] - r[i];
    const Interval h = InsideDisc(r[i].head<2>(), d.head<2>(), horizontal_m);
    const Interval v = InsideSlab(r[i].z(), d.z(), vertical_m);
    const double lo = std::max({h.lo, v.lo, 0.0}), hi = std::min({h.hi, v.hi, 1.0});
    // Both sets are open, so a track that ends inside is inside just before its end too;
    // a tangent touch (lo == hi) is no entry.
    if (lo < hi) {
      return samples[i].t_s + lo * (samples[i + 1].t_s - samples[i].t_s);
    }
  }
  return std::nullopt;
}

EventOutcome MakeEvent(std::string name, std::optional<double> t_entry,
                       std::span<const AlertTime> alerts) {
  EventOutcome e;
  e.name = std::move(name);
  e.t_entry_s = t_entry;
  for (const AlertTime& a : alerts) {
    e.alert_lead_s.push_back(t_entry ? std::optional<double>(*t_entry - a.t_s) : std::nullopt);
  }
  return e;
}

}  // namespace

void WellClearVolume::Validate(std::string_view where) const {
  const std::string w(where);
  DAASIM_REQUIRE(!name.empty(), w + ".name", name, "must not be empty");
  DAASIM_REQUIRE(std::isfinite(horizontal_m) && horizontal_m > 0, w + ".horizontal_m", horizontal_m,
                 "must be finite and > 0");
  DAASIM_REQUIRE(std::isfinite(vertical_m) && vertical_m > 0, w + ".vertical_m", vertical_m,
                 "must be finite and > 0");
}

WellClearVolume AstmF3442WellClear() { return {"astm_f3442", 2000 * kFoot_m, 250 * kFoot_m}; }
WellClearVolume Do365NonCooperativeWellClear() {
  return {"do365_noncoop", 2200 * kFoot_m, 450 * kFoot_m};
}
std::vector<WellClearVolume> DefaultWellClearVolumes() {
  return {AstmF3442WellClear(), Do365NonCooperativeWellClear()};
}
WellClearVolume NmacVolume() { return {"nmac", sim::kNmacHorizontal_m, sim::kNmacVertical_m}; }

std::optional<size_t> EncounterOutcome::AlertIndex(std::string_view level) const {
  const auto it = std::find(alert_levels.begin(), alert_levels.end(), level);
  if (it == alert_levels.end()) return std::nullopt;
  return static_cast<size_t>(it - alert_levels.begin());
}

EncounterOutcome ComputeOutcome(std::span<const TrajectorySample> samples,
                                std::span<const WellClearVolume> volumes,
                                std::span<const AlertTime> alerts) {
  constexpr const char* kWhere = "ComputeOutcome";
  DAASIM_REQUIRE(!samples.empty(), kWhere, 0, "needs at least one trajectory sample");
  std::vector<Eigen::Vector3d> r(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    const TrajectorySample& s = samples[i];
    const std::string where = std::string(kWhere) + ".samples[" + std::to_string(i) + "]";
    DAASIM_REQUIRE(std::isfinite(s.t_s) && s.ownship_p_W.allFinite() && s.intruder_p_W.allFinite(),
                   where, s.t_s, "time and positions must be finite");
    DAASIM_REQUIRE(i == 0 || s.t_s > samples[i - 1].t_s, where, s.t_s,
                   "times must increase strictly");
    r[i] = s.intruder_p_W - s.ownship_p_W;
  }
  std::set<std::string> names{"nmac"};
  for (size_t i = 0; i < volumes.size(); ++i) {
    const std::string where = std::string(kWhere) + ".volumes[" + std::to_string(i) + "]";
    volumes[i].Validate(where);
    DAASIM_REQUIRE(names.insert(volumes[i].name).second, where + ".name", volumes[i].name,
                   "is used twice (\"nmac\" is the NMAC's own name)");
  }
  std::set<std::string> levels;
  for (size_t i = 0; i < alerts.size(); ++i) {
    const std::string where = std::string(kWhere) + ".alerts[" + std::to_string(i) + "]";
    DAASIM_REQUIRE(std::isfinite(alerts[i].t_s), where + ".t_s", alerts[i].t_s, "must be finite");
    DAASIM_REQUIRE(levels.insert(alerts[i].level).second, where + ".level", alerts[i].level,
                   "appears twice (give each level's first alert once)");
  }

  EncounterOutcome out;
  out.min_horizontal_m = out.min_vertical_m = out.min_3d_m = kInf;
  auto consider = [&](double t, const Eigen::Vector3d& p) {
    const double h = p.head<2>().norm(), d = p.norm();
    if (h < out.min_horizontal_m) {
      out.min_horizontal_m = h;
      out.t_min_horizontal_s = t;
    }
    if (d < out.min_3d_m) {
      out.min_3d_m = d;
      out.t_min_3d_s = t;
      out.horizontal_at_min_3d_m = h;
      out.vertical_at_min_3d_m = p.z();
    }
    out.min_vertical_m = std::min(out.min_vertical_m, std::abs(p.z()));
  };
  consider(samples[0].t_s, r[0]);
  for (size_t i = 0; i + 1 < samples.size(); ++i) {
    const double t0 = samples[i].t_s, dt = samples[i + 1].t_s - t0;
    const Eigen::Vector3d d = r[i + 1] - r[i];
    const double sh = ClosestS<Eigen::Vector2d>(r[i].head<2>(), d.head<2>());
    consider(t0 + sh * dt, r[i] + sh * d);
    const double s3 = ClosestS<Eigen::Vector3d>(r[i], d);
    consider(t0 + s3 * dt, r[i] + s3 * d);
    if (r[i].z() * r[i + 1].z() < 0) {  // the vertical separation crosses zero
      const double sz = r[i].z() / (r[i].z() - r[i + 1].z());
      consider(t0 + sz * dt, r[i] + sz * d);
    }
    consider(samples[i + 1].t_s, r[i + 1]);
  }

  for (const AlertTime& a : alerts) out.alert_levels.push_back(a.level);
  const WellClearVolume nmac = NmacVolume();
  out.nmac =
      MakeEvent(nmac.name, FirstEntry(samples, r, nmac.horizontal_m, nmac.vertical_m), alerts);
  for (const WellClearVolume& v : volumes) {
    out.loss_of_well_clear.push_back(
        MakeEvent(v.name, FirstEntry(samples, r, v.horizontal_m, v.vertical_m), alerts));
  }
  return out;
}

}  // namespace daasim::daa

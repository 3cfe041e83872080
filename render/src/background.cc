#include "background.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "daasim/core/rng.h"
#include "daasim/core/units.h"
#include "procedural.h"

namespace daasim::render::internal {
namespace {

// Integer finaliser shared by the terrain's field hash and the sensor noise.
inline uint32_t Mix(uint32_t h) { return Mix32(h); }

// Uniform in [0, 1) from two lattice indices.
inline float Hash(int i, int j, uint32_t salt, uint32_t seed) {
  const uint32_t h = Mix(uint32_t(i) * 73856093u ^ uint32_t(j) * 19349663u ^ salt ^ seed);
  return float(int(h >> 8)) * (1.0f / 16777216.0f);
}

inline float Clamp01(float x) { return std::min(std::max(x, 0.0f), 1.0f); }
inline float Mixf(float a, float b, float t) { return a + (b - a) * t; }
// Keeps a coordinate inside int range before floor → int (far hits are faded anyway).
inline float Bounded(float x) { return std::min(std::max(x, -1.0e9f), 1.0e9f); }

// Where ray r meets the layer plane hc above the camera: whether it does, in front of
// the ground hit sg (when `terrain`), and the texel coordinates (s, t) of the hit.
struct LayerGeom {
  float hc, camx, camy, inv_tile, off_x, off_y;
};
inline bool LayerHit(const LayerGeom& g, float rx, float ry, float rz, const float* sg, int k,
                     bool terrain, float* s, float* t) {
  constexpr int N = kCloudTexSize;
  bool hit = g.hc * rz > 0.0f;
  const float sc = g.hc / (hit ? rz : 1.0f);
  if (terrain) hit = hit & !((sg[k] > 0.0f) & (sc > sg[k]));
  *s = Bounded(((g.camx + sc * rx) * g.inv_tile + g.off_x) * N - 0.5f);
  *t = Bounded(((g.camy + sc * ry) * g.inv_tile + g.off_y) * N - 0.5f);
  return hit;
}

// Bilinear tap of the packed periodic RG8 cloud texture at texel coordinates (s, t)
// (texel centres at i + 0.5 … already subtracted): noise values in [0, 1].
inline void CloudTap(const uint32_t* tex, float s, float t, float* nr, float* ng) {
  constexpr int N = kCloudTexSize;
  const float fs = std::floor(s), ft = std::floor(t);
  const int i0 = int(fs) & (N - 1), j0 = int(ft) & (N - 1), j1 = (j0 + 1) & (N - 1);
  const float ws = s - fs, wt = t - ft;
  const uint32_t a = tex[j0 * N + i0], b = tex[j1 * N + i0];
  const float r00 = float(int(a & 0xFF)), g00 = float(int((a >> 8) & 0xFF));
  const float r10 = float(int((a >> 16) & 0xFF)), g10 = float(int(a >> 24));
  const float r01 = float(int(b & 0xFF)), g01 = float(int((b >> 8) & 0xFF));
  const float r11 = float(int((b >> 16) & 0xFF)), g11 = float(int(b >> 24));
  *nr = Mixf(Mixf(r00, r10, ws), Mixf(r01, r11, ws), wt) * (1.0f / 255.0f);
  *ng = Mixf(Mixf(g00, g10, ws), Mixf(g01, g11, ws), wt) * (1.0f / 255.0f);
}

// Approximately normal: the sum of four uniform bytes (exact mean and variance, tails cut
// at ±3.46σ) of a counter-based hash of (pixel index, key).
inline float Noise(uint32_t pixel, uint32_t key) {
  const uint32_t h = Mix((pixel * 0x9E3779B1u) ^ key);
  const uint32_t t = (h & 0x00FF00FFu) + ((h >> 8) & 0x00FF00FFu);  // two byte sums at once
  return (float(int((t & 0xFFFFu) + (t >> 16))) - 510.0f) * (1.0f / 147.8018267f);
}

}  // namespace

glm::dvec3 SunDirection(const Sun& s) {
  const double az = DegToRad(s.azimuth_deg), el = DegToRad(s.elevation_deg);
  return {std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el)};
}

std::vector<uint32_t> PackCloudTexture(const std::vector<uint8_t>& rg, int size) {
  std::vector<uint32_t> out(static_cast<size_t>(size) * size);
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      const size_t a = (static_cast<size_t>(j) * size + i) * 2;
      const size_t b = (static_cast<size_t>(j) * size + (i + 1) % size) * 2;
      out[static_cast<size_t>(j) * size + i] = uint32_t(rg[a]) | uint32_t(rg[a + 1]) << 8 |
                                               uint32_t(rg[b]) << 16 | uint32_t(rg[b + 1]) << 24;
    }
  return out;
}

void BackgroundSample::Prepare(const View& view, const glm::dmat3& R_WC,
                               const std::vector<uint32_t>& cloud_tex) {
  const Intrinsics& k = view.intrinsics;
  width_ = k.width;
  height_ = k.height;
  R_ = glm::mat3(R_WC);
  cam_ = glm::vec3(view.p_WC);
  fx_ = float(k.fx);
  fy_ = float(k.fy);
  cx_ = float(k.cx);
  cy_ = float(k.cy);
  const glm::dvec3 sun = SunDirection(view.sun);
  sun_ = glm::vec3(sun);
  const Sky& s = view.sky;
  sky_h_ = float(s.horizon_radiance);
  sky_z_ = float(s.zenith_radiance);
  sky_inv_e0_ = float(1.0 / std::sin(DegToRad(s.horizon_scale_deg)));
  glow_ = float(s.sun_glow);
  inv_glow_ = float(1.0 / (1.0 - std::cos(DegToRad(s.sun_glow_width_deg))));
  side_ = float(s.sun_side);
  beta_ = view.atmosphere.ExtinctionPerM();
  analytic_ = s.model == SkyModel::kAnalytic;
  if (analytic_) perez_.Set(s, sun);

  const Terrain& t = view.terrain;
  terrain_ = t.enabled ? (t.curved_earth ? 2 : 1) : 0;
  above_ground_ = view.p_WC.z - t.ground_z_m > 0;
  ground_z_ = float(t.ground_z_m);
  earth_r_ = float(t.earth_radius_m);
  field_ = float(t.field_size_m);
  albedo_ = float(t.mean_albedo);
  contrast_ = float(t.field_contrast);
  irr_ = float(view.sun.ambient + view.sun.irradiance * std::max(0.0, sun.z));
  const double f = std::sqrt(k.fx * k.fy);
  pix_angle_ = float(1.0 / f);
  seed_ = uint32_t(Rng::DeriveSeed(view.scene_seed, 7));
  landcover_ = t.style == TerrainStyle::kLandcover;
  lc_gain_ = float(2.0 * t.field_contrast);
  if (landcover_ && (lc_.seed != seed_ || lc_.field_s != field_)) lc_.Set(field_, seed_);
  const double h = std::max(view.p_WC.z - t.ground_z_m, 1e-3);
  double sin_h = 0, dist_h = 1e12;
  if (t.curved_earth) {
    const double R = t.earth_radius_m;
    sin_h = -std::sqrt(1.0 - std::pow(R / (R + h), 2));
    dist_h = std::sqrt(h * (2 * R + h));
  }
  sin_h_ = float(sin_h);
  dist_h_ = float(dist_h);
  // Horizon edge: a ramp as wide as the pixel box (variance 1/12) plus the PSF.
  const double sg = view.sensor.psf_sigma_px;
  const double ramp = std::sqrt(12.0 * (1.0 / 12.0 + sg * sg));
  ramp_inv_ = float(f / ramp);

  // Cloud layers far to near (composited in that order).
  std::array<int, View::kMaxCloudLayers> order{};
  num_layers_ = static_cast<int>(view.clouds.size());
  for (int i = 0; i < num_layers_; ++i) order[i] = i;
  auto far_of = [&](int i) { return std::abs(view.clouds[i].altitude_m - view.p_WC.z); };
  std::stable_sort(order.begin(), order.begin() + num_layers_,
                   [&](int a, int b) { return far_of(a) > far_of(b); });
  for (int j = 0; j < num_layers_; ++j) {
    const CloudLayer& c = view.clouds[order[j]];
    Rng r(Rng::DeriveSeed(view.scene_seed, 100 + order[j]));
    Layer& l = layers_[j];
    l.hc = float(c.altitude_m - view.p_WC.z);
    l.inv_tile = float(1.0 / (c.feature_size_m * kCloudCells));
    l.off_y = float(
        r.Uniform());  // y first: the draw order of the first renderer, so scenes keep their look
    l.off_x = float(r.Uniform());
    l.threshold = float(1.0 - c.coverage);
    l.inv_2soft = float(1.0 / (2.0 * c.softness));
    l.contrast = float(c.contrast);
    l.fade_scale = float(1.0 / c.feature_size_m);
    l.cumulus = c.style == CloudStyle::kCumulus;
    l.base = float(1.0 - c.base_darkening);
    l.edge = float(c.edge_brightness);
  }
  tex_ = cloud_tex.data();

  // Vertex grid of the smooth terms, and the cells' regions from the elevation of their
  // corners with margins beyond the horizon ramp (2 px, the ramp's half width).
  gx_ = (width_ + kCellPx - 1) / kCellPx;
  gy_ = (height_ + kCellPx - 1) / kCellPx;
  const int nt = NumTerms();
  grid_.resize(static_cast<size_t>(gx_ + 1) * (gy_ + 1) * nt);
  std::vector<double>& corner_z = corner_z_;
  corner_z.resize(static_cast<size_t>(gx_ + 1) * (gy_ + 1));
  for (int j = 0; j <= gy_; ++j)
    for (int i = 0; i <= gx_; ++i) {
      const double u = std::min(i * kCellPx, width_) - 0.5;
      const double v = std::min(j * kCellPx, height_) - 0.5;
      const glm::dvec3 d =
          glm::normalize(R_WC * glm::dvec3((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0));
      const size_t vi = static_cast<size_t>(j) * (gx_ + 1) + i;
      Terms(d, &grid_[vi * nt]);
      corner_z[vi] = d.z;
    }
  const bool ground = terrain_ > 0 && above_ground_;
  // Sun disc and glare (analytic sky): the cells within their reach of the sun's image.
  sun_cell_.assign(static_cast<size_t>(gx_) * gy_, 0);
  if (analytic_) {
    disc_r_ = float(0.5 * DegToRad(s.sun_disc_deg));
    disc_L_ = float(s.sun_disc_radiance);
    disc_ramp_ = ramp_inv_;
    glare_ = float(s.glare);
    inv_glare_w_ = float(1.0 / DegToRad(s.glare_width_deg));
    // Reach: where the glare has fallen below 1e-4 (or the disc's edge ramp ends).
    const double reach =
        std::max(double(disc_r_) + 2.0 * ramp / f,
                 glare_ > 1e-4f ? std::log(double(glare_) / 1e-4) / inv_glare_w_ : 0.0);
    const glm::dvec3 sc = glm::transpose(R_WC) * sun;
    if (sc.z > std::cos(std::min(reach + 0.9, 1.5))) {
      for (int j = 0; j < gy_; ++j)
        for (int i = 0; i < gx_; ++i) {
          // Smallest angle from the sun to the cell: its centre's angle less the half
          // diagonal's (the cell is small against a radian).
          const double u = (i + 0.5) * kCellPx - 0.5, v = (j + 0.5) * kCellPx - 0.5;
          const glm::dvec3 d =
              glm::normalize(glm::dvec3((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0));
          const double ang = std::acos(std::clamp(glm::dot(d, sc), -1.0, 1.0));
          const double half_diag = 0.75 * kCellPx / std::min(k.fx, k.fy);
          sun_cell_[static_cast<size_t>(j) * gx_ + i] = ang - half_diag < reach ? 1 : 0;
        }
    }
  }
  const double margin = 2.0 / f, half_ramp = 0.5 * ramp / f;
  const double up = std::max(0.0, sin_h + half_ramp) + margin, down = sin_h - half_ramp - margin;
  region_.resize(static_cast<size_t>(gx_) * gy_);
  for (int j = 0; j < gy_; ++j)
    for (int i = 0; i < gx_; ++i) {
      double zmin = 1e9, zmax = -1e9;
      for (int dj = 0; dj < 2; ++dj)
        for (int di = 0; di < 2; ++di) {
          const double z = corner_z[static_cast<size_t>(j + dj) * (gx_ + 1) + i + di];
          zmin = std::min(zmin, z);
          zmax = std::max(zmax, z);
        }
      region_[static_cast<size_t>(j) * gx_ + i] = !ground       ? kSky
                                                  : zmin > up   ? kSky
                                                  : zmax < down ? kGround
                                                                : kMixed;
    }
}

// Smooth terms of a unit direction (double precision, then float).
void BackgroundSample::Terms(const glm::dvec3& d, float* out) const {
  const glm::dvec3 sun(sun_);
  const double cg = glm::dot(d, sun);
  double sky = sky_z_ + (sky_h_ - sky_z_) * std::exp(-std::max(d.z, 0.0) * sky_inv_e0_) +
               glow_ * std::exp(-(1.0 - cg) * inv_glow_) + side_ * 0.5 * (1.0 + cg);
  const double l2 = d.x * d.x + d.y * d.y;
  const double ca = l2 > 1e-12 ? (d.x * sun.x + d.y * sun.y) / std::sqrt(l2) : 0.0;
  double air = sky_h_ + glow_ * std::exp(-(1.0 - ca) * inv_glow_) + side_ * 0.5 * (1.0 + ca);
  if (analytic_) {
    sky = perez_.Radiance(d);
    air = perez_.Horizon(ca);
  }
  auto transmit = [&](double dist) { return beta_ > 0 ? std::exp(-beta_ * dist) : 1.0; };
  out[0] = float(sky);
  out[1] = float(air);
  // Terrain: distance to the ground hit (or to the horizon), footprint of a pixel there.
  double tdist = -1;
  const double h = cam_.z - ground_z_;
  if (terrain_ > 0 && h > 0) {
    if (terrain_ == 2) {
      const double R = earth_r_;
      const double b = (R + h) * d.z, c = h * (2.0 * R + h), disc = b * b - c;
      if (b < 0.0 && disc >= 0.0) tdist = c / (-b + std::sqrt(disc));
    } else if (d.z < 0.0) {
      tdist = h / -d.z;
    }
  }
  const double S = field_;
  const double dist = tdist > 0 ? tdist : double(dist_h_);
  const double fp =
      tdist > 0 ? std::min(tdist * pix_angle_ / std::max(-d.z, 0.01), 4.0 * S) : 4.0 * S;
  const double tt = transmit(dist);
  const double x = std::clamp((fp / S - 0.05) / 0.45, 0.0, 1.0);
  out[kTerrainTerms + 0] = float(tt);
  out[kTerrainTerms + 1] = float(air * (1.0 - tt));
  out[kTerrainTerms + 2] = float(fp);
  out[kTerrainTerms + 3] = float(x * x * (3.0 - 2.0 * x));
  out[kTerrainTerms + 4] = float(0.5 / fp);
  for (int i = 0; i < num_layers_; ++i) {
    const Layer& l = layers_[i];
    float* o = out + kLayerTerms0 + kPerLayer * i;
    if (double(l.hc) * d.z <= 0.0) {  // the limit at the layer's horizon
      const double t0 = beta_ > 0 ? 0.0 : 1.0;
      o[0] = float(t0);
      o[1] = float(air * (1.0 - t0));
      o[2] = 1.0f;
      continue;
    }
    const double dl = l.hc / d.z;
    const double t = transmit(dl);
    const double ratio = dl * pix_angle_ * l.fade_scale / std::abs(d.z);
    o[0] = float(t);
    o[1] = float(air * (1.0 - t));
    o[2] = float(std::clamp(ratio * 4.0 - 0.25, 0.0, 1.0));
  }
}

// The analytic sky's sun disc (radiance disc_L_, edge a ramp as wide as the horizon's)
// and glare glare_·exp(−γ/γw), added per pixel to the sky of a span near the sun; γ from
// sin γ = |r × s|/|r|, exact where it matters (the reach is well under 90°).
void BackgroundSample::SunRow(const float* r0, const float* dr, int n, float* Ls) const {
  const float sx = sun_.x, sy = sun_.y, sz = sun_.z;
  const float rx0 = r0[0], ry0 = r0[1], rz0 = r0[2], drx = dr[0], dry = dr[1], drz = dr[2];
  const float disc_r = disc_r_, disc_L = disc_L_, ramp = disc_ramp_, glare = glare_;
  const float inv_w = inv_glare_w_;
#pragma omp simd
  for (int k = 0; k < n; ++k) {
    const float fk = float(k);
    const float rx = rx0 + fk * drx, ry = ry0 + fk * dry, rz = rz0 + fk * drz;
    const float inv = 1.0f / std::sqrt(rx * rx + ry * ry + rz * rz);
    const float cg = (rx * sx + ry * sy + rz * sz) * inv;
    const float cx = ry * sz - rz * sy, cy = rz * sx - rx * sz, cz = rx * sy - ry * sx;
    const float sin_g = std::sqrt(cx * cx + cy * cy + cz * cz) * inv;
    const float g = cg > 0.0f ? std::asin(std::min(sin_g, 1.0f)) : 3.0f;
    const float disc = Clamp01(0.5f - (g - disc_r) * ramp);
    Ls[k] += disc_L * disc + glare * std::exp(-g * inv_w);
  }
}

// A cumulus layer (CloudStyle::kCumulus). q: depth into the cloud from its edge (the
// coverage threshold) in noise units over 0.12, smoothstepped. From below: the edge is
// the sky's radiance times 1 + edge·phase (phase 0.35 + 0.65·((1 + cos γ)/2)⁴, brightest
// looking towards the sun: the silver lining), the core the sky's times base (a dark
// base); from above: sunlit tops 0.9·(ambient + irradiance·sun_z), a little darker at the
// edges. Density, fade and haze as for flat layers.
void BackgroundSample::CumulusLayer(const Layer& l, const float* r0, const float* dr,
                                    const float* sg, const float* sky, const float* tl,
                                    const float* dl, int n, bool terrain, float* dst) const {
  const float t_0 = tl[0], dtr = dl[0], a_0 = tl[1], da = dl[1], f_0 = tl[2], df = dl[2];
  const LayerGeom geom{l.hc, cam_.x, cam_.y, l.inv_tile, l.off_x, l.off_y};
  const float thr = l.threshold, inv_2soft = l.inv_2soft, base = l.base, edge = l.edge;
  const float sx = sun_.x, sy = sun_.y, sz = sun_.z;
  const float top = 0.9f * irr_;
  const bool from_below = l.hc > 0.0f;
  const float rx0 = r0[0], ry0 = r0[1], rz0 = r0[2], drx = dr[0], dry = dr[1], drz = dr[2];
  const uint32_t* tex = tex_;
#pragma omp simd
  for (int k = 0; k < n; ++k) {
    const float fk = float(k);
    const float rx = rx0 + fk * drx, ry = ry0 + fk * dry, rz = rz0 + fk * drz;
    float s, t;
    const bool hit = LayerHit(geom, rx, ry, rz, sg, k, terrain, &s, &t);
    float nr, ng;
    CloudTap(tex, s, t, &nr, &ng);
    const float fade = f_0 + fk * df;
    float dens = Clamp01(0.5f + (nr - thr) * inv_2soft);
    dens = Mixf(dens, 1.0f - thr, fade);
    float q = Clamp01((nr - thr) * (1.0f / 0.12f));
    q = Mixf(q * q * (3.0f - 2.0f * q), 0.7f, fade);
    const float g = Mixf(ng, 0.5f, fade);
    const float cg = (rx * sx + ry * sy + rz * sz) / std::sqrt(rx * rx + ry * ry + rz * rz);
    const float c2 = 0.25f * (1.0f + cg) * (1.0f + cg);
    const float phase = 0.35f + 0.65f * c2 * c2;
    const float below = Mixf(sky[k] * (1.0f + edge * phase), sky[k] * base * (0.8f + 0.4f * g), q);
    const float above = top * (0.85f + 0.3f * g) * (0.8f + 0.2f * q);
    const float lc = (from_below ? below : above) * (t_0 + fk * dtr) + (a_0 + fk * da);
    dst[k] = Mixf(dst[k], lc, hit ? dens : 0.0f);
  }
}

// n ≤ kCellPx pixels whose camera ray (any length) is r0 + k·dr and whose smooth terms
// are t0 + k·dt (k = 0 .. n−1).
template <int kRegion, bool kCurved, int kN>
void BackgroundSample::Span(const float* r0, const float* dr, const float* t0, const float* dt,
                            int n_any, bool sun, float* L) const {
  const int n = kN > 0 ? kN : n_any;  // a constant trip count for whole cells
  alignas(64) float Ls[kCellPx], Lg[kCellPx], sg[kCellPx], cov[kCellPx], sky[kCellPx];
  constexpr bool kTerrain = kRegion != kSky;
  // Everything the loops read, as locals: gcc vectorises only what it can prove
  // loop-invariant and unaliased.
  const float h = cam_.z - ground_z_, R = earth_r_;
  const float c = h * (2.0f * R + h), bR = R + h;
  const float S = field_, inv_s = 1.0f / field_, sin_h = sin_h_, ramp_inv = ramp_inv_;
  const float camx = cam_.x, camy = cam_.y;
  const float albedo0 = albedo_, contrast = contrast_, irr = irr_;
  const uint32_t seed = seed_;
  const float rx0 = r0[0], ry0 = r0[1], rz0 = r0[2], drx = dr[0], dry = dr[1], drz = dr[2];
  const float sky0 = t0[0], dsky = dt[0];
  const float tt0 = t0[kTerrainTerms], dtt = dt[kTerrainTerms];
  const float ta0 = t0[kTerrainTerms + 1], dta = dt[kTerrainTerms + 1];
  const float fp0 = t0[kTerrainTerms + 2], dfp = dt[kTerrainTerms + 2];
  const float far0 = t0[kTerrainTerms + 3], dfar = dt[kTerrainTerms + 3];
  const float ifp0 = t0[kTerrainTerms + 4], difp = dt[kTerrainTerms + 4];
#pragma omp simd
  for (int k = 0; k < n; ++k) {
    const float fk = float(k);
    sky[k] = sky0 + fk * dsky;
    Ls[k] = sky[k];
  }
  if (sun) SunRow(r0, dr, n, Ls);  // the disc and glare: on the sky, under clouds and land
  if constexpr (kTerrain) {
    alignas(64) float gxs[kCellPx], gys[kCellPx];
#pragma omp simd
    for (int k = 0; k < n; ++k) {
      const float fk = float(k);
      const float rx = rx0 + fk * drx, ry = ry0 + fk * dry, rz = rz0 + fk * drz;
      const float rr = rx * rx + ry * ry + rz * rz;
      // Ground hit parameter s along the (un-normalised) ray, −1 where it misses. Both
      // branches are computed and selected: the loop must stay free of control flow.
      const float b = bR * rz;
      const float disc = b * b - rr * c;
      const float q = std::max(-b + std::sqrt(std::max(disc, 0.0f)), 1e-30f);
      const float s_sphere = c / q;
      const float s_plane = h / std::max(-rz, 1e-30f);
      const bool hit_sphere = (b < 0.0f) & (disc >= 0.0f);
      const float s = kCurved ? (hit_sphere ? s_sphere : -1.0f) : (rz < 0.0f ? s_plane : -1.0f);
      sg[k] = s;
      if constexpr (kRegion == kGround) {
        cov[k] = 1.0f;
      } else {
        cov[k] = Clamp01(0.5f - (rz / std::sqrt(rr) - sin_h) * ramp_inv);
      }
      gxs[k] = Bounded(camx + s * rx);
      gys[k] = Bounded(camy + s * ry) * inv_s;
    }
    // Field patchwork: rows of fields of varying width with hedgerows; the detail fades to
    // its mean where a pixel covers many fields (footprint fp, far fade). Where the whole
    // span is faded (far ≥ 1 at both ends) the albedo is the mean tone's.
    const float far_end = far0 + float(n - 1) * dfar;
    if (far0 >= 1.0f && far_end >= 1.0f) {
      const float tone = Mixf(0.54f, 0.02f, 5.0f * inv_s);
      const float modulated = landcover_ ? albedo0 * std::max(0.04f, 1.0f + lc_gain_ * lc_.mean)
                                         : albedo0 * (1.0f + contrast * (2.0f * tone - 1.0f));
#pragma omp simd
      for (int k = 0; k < n; ++k) {
        const float fk = float(k);
        const float albedo = sg[k] > 0.0f ? modulated : albedo0;
        Lg[k] = albedo * irr * (tt0 + fk * dtt) + (ta0 + fk * dta);
      }
    } else if (landcover_) {
      const LandcoverParams& lp = lc_;
      const float gain = lc_gain_;
#pragma omp simd
      for (int k = 0; k < n; ++k) {
        const float fk = float(k);
        const float tone = LandcoverTone(gxs[k], gys[k] * S, fp0 + fk * dfp, far0 + fk * dfar, lp);
        const float modulated = albedo0 * std::max(0.04f, 1.0f + gain * tone);
        const float albedo = sg[k] > 0.0f ? modulated : albedo0;
        Lg[k] = albedo * irr * (tt0 + fk * dtt) + (ta0 + fk * dta);
      }
    } else {
#pragma omp simd
      for (int k = 0; k < n; ++k) {
        const float fk = float(k);
        const float fp = fp0 + fk * dfp, half_inv_fp = ifp0 + fk * difp;
        const float far = far0 + fk * dfar;
        const float gy = gys[k];
        const float fj = std::floor(gy);
        const int j = int(fj);
        const float hj = Hash(j, 0, 11u, seed);
        const float wj = 0.6f + 0.9f * hj;
        const float gx = Bounded(gxs[k] / (S * wj) + 7.0f * hj);
        const float fi = std::floor(gx);
        const int i = int(fi);
        float tone = 0.08f + 0.92f * Hash(i, j, 23u, seed);
        const float fxr = gx - fi, fyr = gy - fj;
        const float e = std::min(std::min(fxr, 1.0f - fxr) * wj * S, std::min(fyr, 1.0f - fyr) * S);
        // 1 − smoothstep(1.5 − fp, 1.5 + fp, e), with 1/(2·fp) interpolated.
        const float st = Clamp01((e - 1.5f + fp) * half_inv_fp);
        float hedge = 1.0f - st * st * (3.0f - 2.0f * st);
        tone = Mixf(tone, 0.54f, far);
        hedge = Mixf(hedge, 5.0f * inv_s, far);
        tone = Mixf(tone, 0.02f, hedge);
        const float modulated = albedo0 * (1.0f + contrast * (2.0f * tone - 1.0f));
        const float albedo = sg[k] > 0.0f ? modulated : albedo0;
        Lg[k] = albedo * irr * (tt0 + fk * dtt) + (ta0 + fk * dta);
      }
    }
  }
  for (int li = 0; li < num_layers_; ++li) {
    const Layer& l = layers_[li];
    const bool below = l.hc < 0.0f;
    // Sky cells see only the layers above (below ones only tint the covered ground),
    // ground cells only those below; without ground every layer draws over the sky.
    if (kRegion == kSky && below && terrain_ > 0 && above_ground_) continue;
    if (kRegion == kGround && !below) continue;
    const bool to_ground = kTerrain && below;
    float* dst = to_ground ? Lg : Ls;
    const float* tl = t0 + kLayerTerms0 + kPerLayer * li;
    const float* dl = dt + kLayerTerms0 + kPerLayer * li;
    if (l.cumulus) {
      CumulusLayer(l, r0, dr, sg, sky, tl, dl, n, kTerrain, dst);
      continue;
    }
    const float t_0 = tl[0], dtr = dl[0], a_0 = tl[1], da = dl[1], f_0 = tl[2], df = dl[2];
    const float hc = l.hc, inv_tile = l.inv_tile, off_x = l.off_x, off_y = l.off_y;
    const float thr = l.threshold, inv_2soft = l.inv_2soft, contrast_c = l.contrast;
    const uint32_t* tex = tex_;
    constexpr int N = kCloudTexSize;
#pragma omp simd
    for (int k = 0; k < n; ++k) {
      const float fk = float(k);
      const float rx = rx0 + fk * drx, ry = ry0 + fk * dry, rz = rz0 + fk * drz;
      bool hit = hc * rz > 0.0f;
      const float sc = hc / (hit ? rz : 1.0f);
      if constexpr (kTerrain) hit = hit & !((sg[k] > 0.0f) & (sc > sg[k]));
      // Bilinear tap of the periodic RG8 texture (texel centres at (i + 0.5)/N).
      const float s = Bounded(((camx + sc * rx) * inv_tile + off_x) * N - 0.5f);
      const float t = Bounded(((camy + sc * ry) * inv_tile + off_y) * N - 0.5f);
      float nr, ng;
      CloudTap(tex, s, t, &nr, &ng);
      // Where the pattern gets finer than a pixel it fades to its mean cover (no sparkle).
      const float fade = f_0 + fk * df;
      float dens = Clamp01(0.5f + (nr - thr) * inv_2soft);
      dens = Mixf(dens, 1.0f - thr, fade);
      const float g = Mixf(ng, 0.5f, fade);
      const float lc =
          sky[k] * (1.0f + contrast_c * (1.0f + (2.0f * g - 1.0f) * 0.5f)) * (t_0 + fk * dtr) +
          (a_0 + fk * da);
      dst[k] = Mixf(dst[k], lc, hit ? dens : 0.0f);
    }
  }
#pragma omp simd
  for (int k = 0; k < n; ++k) L[k] = kTerrain ? Mixf(Ls[k], Lg[k], cov[k]) : Ls[k];
}

template <int kRegion, bool kCurved>
void BackgroundSample::SpanAny(const float* r0, const float* dr, const float* t0, const float* dt,
                               int n, bool sun, float* L) const {
  if (n == kCellPx)
    Span<kRegion, kCurved, kCellPx>(r0, dr, t0, dt, n, sun, L);
  else
    Span<kRegion, kCurved, 0>(r0, dr, t0, dt, n, sun, L);
}

void BackgroundSample::Row(int y, float* L) const {
  const int nt = NumTerms();
  const int j = y / kCellPx;
  const float v0 = float(j * kCellPx) - 0.5f,
              v1 = float(std::min((j + 1) * kCellPx, height_)) - 0.5f;
  const float wv = (float(y) - v0) / (v1 - v0);
  // The terms at this row's crossings of the vertex columns.
  const size_t nv = static_cast<size_t>(gx_ + 1) * nt;
  const float* g0 = &grid_[static_cast<size_t>(j) * nv];
  const float* g1 = g0 + nv;
  alignas(64) float rowv[(kMaxImageSide / kCellPx + 2) * kMaxTerms];
#pragma omp simd
  for (size_t t = 0; t < nv; ++t) rowv[t] = Mixf(g0[t], g1[t], wv);
  const glm::vec3 dr = R_[0] / fx_;
  const glm::vec3 rrow = R_ * glm::vec3(-cx_ / fx_, (float(y) - cy_) / fy_, 1.0f);
  const float drv[3] = {dr.x, dr.y, dr.z};
  float t0[kMaxTerms], dt[kMaxTerms];
  for (int i = 0; i < gx_; ++i) {
    const float* a = rowv + static_cast<size_t>(i) * nt;
    const float* b = a + nt;
    const int x0 = i * kCellPx, n = std::min(kCellPx, width_ - x0);
    const float u0 = float(x0) - 0.5f, u1 = float(std::min(x0 + kCellPx, width_)) - 0.5f;
    const float inv = 1.0f / (u1 - u0);
    for (int t = 0; t < nt; ++t) {
      dt[t] = (b[t] - a[t]) * inv;
      t0[t] = a[t] + dt[t] * 0.5f;  // first pixel centre is half a pixel past the vertex
    }
    const glm::vec3 r0 = rrow + float(x0) * dr;
    const float r0v[3] = {r0.x, r0.y, r0.z};
    float* out = L + x0;
    const bool sun = sun_cell_[static_cast<size_t>(j) * gx_ + i] != 0;
    switch (region_[static_cast<size_t>(j) * gx_ + i]) {
      case kSky:
        SpanAny<kSky, false>(r0v, drv, t0, dt, n, sun, out);
        break;
      case kGround:
        if (terrain_ == 2)
          SpanAny<kGround, true>(r0v, drv, t0, dt, n, sun, out);
        else
          SpanAny<kGround, false>(r0v, drv, t0, dt, n, sun, out);
        break;
      default:
        if (terrain_ == 2)
          SpanAny<kMixed, true>(r0v, drv, t0, dt, n, sun, out);
        else
          SpanAny<kMixed, false>(r0v, drv, t0, dt, n, sun, out);
        break;
    }
  }
}

float BackgroundSample::At(double u, double v) const {
  const glm::dmat3 R(R_);
  const glm::dvec3 r = R * glm::dvec3((u - cx_) / fx_, (v - cy_) / fy_, 1.0);
  float t0[kMaxTerms], dt[kMaxTerms] = {};
  Terms(glm::normalize(r), t0);
  const float r0[3] = {float(r.x), float(r.y), float(r.z)}, dr[3] = {0, 0, 0};
  float L = 0;
  if (terrain_ == 2 && above_ground_)
    Span<kMixed, true, 0>(r0, dr, t0, dt, 1, analytic_, &L);
  else if (terrain_ == 1 && above_ground_)
    Span<kMixed, false, 0>(r0, dr, t0, dt, 1, analytic_, &L);
  else
    Span<kSky, false, 0>(r0, dr, t0, dt, 1, analytic_, &L);
  return L;
}

void SensorParams::From(const View& view) {
  const Sensor& s = view.sensor;
  gain = float(s.exposure * s.gain_dn);
  black = float(s.black_level_dn);
  shot = float(s.shot_noise_dn_per_e);
  read2 = float(s.read_noise_dn * s.read_noise_dn);
  prnu = float(s.prnu_sigma);
  dsnu = float(s.dsnu_sigma_dn);
  inv_gamma = float(1.0 / s.gamma);
  vignetting = float(s.vignetting);
  noise = s.noise;
  fpn = s.noise && (s.prnu_sigma > 0 || s.dsnu_sigma_dn > 0);
  gamma = s.gamma != 1.0;
  if (gamma && gamma_table.inv_gamma != inv_gamma) gamma_table.Build(inv_gamma);
  const Intrinsics& k = view.intrinsics;
  fx = float(k.fx);
  fy = float(k.fy);
  cx = float(k.cx);
  cy = float(k.cy);
  const uint64_t fk = Rng::DeriveSeed(view.noise_seed, view.frame_index);
  const uint64_t pk = Rng::DeriveSeed(view.noise_seed ^ 0x9e3779b97f4a7c15ull, 0xf1bull);
  frame_key = uint32_t(fk ^ (fk >> 32));
  pattern_key = uint32_t(pk ^ (pk >> 32));
}

uint8_t GammaQuantizeReference(float v, float inv_gamma) {
  return uint8_t(int(std::pow(v, inv_gamma) * 255.0f + 0.5f));
}

void GammaTable::Build(float new_inv_gamma) {
  inv_gamma = new_inv_gamma;
  threshold[0] = 0;
  threshold[256] = std::numeric_limits<float>::infinity();
  for (int k = 1; k < 256; ++k) {
    // Start from the exact inverse, then walk float by float to the first one the
    // reference maps to k or above (float pow and the inverse differ by ≈ γ ulps).
    float t = float(std::pow((k - 0.5) / 255.0, 1.0 / double(inv_gamma)));
    t = std::clamp(t, 0.0f, 1.0f);
    while (t > 0 && GammaQuantizeReference(std::nextafter(t, 0.0f), inv_gamma) >= k)
      t = std::nextafter(t, 0.0f);
    while (GammaQuantizeReference(t, inv_gamma) < k) t = std::nextafter(t, 2.0f);
    threshold[k] = t;
  }
  // Output at v by the thresholds: the number of them at or below v.
  const auto steps_to = [this](uint32_t bits) {
    float v;
    std::memcpy(&v, &bits, sizeof v);
    return int(std::upper_bound(threshold.begin() + 1, threshold.begin() + 256, v) -
               (threshold.begin() + 1));
  };
  const uint32_t buckets = (kOneBits >> kBucketShift) + 1;
  first.resize(buckets);
  corrections = 0;
  for (uint32_t b = 0; b < buckets; ++b) {
    const uint32_t lo = b << kBucketShift;
    const uint32_t hi = std::min(lo + ((1u << kBucketShift) - 1), kOneBits);
    first[b] = steps_to(lo);
    corrections = std::max(corrections, steps_to(hi) - first[b]);
  }
}

namespace {

template <bool kVignette, bool kNoise, bool kFpn>
void SensorRowT(const SensorParams& p, int y, const float* L, int width, float* dn_out) {
  const float yn = (float(y) - p.cy) / p.fy;
  const uint32_t row = uint32_t(y) << 13;
  // Locals, so that gcc can prove them loop-invariant (see Span).
  const float gain = p.gain, black = p.black, shot = p.shot, read2 = p.read2;
  const float prnu = p.prnu, dsnu = p.dsnu, vignetting = p.vignetting;
  const float cx = p.cx, inv_fx = 1.0f / p.fx;
  const uint32_t frame_key = p.frame_key, pattern_key = p.pattern_key;
#pragma omp simd
  for (int x = 0; x < width; ++x) {
    float S = std::max(L[x] * gain, 0.0f);
    if constexpr (kVignette) {
      const float xn = (float(x) - cx) * inv_fx;
      const float c2 = 1.0f / (1.0f + xn * xn + yn * yn);
      S *= 1.0f - vignetting * (1.0f - c2 * c2);
    }
    float dn = S + black;
    if constexpr (kNoise) {
      const uint32_t q = row | uint32_t(x);
      if constexpr (kFpn) {
        S *= std::max(1.0f + prnu * Noise(q, pattern_key), 0.0f);
        dn = S + black + dsnu * Noise(q, pattern_key ^ 0x5bd1e995u);
      }
      dn += std::sqrt(shot * S + read2) * Noise(q, frame_key);
    }
    dn_out[x] = Clamp01(dn * (1.0f / 255.0f));
  }
}

}  // namespace

void SensorRow(const SensorParams& p, int y, const float* L, int width, uint8_t* out) {
  alignas(64) float buf[kMaxImageSide];
  using Fn = void (*)(const SensorParams&, int, const float*, int, float*);
  static constexpr Fn kFns[8] = {SensorRowT<false, false, false>, SensorRowT<false, true, false>,
                                 SensorRowT<false, false, false>, SensorRowT<false, true, true>,
                                 SensorRowT<true, false, false>,  SensorRowT<true, true, false>,
                                 SensorRowT<true, false, false>,  SensorRowT<true, true, true>};
  const int sel = (p.vignetting > 0 ? 4 : 0) | (p.fpn ? 2 : 0) | (p.noise ? 1 : 0);
  kFns[sel](p, y, L, width, buf);
  if (p.gamma) {
    const GammaTable& table = p.gamma_table;
    if (table.corrections == 1) {
#pragma omp simd
      for (int x = 0; x < width; ++x)
        out[x] = table.Lookup(buf[x], std::integral_constant<int, 1>{});
    } else {
      for (int x = 0; x < width; ++x) out[x] = table(buf[x]);
    }
    return;
  }
#pragma omp simd
  for (int x = 0; x < width; ++x) out[x] = uint8_t(int(buf[x] * 255.0f + 0.5f));
}

}  // namespace daasim::render::internal

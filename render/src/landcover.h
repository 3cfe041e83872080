#pragma once
// Procedural land cover (Terrain::style = landcover): the ground's relative tone at a world
// point, seeded, aperiodic and band-limited by the pixel footprint. Fields are the cells
// of a Voronoi partition of jittered lattice points, taken in domain-warped coordinates so
// that their boundaries bend; a coarser partition (districts) carries the road network on
// its edges and decides where villages and woods cluster. Each field has a class (crop
// with rows of its own spacing and orientation, pasture, woods, water, village) and a
// tone; boundaries get hedgerows / tree lines or grass margins. Value-noise octaves add
// texture from 1.6 to 102 m. Every feature of scale λ fades to its mean once the
// footprint exceeds λ/2 (no moiré); field-scale content fades with the terrain's far term.
// docs/render.md, "Land cover".

#include <cmath>
#include <cstdint>

namespace daasim::render::internal {

// The integer finaliser shared by the terrain hashes and the sensor noise.
inline uint32_t Mix32(uint32_t h) {
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  h *= 0x846CA68Bu;
  h ^= h >> 16;
  return h;
}

struct LandcoverParams {
  float inv_s = 1.0f / 250;  // 1 / field size
  float field_s = 250;       // field size, m
  float inv_district = 1.0f / 1500;
  float district_s = 1500;
  float warp_amp = 60;  // m
  float wk[4][2] = {};  // warp wave vectors, rad/m
  float wp[4] = {};     // warp phases
  uint32_t seed = 0;
  float mean = 0;  // spatial mean of the tone (the far-fade target)
  void Set(float field_size_m, uint32_t seed_in);
};

namespace lc {

inline float U(uint32_t h) { return float(int(h >> 8)) * (1.0f / 16777216.0f); }
inline float Clamp01(float x) { return std::fmin(std::fmax(x, 0.0f), 1.0f); }
inline float Lerp(float a, float b, float t) { return a + (b - a) * t; }
// Keeps a coordinate inside int range before floor → int.
inline float Bound(float x) { return std::fmin(std::fmax(x, -1.0e8f), 1.0e8f); }
inline uint32_t Cell(int i, int j, uint32_t salt) {
  return Mix32(uint32_t(i) * 73856093u ^ uint32_t(j) * 19349663u ^ salt);
}

// Smooth value noise in [−0.5, 0.5] at lattice coordinates (x, y).
inline float ValueNoise(float x, float y, uint32_t salt) {
  const float fx = std::floor(x), fy = std::floor(y);
  const int i = int(fx), j = int(fy);
  float tx = x - fx, ty = y - fy;
  tx = tx * tx * (3.0f - 2.0f * tx);
  ty = ty * ty * (3.0f - 2.0f * ty);
  const float a = U(Cell(i, j, salt)), b = U(Cell(i + 1, j, salt));
  const float c = U(Cell(i, j + 1, salt)), d = U(Cell(i + 1, j + 1, salt));
  return Lerp(Lerp(a, b, tx), Lerp(c, d, tx), ty) - 0.5f;
}

// Weight of a feature of scale λ seen through footprint fp: 1 while a pixel covers less
// than a quarter of it, 0 once it covers half (it would alias; it shows as its mean).
inline float Band(float lambda, float fp) { return Clamp01(2.0f - 4.0f * fp / lambda); }

// Coverage of a line of width w at distance e from its centre, box-filtered by fp: a
// ramp of width min(w, fp) at the edge, times min(1, w/fp) so the mean is kept.
inline float Line(float e, float w, float fp) {
  const float c = Clamp01((0.5f * (w + fp) - std::fabs(e)) / std::fmin(w, fp));
  return c * std::fmin(1.0f, w / fp);
}

// Nearest and second-nearest jittered lattice points of (gx, gy) (lattice units): the
// nearest point's hash, its squared distance, and the distance to the bisector between
// the two (the edge), in lattice units.
struct Voronoi {
  uint32_t id1, id2;
  float d1, edge;
};
inline Voronoi Nearest(float gx, float gy, uint32_t salt) {
  const float cx = std::floor(gx), cy = std::floor(gy);
  const int ci = int(cx), cj = int(cy);
  float d1 = 1e9f, d2 = 1e9f, p1x = 0, p1y = 0, p2x = 0, p2y = 0;
  uint32_t id1 = 0, id2 = 0;
  for (int dj = -1; dj <= 1; ++dj)
    for (int di = -1; di <= 1; ++di) {
      const uint32_t h = Cell(ci + di, cj + dj, salt);
      const float px = cx + float(di) + 0.05f + 0.9f * float(int(h & 0xFFFFu)) * (1.0f / 65536);
      const float py = cy + float(dj) + 0.05f + 0.9f * float(int(h >> 16)) * (1.0f / 65536);
      const float d = (px - gx) * (px - gx) + (py - gy) * (py - gy);
      const bool nearer = d < d1, second = d < d2;
      d2 = nearer ? d1 : (second ? d : d2);
      p2x = nearer ? p1x : (second ? px : p2x);
      p2y = nearer ? p1y : (second ? py : p2y);
      id2 = nearer ? id1 : (second ? h : id2);
      d1 = nearer ? d : d1;
      p1x = nearer ? px : p1x;
      p1y = nearer ? py : p1y;
      id1 = nearer ? h : id1;
    }
  const float ex = p2x - p1x, ey = p2y - p1y;
  const float inv = 1.0f / std::sqrt(std::fmax(ex * ex + ey * ey, 1e-12f));
  const float edge = ((p2x + p1x) * 0.5f - gx) * ex * inv + ((p2y + p1y) * 0.5f - gy) * ey * inv;
  return {id1, id2, d1, edge};
}

inline uint32_t Pair(uint32_t a, uint32_t b) {
  const uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
  return Mix32(lo ^ (hi * 0x9E3779B1u) ^ 0x5bd1e995u);
}

}  // namespace lc

// Relative tone at world (x, y) for footprint fp (m) and far fade `far` (0 near .. 1:
// only the mean). The albedo is mean_albedo·max(0.04, 1 + 2·field_contrast·tone).
inline float LandcoverTone(float x, float y, float fp, float far, const LandcoverParams& p) {
  using namespace lc;
  fp = std::fmax(fp, 1e-3f);
  // Domain warp: two waves per axis at 4 and 1.7 field sizes, seeded directions.
  const float wx = x + p.warp_amp * (std::sin(p.wk[0][0] * x + p.wk[0][1] * y + p.wp[0]) +
                                     0.5f * std::sin(p.wk[1][0] * x + p.wk[1][1] * y + p.wp[1]));
  const float wy = y + p.warp_amp * (std::sin(p.wk[2][0] * x + p.wk[2][1] * y + p.wp[2]) +
                                     0.5f * std::sin(p.wk[3][0] * x + p.wk[3][1] * y + p.wp[3]));
  const Voronoi f = Nearest(Bound(wx * p.inv_s), Bound(wy * p.inv_s), p.seed ^ 0x1234567u);
  const Voronoi d =
      Nearest(Bound(wx * p.inv_district), Bound(wy * p.inv_district), p.seed ^ 0x7654321u);
  const float field_edge = f.edge * p.field_s, district_edge = d.edge * p.district_s;
  // District kind: villages (near the district's centre), wooded, or open farmland.
  const float du = U(Mix32(d.id1 ^ 0xA1u));
  const bool village = du < 0.15f && d.d1 < 0.12f;
  const float woods_p = du < 0.35f ? 0.45f : 0.07f;
  const float c = U(Mix32(f.id1 ^ 0xB2u)), u2 = U(Mix32(f.id1 ^ 0xC3u));
  const float u3 = U(Mix32(f.id1 ^ 0xD4u)), u4 = U(Mix32(f.id1 ^ 0xE5u));
  const bool water = !village && c < 0.03f;
  const bool woods = !village && !water && c < 0.03f + woods_p;
  const bool pasture = !village && !water && !woods && c < 0.33f + woods_p;
  // Texture shared by all classes: value-noise octaves of 1.6 to 102 m, one octave apart,
  // of equal amplitude (equal power per octave: a 1/f² spectrum), each band-limited.
  float tex = 0, n3 = 0, n4 = 0;
  float lam = 1.6f;
  for (int o = 0; o < 7; ++o, lam *= 2.0f) {
    const float il = 1.0f / lam;
    const float n = ValueNoise(x * il + 0.37f * float(o), y * il, p.seed ^ (0x11u * (o + 1)));
    tex += 0.5f * n * Band(lam, fp);
    n4 = o == 1 ? n * Band(lam, fp) : n4;  // 3.2 m: tree crowns
    n3 = o == 3 ? n * Band(lam, fp) : n3;  // 12.8 m: clumps of trees
  }
  // Crop rows: spacing 5–15 m, each field its own orientation.
  const float lambda = 5.0f + 10.0f * u3, th = 6.2831853f * u4;
  const float rows = std::sin(6.2831853f * (x * std::cos(th) + y * std::sin(th)) / lambda);
  const float crop = -0.55f + 1.2f * u2 + 0.1f * rows * Band(lambda, fp) + 0.5f * tex;
  const float grass = -0.25f + 0.5f * u2 + 0.9f * tex;
  const float trees = -0.9f + 0.9f * n4 + 0.6f * n3 + 0.5f * tex;
  // Villages: 14 m plots, roofs bright or dark or gardens, on the district's own grid.
  const float pa = 6.2831853f * U(Mix32(d.id1 ^ 0xF6u));
  const float vx = (x * std::cos(pa) + y * std::sin(pa)) * (1.0f / 14);
  const float vy = (y * std::cos(pa) - x * std::sin(pa)) * (1.0f / 14);
  const float pu = U(Cell(int(std::floor(Bound(vx))), int(std::floor(Bound(vy))), p.seed ^ 0x66u));
  const float plot = pu < 0.3f ? 1.6f : (pu < 0.55f ? -0.5f : -0.1f + 0.6f * tex);
  const float town = Lerp(0.355f - 0.045f, plot, Band(14, fp));
  float tone = water ? -1.3f : (woods ? trees : (pasture ? grass : (village ? town : crop)));
  // Field boundaries: hedgerows / tree lines (3–7 m, dark) on about half, else a 2 m grass
  // margin; farm tracks on a few. None round water or inside villages.
  const uint32_t pair = Pair(f.id1, f.id2);
  const float pu1 = U(pair), pu2 = U(Mix32(pair));
  const bool hedge = pu1 < 0.5f, track = pu1 >= 0.9f;
  const float bw = hedge ? 3.0f + 4.0f * pu2 : (track ? 3.0f : 2.0f);
  const float btone = hedge ? -0.75f + 0.9f * n4 : (track ? 0.9f : -0.15f);
  const float bcov = (water || village) ? 0.0f : Line(field_edge, 2.0f * bw, fp);
  tone = Lerp(tone, btone, bcov);
  // Roads on the district edges (6 m, bright).
  tone = Lerp(tone, 1.4f, Line(district_edge, 12.0f, fp));
  return Lerp(tone, p.mean, far);
}

inline void LandcoverParams::Set(float field_size_m, uint32_t seed_in) {
  field_s = field_size_m;
  inv_s = 1.0f / field_size_m;
  district_s = 6.0f * field_size_m;
  inv_district = 1.0f / district_s;
  warp_amp = 0.08f * field_size_m;  // boundaries nearly straight, roads bend
  seed = seed_in;
  const float lam[4] = {4.0f, 1.7f, 4.0f, 1.7f};
  for (int i = 0; i < 4; ++i) {
    const float a = 6.2831853f * lc::U(Mix32(seed ^ (0x100u + i)));
    const float k = 6.2831853f / (lam[i] * field_size_m);
    wk[i][0] = k * std::cos(a);
    wk[i][1] = k * std::sin(a);
    wp[i] = 6.2831853f * lc::U(Mix32(seed ^ (0x200u + i)));
  }
  // The spatial mean, from 4096 points of a 64-field square at 1 m footprint.
  mean = 0;
  double sum = 0;
  for (int j = 0; j < 64; ++j)
    for (int i = 0; i < 64; ++i)
      sum +=
          LandcoverTone((i + 0.37f) * field_size_m, (j + 0.61f) * field_size_m, 1.0f, 0.0f, *this);
  mean = float(sum / 4096.0);
}

}  // namespace daasim::render::internal

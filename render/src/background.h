#pragma once
// The background (sky, cloud layers, terrain, haze) and the sensor model, evaluated on
// the CPU in vectorised C++. llvmpipe spent ~80 % of a frame in these per-pixel programs;
// here they run as short `omp simd` loops over 32-pixel spans of a row, and GL is left
// with the target tiles only (renderer.cc). Formulas: docs/render.md ("Scene models",
// "Sensor model").

#include <array>
#include <cstdint>
#include <cstring>
#include <glm/glm.hpp>
#include <type_traits>
#include <vector>

#include "daasim/render/view.h"
#include "landcover.h"
#include "sky_model.h"

namespace daasim::render::internal {

// Smooth terms are evaluated on a grid of vertices every kCellPx pixels and interpolated
// bilinearly (the camera ray is affine in (u, v), so it is exact without a grid).
inline constexpr int kCellPx = 32;

// One camera orientation's background (motion blur averages several of them).
class BackgroundSample {
 public:
  // Per-frame set-up: uniforms, the vertex grid of smooth terms, the cell regions.
  void Prepare(const View& view, const glm::dmat3& R_WC, const std::vector<uint32_t>& cloud_tex);

  // Linear radiance of row y (pixel centres v = y, u = 0..width−1) into L.
  void Row(int y, float* L) const;
  // Radiance at one image position with exact (not interpolated) smooth terms.
  float At(double u, double v) const;
  int width() const { return width_; }

 private:
  enum Region : uint8_t { kMixed = 0, kSky = 1, kGround = 2 };
  struct Layer {  // a cloud layer, in far-to-near order
    float hc;     // altitude − camera z
    float inv_tile, off_x, off_y, threshold, inv_2soft, contrast, fade_scale;
    bool cumulus;
    float base, edge;  // cumulus: 1 − base_darkening, edge_brightness
  };
  // Term indices per vertex: sky, airlight, terrain (t, air·(1 − t), footprint fp, far
  // fade, 1/(2·fp)), then per layer (t, air·(1 − t), sub-pixel fade).
  static constexpr int kTerrainTerms = 2, kLayerTerms0 = 7, kPerLayer = 3;
  static constexpr int kMaxTerms = kLayerTerms0 + kPerLayer * View::kMaxCloudLayers;
  int NumTerms() const { return kLayerTerms0 + kPerLayer * num_layers_; }
  void Terms(const glm::dvec3& d_unit, float* out) const;
  // `sun`: the span is near enough to the sun for its disc and glare (analytic sky).
  template <int kRegion, bool kCurved, int kN>
  void Span(const float* r0, const float* dr, const float* t0, const float* dt, int n, bool sun,
            float* L) const;
  template <int kRegion, bool kCurved>
  void SpanAny(const float* r0, const float* dr, const float* t0, const float* dt, int n, bool sun,
               float* L) const;
  void SunRow(const float* r0, const float* dr, int n, float* Ls) const;
  void CumulusLayer(const Layer& l, const float* r0, const float* dr, const float* sg,
                    const float* sky, const float* tl, const float* dl, int n, bool terrain,
                    float* dst) const;

  // Camera and scene constants.
  int width_ = 0, height_ = 0;
  glm::mat3 R_;
  glm::vec3 cam_;
  float fx_ = 1, fy_ = 1, cx_ = 0, cy_ = 0;
  glm::vec3 sun_;
  float sky_h_ = 0, sky_z_ = 0, sky_inv_e0_ = 0, glow_ = 0, inv_glow_ = 0, side_ = 0;
  double beta_ = 0;  // haze extinction per metre (0: no haze)
  int terrain_ = 0;  // 0 none, 1 flat, 2 curved earth
  bool above_ground_ = false;
  float ground_z_ = 0, earth_r_ = 0, field_ = 250, albedo_ = 0, contrast_ = 0, irr_ = 0;
  float sin_h_ = 0, dist_h_ = 0, ramp_inv_ = 0, pix_angle_ = 0;
  uint32_t seed_ = 0;
  bool landcover_ = false;
  LandcoverParams lc_;
  float lc_gain_ = 0;  // 2·field_contrast
  // Analytic sky: the model, its sun disc (radius, radiance, edge ramp) and glare.
  bool analytic_ = false;
  PerezSky perez_;
  float disc_r_ = 0, disc_L_ = 0, disc_ramp_ = 0, glare_ = 0, inv_glare_w_ = 0;
  std::array<Layer, View::kMaxCloudLayers> layers_{};
  int num_layers_ = 0;
  const uint32_t* tex_ = nullptr;
  // Vertex grid: (gx + 1) × (gy + 1) vertices, NumTerms() floats each; cell regions.
  int gx_ = 0, gy_ = 0;
  std::vector<float> grid_;
  std::vector<uint8_t> region_;
  std::vector<uint8_t> sun_cell_;  // per cell: within reach of the disc or glare
  std::vector<double> corner_z_;   // set-up scratch (kept: no allocation per frame)
};

// Unit vector towards the sun in the world frame.
glm::dvec3 SunDirection(const Sun& sun);

// The seeded cloud texture in the layout the background samples: word (i, j) holds the
// RG bytes of texels (i, j) and (i + 1, j) (wrapped), so a bilinear tap is two loads.
std::vector<uint32_t> PackCloudTexture(const std::vector<uint8_t>& rg, int size);

// Gamma and 8-bit quantisation of v in [0, 1], out = round(255·v^(1/γ)), as float
// arithmetic gives it per pixel: the definition GammaTable reproduces.
uint8_t GammaQuantizeReference(float v, float inv_gamma);

// The same mapping without a pow per pixel. out(v) is a step function of v: threshold[k]
// is the smallest float with GammaQuantizeReference ≥ k. A float's top bits index a
// bucket of 2^13 consecutive floats; first[] holds each bucket's output at its start,
// and at most `corrections` steps (1, or 2 for γ below ≈ 0.115) reach the output inside
// it. For v in [0, 1] the result equals GammaQuantizeReference(v, inv_gamma) exactly
// (gamma_table_test); v is clamped to [0, 1] first, NaN to 0.
struct GammaTable {
  static constexpr int kBucketShift = 13;
  static constexpr uint32_t kOneBits = 0x3f800000u;  // 1.0f
  float inv_gamma = 0;                               // what the table was built for (0: none)
  int corrections = 0;
  std::vector<int32_t> first;          // (kOneBits >> kBucketShift) + 1 buckets
  std::array<float, 257> threshold{};  // [0] = 0, [256] = +inf
  void Build(float inv_gamma);
  uint8_t operator()(float v) const { return Lookup(v, corrections); }
  // `steps` fixed at compile time lets gcc vectorise a row of lookups (gathers).
  template <class Steps>
  uint8_t Lookup(float v, Steps steps) const {
    v = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f;  // also -0 and NaN to +0
    uint32_t u;
    std::memcpy(&u, &v, sizeof u);
    int k = first[u >> kBucketShift];
    for (int i = 0; i < steps; ++i) k += threshold[k + 1] <= v ? 1 : 0;
    return static_cast<uint8_t>(k);
  }
};

// Sensor model constants for a frame (docs/render.md, "Sensor model").
struct SensorParams {
  float gain = 200, black = 4, shot = 0.02f, read2 = 1;
  float prnu = 0, dsnu = 0, inv_gamma = 1, vignetting = 0;
  bool noise = true, fpn = false, gamma = false;
  float fx = 1, fy = 1, cx = 0, cy = 0;
  uint32_t frame_key = 0, pattern_key = 0;
  GammaTable gamma_table;  // rebuilt only when the gamma changes
  void From(const View& view);
};

// Radiance row → 8-bit row y (shot and read noise, fixed pattern, gamma, quantisation).
void SensorRow(const SensorParams& p, int y, const float* L, int width, uint8_t* out);

}  // namespace daasim::render::internal

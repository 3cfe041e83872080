#pragma once
// Shared helpers for the render tests: one Renderer per process (context creation is
// slow), a neutral test view, and small generated test shapes.

#include <array>
#include <cmath>
#include <string>

#include "aircraft_models.h"
#include "daasim/core/image.h"
#include "daasim/render/renderer.h"

namespace daasim::render::testing {

inline Renderer& SharedRenderer() {
  static Renderer* r = new Renderer();  // lives for the process; GL teardown at exit is moot
  return *r;
}

inline std::string AssetPath(const std::string& name) {
  return std::string(DAASIM_SOURCE_DIR) + "/assets/models/" + name;
}

inline std::string OutPath(const std::string& name) {
  return std::string(DAASIM_BINARY_DIR) + "/" + name;
}

// The paper's camera: 1024×768, fx ≈ 1064, fy ≈ 1070, level, looking north at 450 m.
inline View PaperView() {
  View v;
  v.R_WC = LookRotation({0, 1, 0});
  v.p_WC = {0, 0, 450};
  return v;
}

// A plain scene for measurements: uniform sky radiance L, no terrain, no clouds, no
// haze, no noise, target lit by ambient only (radiance = albedo · ambient).
inline View FlatView(double sky = 0.6) {
  View v = PaperView();
  v.sky.horizon_radiance = v.sky.zenith_radiance = sky;
  v.sky.sun_glow = 0;
  v.sky.sun_side = 0;
  v.terrain.enabled = false;
  v.atmosphere.haze = false;
  v.sensor.noise = false;
  v.sun.irradiance = 0;
  v.sun.ambient = 1;
  return v;
}

// Unit-radius UV sphere (flat shaded) of the given grey albedo.
inline assets::Mesh SphereMesh(float albedo, int n = 24) {
  assets::Mesh m;
  m.name = "sphere";
  assets::Part p;
  p.material = "grey";
  for (int c = 0; c < 3; ++c) p.base_color[c] = albedo;
  auto pt = [&](int i, int j) {
    const double th = M_PI * i / n, ph = 2 * M_PI * j / n;
    return assets::Vec3{float(std::sin(th) * std::cos(ph)), float(std::cos(th)),
                        float(std::sin(th) * std::sin(ph))};
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const assets::Vec3 a = pt(i, j), b = pt(i + 1, j), c = pt(i + 1, j + 1), d = pt(i, j + 1);
      for (const assets::Vec3& q : {a, b, c, a, c, d}) {
        p.positions.push_back(q);
        p.normals.push_back(q);
      }
    }
  m.parts.push_back(p);
  return m;
}

// A square plate of side 1 in the model x–y plane (normal +z, two-sided in the renderer).
inline assets::Mesh PlateMesh(float albedo) {
  assets::Mesh m;
  m.name = "plate";
  assets::Part p;
  p.material = "grey";
  for (int c = 0; c < 3; ++c) p.base_color[c] = albedo;
  const assets::Vec3 a{-0.5f, -0.5f, 0}, b{0.5f, -0.5f, 0}, c{0.5f, 0.5f, 0}, d{-0.5f, 0.5f, 0};
  for (const assets::Vec3& q : {a, b, c, a, c, d}) {
    p.positions.push_back(q);
    p.normals.push_back({0, 0, 1});
  }
  m.parts.push_back(p);
  return m;
}

std::string WriteTestModel(const assets::Mesh& mesh, const std::string& file);

// Σ (a − b) over a window (radiance images).
double WindowSum(const ImageF& a, const ImageF& b, double u, double v, int half);
// Centroid of (a − b) over a window.
PixelPos WindowCentroid(const ImageF& a, const ImageF& b, double u, double v, int half);

// Writes an 8-bit image as PNG (for people; tiny uncompressed-deflate writer).
void WritePng(const Image8& img, const std::string& path);

}  // namespace daasim::render::testing

#include "daasim/render/renderer.h"

#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>

#include "daasim/core/error.h"
#include "daasim/core/rng.h"
#include "daasim/core/units.h"
#include "daasim/render/gl_context.h"
#include "procedural.h"
#include "shaders.h"

namespace daasim::render {
namespace {

using namespace internal;  // NOLINT: shader locations

constexpr int kPointTile = 64;      // point-model tile, texels per side
constexpr int kMaxInstances = 64;   // point instances per frame (reduce texture width)
constexpr int kMinTileSide = 1024;  // mesh tile; grows on demand
// Grid cell (px) for the per-vertex smooth terms. llvmpipe pays per triangle (setup,
// partly covered 4×4 blocks along the diagonal): 16-px cells cost ~4 ms of a bare frame.
constexpr int kGridCellW = 32;
constexpr int kGridCellH = 32;

GLuint Compile(GLenum type, const std::string& src) {
  GLuint s = glCreateShader(type);
  const char* p = src.c_str();
  glShaderSource(s, 1, &p, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetShaderInfoLog(s, sizeof(log), nullptr, log);
    std::fprintf(stderr, "daasim render: shader compile failed:\n%s\n", log);
    DAASIM_CHECK(false && "shader compile");
  }
  return s;
}

GLuint Link(const std::string& defines, const std::string& vs, const std::string& fs) {
  const std::string head = "#version 450 core\n" + defines;
  GLuint p = glCreateProgram();
  GLuint a = Compile(GL_VERTEX_SHADER, head + vs);
  GLuint b = Compile(GL_FRAGMENT_SHADER, head + "#define FRAGMENT 1\n" + fs);
  glAttachShader(p, a);
  glAttachShader(p, b);
  glLinkProgram(p);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetProgramInfoLog(p, sizeof(log), nullptr, log);
    std::fprintf(stderr, "daasim render: program link failed:\n%s\n", log);
    DAASIM_CHECK(false && "program link");
  }
  glDeleteShader(a);
  glDeleteShader(b);
  return p;
}

struct Texture {
  GLuint id = 0;
  int w = 0, h = 0;
  void Create(GLenum internal, GLenum format, GLenum type, int width, int height, GLenum filter,
              GLenum wrap, const void* data = nullptr, bool mip = false) {
    if (id == 0) glGenTextures(1, &id);
    w = width;
    h = height;
    glBindTexture(GL_TEXTURE_2D, id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, internal, width, height, 0, format, type, data);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER,
                    mip ? GL_LINEAR_MIPMAP_LINEAR : static_cast<GLint>(filter));
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
    if (mip) glGenerateMipmap(GL_TEXTURE_2D);
  }
  ~Texture() {
    if (id) glDeleteTextures(1, &id);
  }
};

struct Framebuffer {
  GLuint id = 0, depth = 0;
  void Attach(const Texture& color, bool with_depth) {
    if (id == 0) glGenFramebuffers(1, &id);
    glBindFramebuffer(GL_FRAMEBUFFER, id);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color.id, 0);
    if (with_depth) {
      if (depth == 0) glGenRenderbuffers(1, &depth);
      glBindRenderbuffer(GL_RENDERBUFFER, depth);
      glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, color.w, color.h);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    }
    DAASIM_CHECK(glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE);
  }
  ~Framebuffer() {
    if (depth) glDeleteRenderbuffers(1, &depth);
    if (id) glDeleteFramebuffers(1, &id);
  }
};

struct GpuMesh {
  std::shared_ptr<const Model> model;
  GLuint vao = 0, vbo = 0;
  GLsizei count = 0;
};

// Projection from camera coordinates (x right, y down, z forward) to a window that covers
// the image-plane rectangle [u0,u1]×[v0,v1] (pixel-centre convention). v maps to GL y
// without a flip: GL row r holds image row r.
glm::mat4 WindowProjection(double u0, double u1, double v0, double v1, const Intrinsics& k,
                           double near, double far) {
  glm::dmat4 P(0.0);
  const double su = 2.0 / (u1 - u0), sv = 2.0 / (v1 - v0);
  P[0][0] = su * k.fx;
  P[2][0] = su * (k.cx - u0) - 1.0;
  P[1][1] = sv * k.fy;
  P[2][1] = sv * (k.cy - v0) - 1.0;
  P[2][2] = (far + near) / (far - near);
  P[3][2] = -2.0 * far * near / (far - near);
  P[2][3] = 1.0;
  return glm::mat4(P);
}

glm::dmat3 Rodrigues(const glm::dvec3& w) {
  const double th = glm::length(w);
  if (th < 1e-15) return glm::dmat3(1.0);
  const glm::dvec3 a = w / th;
  const glm::dmat3 K(glm::dvec3(0, a.z, -a.y), glm::dvec3(-a.z, 0, a.x), glm::dvec3(a.y, -a.x, 0));
  return glm::dmat3(1.0) + std::sin(th) * K + (1 - std::cos(th)) * (K * K);
}

glm::dvec3 SunDirection(const Sun& s) {
  const double az = DegToRad(s.azimuth_deg), el = DegToRad(s.elevation_deg);
  return {std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el)};
}

struct Draw {  // one instance's work this frame
  const GpuMesh* mesh = nullptr;
  glm::mat3 R_CM;
  glm::vec3 t_C;
  float scale = 1;
  double weight = 0;  // mesh weight
  bool point = false, meshpart = false;
  double u0 = 0, u1 = 0, v0 = 0, v1 = 0;  // point tile window
  double near = 0, far = 0;
  int c0 = 0, r0 = 0, cw = 0, rh = 0, ss = 1;  // mesh ROI
  double u = 0, v = 0;                         // projected origin
  double sigma = 0.5;
  int reduce_index = 0;
  int pos_n = 1;
  int rect_x0 = 0, rect_y0 = 0, rect_x1 = 0, rect_y1 = 0;  // pixels redrawn
  int atlas_x = 0, psf_r = 0;
  std::array<glm::vec2, 32> pos;
};

}  // namespace

struct Renderer::Impl {
  explicit Impl(const RendererOptions& o)
      : ctx(o.llvmpipe_threads), cache(o.models ? o.models : std::make_shared<ModelCache>()) {
    down_prog = Link("", kFullscreenVs, kDownsampleFs);
    reduce_prog = Link("", kFullscreenVs, kReduceFs);
    glGenVertexArrays(1, &empty_vao);
    glGenVertexArrays(1, &grid_vao);
    glGenBuffers(1, &cell_vbo);
    glBindVertexArray(grid_vao);
    glBindBuffer(GL_ARRAY_BUFFER, cell_vbo);
    glEnableVertexAttribArray(0);
    glVertexAttribIPointer(0, 1, GL_INT, sizeof(int), nullptr);
    glVertexAttribDivisor(0, 1);
    glBindVertexArray(0);
    bgc_tex.Create(GL_R32F, GL_RED, GL_FLOAT, kMaxInstances, 1, GL_NEAREST, GL_CLAMP_TO_EDGE);
    bgc_fb.Attach(bgc_tex, false);
    reduce_tex.Create(GL_RG32F, GL_RG, GL_FLOAT, kMaxInstances, 1, GL_NEAREST, GL_CLAMP_TO_EDGE);
    reduce_fb.Attach(reduce_tex, false);
    point_tile.Create(GL_RG32F, GL_RG, GL_FLOAT, kPointTile, kPointTile, GL_NEAREST,
                      GL_CLAMP_TO_EDGE);
    point_fb.Attach(point_tile, true);
    EnsureMeshTile(kMinTileSide, kMinTileSide);
    EnsureAtlas(256, 256);
    glDisable(GL_CULL_FACE);
    glDisable(GL_DITHER);
    glDisable(GL_BLEND);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
  }
  ~Impl() {
    for (auto& [k, m] : meshes) {
      glDeleteBuffers(1, &m.vbo);
      glDeleteVertexArrays(1, &m.vao);
    }
    glDeleteVertexArrays(1, &empty_vao);
    glDeleteVertexArrays(1, &grid_vao);
    glDeleteBuffers(1, &cell_vbo);
    for (auto& [k, v] : variants)
      for (GLuint p : {v.frame, v.roi, v.mesh, v.centre})
        if (p) glDeleteProgram(p);
    for (GLuint p : {down_prog, reduce_prog}) glDeleteProgram(p);
  }

  // Programs specialised to the view's features (compiled once per feature set).
  struct Variant {
    GLuint frame = 0, roi = 0, mesh = 0, centre = 0;
  };
  // region: 0 any pixel, 1 sky cells (no terrain, layers above the camera), 2 ground
  // cells (terrain covers them, layers below the camera). llvmpipe runs every branch, so
  // splitting the grid this way drops the other half's code.
  const Variant& Programs(const View& v, bool raw, int region = 0) {
    const Sensor& s = v.sensor;
    int terrain = v.terrain.enabled ? (v.terrain.curved_earth ? 2 : 1) : 0;
    if (region == 1) terrain = 0;
    const int clouds = CloudLayers(v, region, nullptr);
    const bool haze = v.atmosphere.haze, noise = s.noise;
    const bool fpn = noise && (s.prnu_sigma > 0 || s.dsnu_sigma_dn > 0);
    const bool gamma = s.gamma != 1.0, vig = s.vignetting > 0, motion = motion_n > 0;
    const uint32_t key = terrain | clouds << 2 | haze << 5 | noise << 6 | fpn << 7 | gamma << 8 |
                         vig << 9 | motion << 10 | raw << 11 | region << 12;
    auto it = variants.find(key);
    if (it != variants.end()) return it->second;
    char def[320];
    std::snprintf(def, sizeof def,
                  "#define TERRAIN %d\n#define NUM_CLOUDS %d\n#define HAZE %d\n#define NOISE %d\n"
                  "#define FPN %d\n#define GAMMA %d\n#define VIGNETTE %d\n#define MOTION %d\n"
                  "#define RAW %d\n#define REGION %d\n",
                  terrain, clouds, haze, noise, fpn, gamma, vig, motion, raw, region);
    const std::string common = kCommonGlsl;
    const std::string scene = common + kSceneGlsl;
    Variant var;
    var.frame = Link(def, scene + kGridVs, scene + kFrameFs);
    var.roi = Link(def, scene + kGridVs, scene + kRoiFs);
    var.mesh = Link(def, kMeshVs, common + kMeshFs);
    if (region == 0)
      var.centre = Link(def, kFullscreenVs, "#define CENTRE_PASS 1\n" + scene + kCentreFs);
    return variants.emplace(key, var).first->second;
  }

  // The cloud layers a region can see, far from the camera first; returns their count.
  static int CloudLayers(const View& view, int region, std::array<int, 4>* out) {
    std::array<int, View::kMaxCloudLayers> order{};
    int n = 0;
    for (int i = 0; i < static_cast<int>(view.clouds.size()); ++i) {
      const bool above = view.clouds[i].altitude_m > view.p_WC.z;
      if (region == 0 || (region == 1) == above) order[n++] = i;
    }
    auto far_of = [&](int i) { return std::abs(view.clouds[i].altitude_m - view.p_WC.z); };
    for (int i = 1; i < n; ++i)  // insertion sort, at most 4 layers
      for (int j = i; j > 0 && far_of(order[j]) > far_of(order[j - 1]); --j)
        std::swap(order[j], order[j - 1]);
    if (out) *out = order;
    return n;
  }

  void EnsureMeshTile(int w, int h) {
    if (mesh_tile.w >= w && mesh_tile.h >= h) return;
    w = std::max(w, mesh_tile.w);
    h = std::max(h, mesh_tile.h);
    mesh_tile.Create(GL_RG32F, GL_RG, GL_FLOAT, w, h, GL_NEAREST, GL_CLAMP_TO_EDGE);
    mesh_fb.Attach(mesh_tile, true);
  }

  void EnsureAtlas(int w, int h) {
    if (atlas.w >= w && atlas.h >= h) return;
    w = std::max(w, atlas.w);
    h = std::max(h, atlas.h);
    atlas.Create(GL_RG32F, GL_RG, GL_FLOAT, w, h, GL_NEAREST, GL_CLAMP_TO_EDGE);
    atlas_fb.Attach(atlas, false);
  }

  void EnsureFrame(int w, int h, bool raw) {
    Texture& t = raw ? outf : out8;
    Framebuffer& fb = raw ? outf_fb : out8_fb;
    if (t.w == w && t.h == h) return;
    if (raw) {
      t.Create(GL_R32F, GL_RED, GL_FLOAT, w, h, GL_NEAREST, GL_CLAMP_TO_EDGE);
    } else {
      t.Create(GL_R8, GL_RED, GL_UNSIGNED_BYTE, w, h, GL_NEAREST, GL_CLAMP_TO_EDGE);
    }
    fb.Attach(t, false);
  }

  void EnsureScene(uint64_t seed) {
    if (have_scene && scene_seed == seed) return;
    const std::vector<uint8_t> c = MakeCloudTexture(seed);
    cloud_tex.Create(GL_RG8, GL_RG, GL_UNSIGNED_BYTE, kCloudTexSize, kCloudTexSize, GL_LINEAR,
                     GL_REPEAT, c.data(), false);
    scene_seed = seed;
    have_scene = true;
  }

  const GpuMesh& Mesh(const std::string& path) {
    std::shared_ptr<const Model> model = cache->Get(path);
    auto it = meshes.find(model.get());
    if (it != meshes.end()) return it->second;
    GpuMesh g;
    g.model = model;
    glGenVertexArrays(1, &g.vao);
    glGenBuffers(1, &g.vbo);
    glBindVertexArray(g.vao);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
    glBufferData(GL_ARRAY_BUFFER, model->vertices.size() * sizeof(ModelVertex),
                 model->vertices.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(ModelVertex),
                          reinterpret_cast<void*>(offsetof(ModelVertex, position)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(ModelVertex),
                          reinterpret_cast<void*>(offsetof(ModelVertex, normal)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, sizeof(ModelVertex),
                          reinterpret_cast<void*>(offsetof(ModelVertex, albedo)));
    glBindVertexArray(0);
    g.count = static_cast<GLsizei>(model->vertices.size());
    return meshes.emplace(model.get(), std::move(g)).first->second;
  }

  void SetCommon(const View& view) {
    const glm::vec3 s(SunDirection(view.sun));
    glUniform3fv(kLocSunW, 1, &s.x);
    const Sky& k = view.sky;
    glUniform4f(kLocSkyA, float(k.horizon_radiance), float(k.zenith_radiance),
                float(1.0 / std::sin(DegToRad(k.horizon_scale_deg))), float(k.sun_glow));
    glUniform4f(kLocSkyB, float(1.0 / (1.0 - std::cos(DegToRad(k.sun_glow_width_deg)))),
                float(k.sun_side), 0.f, 0.f);
    const double beta = view.atmosphere.haze ? 3.912 / (view.atmosphere.visibility_km * 1000.0) : 0;
    glUniform1f(kLocBeta, float(beta));
  }

  // Uniforms of the background + sensor code shared by the frame and ROI programs.
  void SetScene(const View& view, bool raw, int region = 0) {
    SetCommon(view);
    const Intrinsics& k = view.intrinsics;
    const glm::mat3 R(view.R_WC);
    glUniformMatrix3fv(kScR, 1, GL_FALSE, &R[0][0]);
    const glm::vec3 cam(view.p_WC);
    glUniform3fv(kScCam, 1, &cam.x);
    glUniform4f(kScK, float(k.fx), float(k.fy), float(k.cx), float(k.cy));
    const Terrain& t = view.terrain;
    glUniform2f(kScGround, float(t.ground_z_m), float(t.earth_radius_m));
    const double sun_z = std::max(0.0, SunDirection(view.sun).z);
    glUniform4f(kScTerrain, float(t.field_size_m), float(t.mean_albedo), float(t.field_contrast),
                float(view.sun.ambient + view.sun.irradiance * sun_z));
    const double f = std::sqrt(k.fx * k.fy);
    glUniform1f(kScPixAngle, float(1.0 / f));
    glUniform1ui(kScSeed, uint32_t(Rng::DeriveSeed(view.scene_seed, 7)));
    const double h = std::max(view.p_WC.z - t.ground_z_m, 1e-3);
    double sin_h = 0, dist_h = 1e12;
    if (t.curved_earth) {
      const double R_e = t.earth_radius_m;
      sin_h = -std::sqrt(1.0 - std::pow(R_e / (R_e + h), 2));
      dist_h = std::sqrt(h * (2 * R_e + h));
    }

    // Edge ramp width: pixel box (variance 1/12) plus the PSF, as a ramp of equal variance.
    const double sg = view.sensor.psf_sigma_px;
    const double width = std::sqrt(12.0 * (1.0 / 12.0 + sg * sg));
    glUniform4f(kScHorizon, float(sin_h), float(dist_h), float(width), float(f));
    std::array<int, View::kMaxCloudLayers> order{};
    const int n = CloudLayers(view, region, &order);
    std::array<glm::vec4, 4> ca{}, cb{};
    for (int j = 0; j < n; ++j) {
      const CloudLayer& c = view.clouds[order[j]];
      const double tile = c.feature_size_m * kCloudCells;
      Rng r(Rng::DeriveSeed(view.scene_seed, 100 + order[j]));
      ca[j] = glm::vec4(float(c.altitude_m), float(1.0 / tile), float(1.0 - c.coverage),
                        float(c.softness));
      cb[j] = glm::vec4(float(r.Uniform()), float(r.Uniform()), float(c.contrast),
                        float(c.feature_size_m));
    }
    glUniform4fv(kScCloudA, 4, &ca[0].x);
    glUniform4fv(kScCloudB, 4, &cb[0].x);
    const Sensor& s = view.sensor;
    glUniform1f(kScVig, float(s.vignetting));
    glUniform4f(kScGain, float(s.exposure * s.gain_dn), float(s.black_level_dn),
                float(s.shot_noise_dn_per_e), float(s.read_noise_dn * s.read_noise_dn));
    glUniform4f(kScFpn, float(s.prnu_sigma), float(s.dsnu_sigma_dn), float(1.0 / s.gamma),
                s.noise ? 1.f : 0.f);
    const uint64_t fk = Rng::DeriveSeed(view.noise_seed, view.frame_index);
    const uint64_t pk = Rng::DeriveSeed(view.noise_seed ^ 0x9e3779b97f4a7c15ull, 0xf1bull);
    glUniform2ui(kScKeys, uint32_t(fk ^ (fk >> 32)), uint32_t(pk ^ (pk >> 32)));
    glUniform1i(kScRaw, raw ? 1 : 0);
    glUniform1i(kScNumH, motion_n);
    if (motion_n > 0) glUniformMatrix3fv(kScH, motion_n, GL_FALSE, &motion_H[0][0][0]);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, cloud_tex.id);
  }

  // Pixel homographies H_k = K·ΔR_k·K⁻¹ over the exposure (camera rotation ω in C).
  void PlanMotion(const View& view) {
    const Sensor& s = view.sensor;
    const Intrinsics& k = view.intrinsics;
    motion_n = 0;
    if (!(s.exposure_time_s > 0 && glm::length(s.omega_C_radps) > 0)) return;
    motion_n = s.motion_samples;
    const glm::dmat3 K(glm::dvec3(k.fx, 0, 0), glm::dvec3(0, k.fy, 0), glm::dvec3(k.cx, k.cy, 1));
    const glm::dmat3 Ki = glm::inverse(K);
    for (int j = 0; j < motion_n; ++j) {
      const double tau = ((j + 0.5) / motion_n - 0.5) * s.exposure_time_s;
      const glm::dmat3 dR = Rodrigues(s.omega_C_radps * tau);
      motion_H[j] = glm::mat3(K * dR * Ki);
      motion_G[j] = K * glm::transpose(dR) * Ki;
    }
  }

  // Decides per instance: point source, mesh, or both (blend band).
  void Plan(const View& view) {
    const Intrinsics& k = view.intrinsics;
    const Sensor& s = view.sensor;
    const double f = std::sqrt(k.fx * k.fy);
    const glm::dmat3 RcW = glm::transpose(view.R_WC);
    draws_n = 0;
    stats.assign(view.instances.size(), InstanceStats{});
    const double thr = view.target_model.point_threshold_px;
    const double hi = thr * view.target_model.band_ratio;
    int reduce_next = 0, atlas_x = 0, atlas_h = 1;
    for (size_t i = 0; i < view.instances.size(); ++i) {
      const ModelInstance& inst = view.instances[i];
      const GpuMesh& gm = Mesh(inst.model_path);
      const Model& m = *gm.model;
      const double scale = inst.size_m > 0 ? inst.size_m / m.MaxExtent() : inst.scale;
      const glm::dmat3 R_CM = RcW * inst.R_WM;
      const glm::dvec3 t_C = RcW * (inst.p_WM - view.p_WC);
      InstanceStats& st = stats[i];
      st.range_m = glm::length(t_C);
      st.extent_px = f * m.MaxExtent() * scale / std::max(st.range_m, 1e-9);
      Project(view, inst.p_WM, &st.u, &st.v);
      if (draws_n >= kMaxInstances) continue;
      // Bounding-box corners in the camera frame bound the projected silhouette.
      double zmin = 1e300, zmax = -1e300, umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
      for (int c = 0; c < 8; ++c) {
        const glm::dvec3 pm((c & 1) ? m.bbox_max.x : m.bbox_min.x,
                            (c & 2) ? m.bbox_max.y : m.bbox_min.y,
                            (c & 4) ? m.bbox_max.z : m.bbox_min.z);
        const glm::dvec3 pc = R_CM * (pm * scale) + t_C;
        zmin = std::min(zmin, pc.z);
        zmax = std::max(zmax, pc.z);
        if (pc.z > 0) {
          const double u = k.fx * pc.x / pc.z + k.cx, v = k.fy * pc.y / pc.z + k.cy;
          umin = std::min(umin, u);
          umax = std::max(umax, u);
          vmin = std::min(vmin, v);
          vmax = std::max(vmax, v);
        }
      }
      if (zmax <= 0.01) continue;  // behind the camera
      const double near_min = 0.01;
      const bool partial = zmin <= near_min;
      if (partial) {
        umin = -1;
        vmin = -1;
        umax = k.width;
        vmax = k.height;
      }
      Draw& d = draws[draws_n];
      d = Draw{};
      d.mesh = &gm;
      d.R_CM = glm::mat3(R_CM);
      d.t_C = glm::vec3(t_C);
      d.scale = float(scale);
      d.u = st.u;
      d.v = st.v;
      d.near = partial ? near_min : zmin * 0.999;
      d.far = zmax * 1.001 + 1e-3;
      d.weight = partial               ? 1.0
                 : st.extent_px <= thr ? 0.0
                                       : std::clamp((st.extent_px - thr) / (hi - thr), 0.0, 1.0);
      // The point's path during the exposure (for the splat and the ROI margin).
      const int nm = std::max(motion_n, 1);
      double motion = 0;
      for (int j = 0; j < nm; ++j) {
        glm::dvec3 q(st.u, st.v, 1.0);
        if (motion_n > 0) q = motion_G[j] * q;
        d.pos[j] = glm::vec2(q.x / q.z, q.y / q.z);
        motion = std::max(motion, std::hypot(q.x / q.z - st.u, q.y / q.z - st.v));
      }
      for (int j = nm; j < 32; ++j) d.pos[j] = d.pos[0];
      d.pos_n = nm;
      const double sig_geo = 0.25 * std::min(st.extent_px, hi);
      d.sigma = std::max(std::sqrt(s.psf_sigma_px * s.psf_sigma_px + sig_geo * sig_geo), 1e-3);
      const int psf_r = s.psf_sigma_px > 0 ? std::min(23, int(std::ceil(3 * s.psf_sigma_px))) : 0;
      const double margin = std::max(4 * d.sigma, double(psf_r)) + 2 + motion;
      if (umax + margin < -0.5 || umin - margin > k.width - 0.5 || vmax + margin < -0.5 ||
          vmin - margin > k.height - 0.5)
        continue;  // off the image
      st.visible = true;
      d.point = d.weight < 1.0 && reduce_next < kMaxInstances;
      d.meshpart = d.weight > 0.0 || !d.point;
      if (!d.point) d.weight = 1.0;
      st.mesh_weight = d.weight;
      double x0 = umin, x1 = umax, y0 = vmin, y1 = vmax;
      if (d.point) {
        d.reduce_index = reduce_next++;
        const double cu = 0.5 * (umin + umax), cv = 0.5 * (vmin + vmax);
        const double half = 0.51 * std::max({umax - umin, vmax - vmin, 1e-4});
        d.u0 = cu - half;
        d.u1 = cu + half;
        d.v0 = cv - half;
        d.v1 = cv + half;
        for (int j = 0; j < nm; ++j) {
          x0 = std::min(x0, double(d.pos[j].x));
          x1 = std::max(x1, double(d.pos[j].x));
          y0 = std::min(y0, double(d.pos[j].y));
          y1 = std::max(y1, double(d.pos[j].y));
        }
      }
      if (d.meshpart) {
        d.c0 = std::clamp(int(std::floor(umin + 0.5)) - 1, 0, k.width);
        d.r0 = std::clamp(int(std::floor(vmin + 0.5)) - 1, 0, k.height);
        const int c1 = std::clamp(int(std::ceil(umax + 0.5)) + 1, 0, k.width);
        const int r1 = std::clamp(int(std::ceil(vmax + 0.5)) + 1, 0, k.height);
        d.cw = c1 - d.c0;
        d.rh = r1 - d.r0;
        if (d.cw <= 0 || d.rh <= 0) {
          d.meshpart = false;
        } else {
          // Thin parts (wings edge-on) need many samples while the target is small.
          int ss = std::clamp(int(std::ceil(96.0 / std::max(st.extent_px, 1e-3))),
                              view.target_model.min_supersample, 16);
          ss = std::max(1, std::min(ss, kMinTileSide / std::max(d.cw, d.rh)));
          d.ss = ss;
          EnsureMeshTile(d.cw * ss, d.rh * ss);
          d.atlas_x = atlas_x;
          atlas_x += d.cw;
          atlas_h = std::max(atlas_h, d.rh);
        }
      }
      d.psf_r = psf_r;
      const double mg = std::max(4 * d.sigma, double(psf_r)) + 1 + motion;
      d.rect_x0 = std::clamp(int(std::floor(x0 - mg)), 0, k.width);
      d.rect_x1 = std::clamp(int(std::ceil(x1 + mg)) + 1, 0, k.width);
      d.rect_y0 = std::clamp(int(std::floor(y0 - mg)), 0, k.height);
      d.rect_y1 = std::clamp(int(std::ceil(y1 + mg)) + 1, 0, k.height);
      ++draws_n;
    }
    EnsureAtlas(atlas_x, atlas_h);
    reduce_used = reduce_next;
  }

  void DrawMesh(const Draw& d, const View& view, const glm::mat4& proj) {
    glUseProgram(cur->mesh);
    SetCommon(view);
    glUniformMatrix4fv(kMeshProj, 1, GL_FALSE, &proj[0][0]);
    glUniformMatrix3fv(kMeshRot, 1, GL_FALSE, &d.R_CM[0][0]);
    glUniform3fv(kMeshTrans, 1, &d.t_C.x);
    glUniform1f(kMeshScale, d.scale);
    const glm::vec3 sunC(glm::transpose(view.R_WC) * SunDirection(view.sun));
    glUniform3fv(kMeshSunC, 1, &sunC.x);
    const glm::mat3 R(view.R_WC);
    glUniformMatrix3fv(kMeshR, 1, GL_FALSE, &R[0][0]);
    glUniform2f(kMeshLight, float(view.sun.ambient), float(view.sun.irradiance));
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glClearColor(0, 0, 0, 0);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glBindVertexArray(d.mesh->vao);
    glDrawArrays(GL_TRIANGLES, 0, d.mesh->count);
    glDisable(GL_DEPTH_TEST);
    glBindVertexArray(empty_vao);
  }

  // Tiles for every target: a fine tile reduced to (Σ L·coverage, Σ coverage)·texel area
  // for point sources; a supersampled ROI tile box-filtered into the atlas for meshes.
  void Tiles(const View& view) {
    const Intrinsics& k = view.intrinsics;
    for (int i = 0; i < draws_n; ++i) {
      const Draw& d = draws[i];
      if (d.point) {
        glBindFramebuffer(GL_FRAMEBUFFER, point_fb.id);
        glViewport(0, 0, kPointTile, kPointTile);
        DrawMesh(d, view, WindowProjection(d.u0, d.u1, d.v0, d.v1, k, d.near, d.far));
        glBindFramebuffer(GL_FRAMEBUFFER, reduce_fb.id);
        glViewport(d.reduce_index, 0, 1, 1);
        glUseProgram(reduce_prog);
        glUniform4f(kRectNdc, 0, 0, 0, 0);
        glUniform2i(kRedN, kPointTile, kPointTile);
        const double area = (d.u1 - d.u0) * (d.v1 - d.v0) / double(kPointTile * kPointTile);
        glUniform1f(kRedArea, float(area));
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, point_tile.id);
        glDrawArrays(GL_TRIANGLES, 0, 3);
      }
      if (d.meshpart) {
        glBindFramebuffer(GL_FRAMEBUFFER, mesh_fb.id);
        glViewport(0, 0, d.cw * d.ss, d.rh * d.ss);
        glEnable(GL_SCISSOR_TEST);
        glScissor(0, 0, d.cw * d.ss, d.rh * d.ss);
        DrawMesh(d, view,
                 WindowProjection(d.c0 - 0.5, d.c0 + d.cw - 0.5, d.r0 - 0.5, d.r0 + d.rh - 0.5, k,
                                  d.near, d.far));
        glDisable(GL_SCISSOR_TEST);
        glBindFramebuffer(GL_FRAMEBUFFER, atlas_fb.id);
        glViewport(d.atlas_x, 0, d.cw, d.rh);
        glUseProgram(down_prog);
        glUniform4f(kRectNdc, 0, 0, 0, 0);
        glUniform2i(kDownOrigin, d.atlas_x, 0);
        glUniform1i(kDownSS, d.ss);
        glUniform1f(kDownWeight, float(d.weight));
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, mesh_tile.id);
        glDrawArrays(GL_TRIANGLES, 0, 3);
      }
    }
  }

  // Groups targets whose redrawn rectangles overlap (up to kRoiMax per group, far to
  // near), so one ROI pass composites all of them; a group beyond kRoiMax overwrites.
  void Cluster() {
    clusters_n = 0;
    std::array<int, kMaxInstances> order{};
    for (int i = 0; i < draws_n; ++i) order[i] = i;
    std::sort(order.begin(), order.begin() + draws_n,
              [&](int a, int b) { return glm::length(draws[a].t_C) > glm::length(draws[b].t_C); });
    for (int oi = 0; oi < draws_n; ++oi) {
      const Draw& d = draws[order[oi]];
      if (d.rect_x1 <= d.rect_x0 || d.rect_y1 <= d.rect_y0) continue;
      ClusterRect r{d.rect_x0, d.rect_y0, d.rect_x1, d.rect_y1, 1, {order[oi]}};
      bool merged = true;
      while (merged) {  // absorb every group this one touches
        merged = false;
        for (int c = 0; c < clusters_n; ++c) {
          ClusterRect& o = clusters[c];
          const bool touch = r.x0 < o.x1 && o.x0 < r.x1 && r.y0 < o.y1 && o.y0 < r.y1;
          if (!touch || o.n + r.n > kRoiMax) continue;
          // Keep far-to-near order: the earlier group's members are farther.
          for (int m = 0; m < r.n; ++m) o.members[o.n + m] = r.members[m];
          o.n += r.n;
          o.x0 = std::min(o.x0, r.x0);
          o.y0 = std::min(o.y0, r.y0);
          o.x1 = std::max(o.x1, r.x1);
          o.y1 = std::max(o.y1, r.y1);
          r = o;
          clusters[c] = clusters[--clusters_n];
          merged = true;
          break;
        }
      }
      clusters[clusters_n++] = r;
    }
    for (int c = 0; c < clusters_n; ++c) {
      ClusterRect& cl = clusters[c];
      std::sort(cl.members.begin(), cl.members.begin() + cl.n, [&](int a, int b) {
        return glm::length(draws[a].t_C) > glm::length(draws[b].t_C);
      });
    }
  }

  void SetGrid(const Intrinsics& k) {
    glUniform2i(kGridCells, grid_cx, grid_cy);
    glUniform2f(kGridCell, float(kGridCellW), float(kGridCellH));
    glUniform2f(kGridSize, float(k.width), float(k.height));
  }

  // Sorts the grid cells into sky (1), ground (2) and mixed (0) regions from the ray
  // elevation at their corners, with margins beyond the horizon ramp; uploads the lists.
  void ClassifyCells(const View& view) {
    const Intrinsics& k = view.intrinsics;
    grid_cx = (k.width + kGridCellW - 1) / kGridCellW;
    grid_cy = (k.height + kGridCellH - 1) / kGridCellH;
    const int n = grid_cx * grid_cy;
    corner_z.resize(static_cast<size_t>(grid_cx + 1) * (grid_cy + 1));
    for (int j = 0; j <= grid_cy; ++j)
      for (int i = 0; i <= grid_cx; ++i) {
        const double u = std::min(i * kGridCellW, k.width) - 0.5;
        const double v = std::min(j * kGridCellH, k.height) - 0.5;
        const glm::dvec3 d = view.R_WC * glm::dvec3((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
        corner_z[j * (grid_cx + 1) + i] = d.z / glm::length(d);
      }
    const Terrain& t = view.terrain;
    const double f = std::sqrt(k.fx * k.fy), margin = 2.0 / f;
    const bool ground = t.enabled && view.p_WC.z > t.ground_z_m;
    double up = margin, down = -margin;
    if (ground) {
      const double sg = view.sensor.psf_sigma_px;
      const double ramp = 0.5 * std::sqrt(12.0 * (1.0 / 12.0 + sg * sg)) / f;
      double sin_h = 0;
      if (t.curved_earth) {
        const double h = view.p_WC.z - t.ground_z_m, R_e = t.earth_radius_m;
        sin_h = -std::sqrt(1.0 - std::pow(R_e / (R_e + h), 2));
      }
      up = std::max(0.0, sin_h + ramp) + margin;
      down = sin_h - ramp - margin;
    }
    cells.resize(n);
    region_count = {0, 0, 0};
    std::array<int, 3> fill{};
    std::vector<uint8_t>& reg = cell_region;
    reg.resize(n);
    for (int c = 0; c < n; ++c) {
      const int i = c % grid_cx, j = c / grid_cx;
      double zmin = 1e9, zmax = -1e9;
      for (int dj = 0; dj < 2; ++dj)
        for (int di = 0; di < 2; ++di) {
          const double z = corner_z[(j + dj) * (grid_cx + 1) + i + di];
          zmin = std::min(zmin, z);
          zmax = std::max(zmax, z);
        }
      reg[c] = motion_n > 0 ? 0 : zmin > up ? 1 : zmax < down ? 2 : 0;
      ++region_count[reg[c]];
    }
    region_base = {0, region_count[0], region_count[0] + region_count[1]};
    fill = region_base;
    for (int c = 0; c < n; ++c) cells[fill[reg[c]]++] = c;
    cells_n = n;
  }

  // The cells of each region that a cluster's rectangle touches, appended after the
  // frame's lists (a scissored pass over every cell still pays each cell's vertices and
  // triangle setup); then the whole list is uploaded once.
  void ClusterCells() {
    cells.resize(cells_n);
    for (int c = 0; c < clusters_n; ++c) {
      const ClusterRect& cl = clusters[c];
      const int i0 = cl.x0 / kGridCellW, i1 = std::min((cl.x1 - 1) / kGridCellW, grid_cx - 1);
      const int j0 = cl.y0 / kGridCellH, j1 = std::min((cl.y1 - 1) / kGridCellH, grid_cy - 1);
      for (int region = 0; region < 3; ++region) {
        cluster_base[c][region] = static_cast<int>(cells.size());
        for (int j = j0; j <= j1; ++j)
          for (int i = i0; i <= i1; ++i)
            if (cell_region[j * grid_cx + i] == region) cells.push_back(j * grid_cx + i);
        cluster_count[c][region] = static_cast<int>(cells.size()) - cluster_base[c][region];
      }
    }
    const int total = static_cast<int>(cells.size());
    glBindBuffer(GL_ARRAY_BUFFER, cell_vbo);
    if (total > cell_capacity) {
      cell_capacity = std::max(total, 2 * cell_capacity);
      glBufferData(GL_ARRAY_BUFFER, sizeof(int) * cell_capacity, nullptr, GL_DYNAMIC_DRAW);
    }
    glBufferSubData(GL_ARRAY_BUFFER, 0, sizeof(int) * total, cells.data());
  }

  void DrawCellRange(int base, int count) {
    if (count == 0) return;
    glBindVertexArray(grid_vao);
    glDrawArraysInstancedBaseInstance(GL_TRIANGLES, 0, 6, count, base);
  }
  void DrawCells(int region) { DrawCellRange(region_base[region], region_count[region]); }

  void CentrePass(const View& view) {
    if (reduce_used == 0) return;
    glBindFramebuffer(GL_FRAMEBUFFER, bgc_fb.id);
    glViewport(0, 0, reduce_used, 1);
    glUseProgram(Programs(view, false, 0).centre);
    SetScene(view, false, 0);
    glUniform4f(kRectNdc, 0, 0, 0, 0);
    std::array<glm::vec2, kMaxInstances> c{};
    for (int i = 0; i < draws_n; ++i)
      if (draws[i].point)
        c[draws[i].reduce_index] = glm::vec2(float(draws[i].u), float(draws[i].v));
    glUniform2fv(kCentrePos, kMaxInstances, &c[0].x);
    glBindVertexArray(empty_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }

  void FramePass(const View& view, bool raw) {
    const Intrinsics& k = view.intrinsics;
    ClassifyCells(view);
    Cluster();
    ClusterCells();
    CentrePass(view);
    glBindFramebuffer(GL_FRAMEBUFFER, raw ? outf_fb.id : out8_fb.id);
    glViewport(0, 0, k.width, k.height);
    for (int region = 0; region < 3; ++region) {
      if (region_count[region] == 0) continue;
      glUseProgram(Programs(view, raw, region).frame);
      SetScene(view, raw, region);
      SetGrid(k);
      DrawCells(region);
    }
    if (draws_n == 0) return;
    // Target pixels are drawn again (same grid cells, same programs, scissored): the
    // background and the noise come out identical.
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, atlas.id);
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_2D, reduce_tex.id);
    glActiveTexture(GL_TEXTURE3);
    glBindTexture(GL_TEXTURE_2D, bgc_tex.id);
    glEnable(GL_SCISSOR_TEST);
    const double sg = view.sensor.psf_sigma_px;
    std::array<float, 24> w{};
    int psf_r = 0;
    if (sg > 0) {
      psf_r = std::min(23, int(std::ceil(3 * sg)));
      double sum = 0;
      for (int j = -psf_r; j <= psf_r; ++j) sum += std::exp(-0.5 * j * j / (sg * sg));
      for (int j = 0; j <= psf_r; ++j) w[j] = float(std::exp(-0.5 * j * j / (sg * sg)) / sum);
    } else {
      w[0] = 1;
    }
    for (int c = 0; c < clusters_n; ++c) {
      const ClusterRect& cl = clusters[c];
      std::array<glm::ivec2, kRoiMax> origin{}, size{}, atlas_o{};
      std::array<int, kRoiMax> has_mesh{}, has_point{}, index{};
      std::array<glm::vec2, kRoiMax> centre{};
      std::array<float, kRoiMax> sigma{}, pweight{};
      std::array<glm::vec2, kRoiMax * 32> pos{};
      for (int m = 0; m < cl.n; ++m) {
        const Draw& d = draws[cl.members[m]];
        has_mesh[m] = d.meshpart;
        origin[m] = {d.c0, d.r0};
        size[m] = {d.cw, d.rh};
        atlas_o[m] = {d.atlas_x, 0};
        has_point[m] = d.point;
        index[m] = d.reduce_index;
        centre[m] = glm::vec2(float(d.u), float(d.v));
        sigma[m] = float(d.sigma);
        pweight[m] = float(1.0 - d.weight);
        for (int j = 0; j < 32; ++j) pos[m * 32 + j] = d.pos[j];
      }
      glScissor(cl.x0, cl.y0, cl.x1 - cl.x0, cl.y1 - cl.y0);
      for (int region = 0; region < 3; ++region) {
        if (cluster_count[c][region] == 0) continue;
        glUseProgram(Programs(view, raw, region).roi);
        SetScene(view, raw, region);
        SetGrid(k);
        glUniform1i(kRoiPsfR, psf_r);
        glUniform1fv(kRoiPsfW, 24, w.data());
        glUniform1i(kRoiNumPos, std::max(motion_n, 1));
        glUniform1i(kRoiNum, cl.n);
        glUniform2iv(kRoiOrigin, kRoiMax, &origin[0].x);
        glUniform2iv(kRoiSize, kRoiMax, &size[0].x);
        glUniform2iv(kRoiAtlas, kRoiMax, &atlas_o[0].x);
        glUniform1iv(kRoiHasMesh, kRoiMax, has_mesh.data());
        glUniform1iv(kRoiHasPoint, kRoiMax, has_point.data());
        glUniform1iv(kRoiIndex, kRoiMax, index.data());
        glUniform2fv(kRoiCentre, kRoiMax, &centre[0].x);
        glUniform1fv(kRoiSigma, kRoiMax, sigma.data());
        glUniform1fv(kRoiWeight, kRoiMax, pweight.data());
        glUniform2fv(kRoiPos, kRoiMax * 32, &pos[0].x);
        DrawCellRange(cluster_base[c][region], cluster_count[c][region]);
      }
    }
    glDisable(GL_SCISSOR_TEST);
  }

  void Frame(const View& view, bool raw) {
    view.Validate();
    ctx.MakeCurrent();
    const Intrinsics& k = view.intrinsics;
    EnsureFrame(k.width, k.height, raw);
    EnsureScene(view.scene_seed);
    PlanMotion(view);
    cur = &Programs(view, raw);
    Plan(view);  // may load models: throws before any drawing on bad input
    Tiles(view);
    FramePass(view, raw);
  }

  GlContext ctx;
  std::shared_ptr<ModelCache> cache;
  GLuint down_prog = 0, reduce_prog = 0, empty_vao = 0;
  std::map<uint32_t, Variant> variants;
  const Variant* cur = nullptr;
  Texture out8, outf, reduce_tex, point_tile, mesh_tile, atlas, cloud_tex;
  Framebuffer out8_fb, outf_fb, reduce_fb, point_fb, mesh_fb, atlas_fb;
  bool have_scene = false;
  uint64_t scene_seed = 0;
  std::map<const Model*, GpuMesh> meshes;
  std::array<Draw, kMaxInstances> draws;
  int draws_n = 0;
  struct ClusterRect {
    int x0, y0, x1, y1, n;
    std::array<int, kRoiMax> members;
  };
  std::array<ClusterRect, kMaxInstances> clusters;
  int clusters_n = 0;
  int motion_n = 0;
  int grid_cx = 0, grid_cy = 0;
  GLuint grid_vao = 0, cell_vbo = 0;
  int cell_capacity = 0, cells_n = 0;
  std::array<std::array<int, 3>, kMaxInstances> cluster_base{}, cluster_count{};
  std::vector<int> cells;
  std::vector<uint8_t> cell_region;
  std::vector<double> corner_z;
  std::array<int, 3> region_count{}, region_base{};
  int reduce_used = 0;
  Texture bgc_tex;
  Framebuffer bgc_fb;
  std::array<glm::mat3, 32> motion_H;
  std::array<glm::dmat3, 32> motion_G;
  std::vector<InstanceStats> stats;
};

Renderer::Renderer(RendererOptions options) : impl_(std::make_unique<Impl>(options)) {}
Renderer::~Renderer() = default;

void Renderer::Render(const View& view, Image8* out) {
  impl_->Frame(view, false);
  const Intrinsics& k = view.intrinsics;
  if (!out->SameSize(k.width, k.height)) out->Resize(k.width, k.height);
  glBindFramebuffer(GL_FRAMEBUFFER, impl_->out8_fb.id);
  glReadPixels(0, 0, k.width, k.height, GL_RED, GL_UNSIGNED_BYTE, out->data());
}

void Renderer::RenderRadiance(const View& view, ImageF* out) {
  impl_->Frame(view, true);
  const Intrinsics& k = view.intrinsics;
  if (!out->SameSize(k.width, k.height)) out->Resize(k.width, k.height);
  glBindFramebuffer(GL_FRAMEBUFFER, impl_->outf_fb.id);
  glReadPixels(0, 0, k.width, k.height, GL_RED, GL_FLOAT, out->data());
}

const std::vector<InstanceStats>& Renderer::last_instance_stats() const { return impl_->stats; }
ModelCache& Renderer::models() { return *impl_->cache; }

Image8 RenderView(const View& view) {
  Renderer r;
  Image8 img;
  r.Render(view, &img);
  return img;
}

void WritePgm(const Image8& image, const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw Error("cannot open for writing", "", path);
  std::fprintf(f, "P5\n%d %d\n255\n", image.width(), image.height());
  const size_t n = image.size();
  const bool ok = std::fwrite(image.data(), 1, n, f) == n;
  if (std::fclose(f) != 0 || !ok) throw Error("write failed", "", path);
}

}  // namespace daasim::render

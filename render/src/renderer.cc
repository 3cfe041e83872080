#include "daasim/render/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>

#include "auto_exposure.h"
#include "background.h"
#include "composite.h"
#include "daasim/core/error.h"
#include "daasim/core/parallel.h"
#include "daasim/core/rng.h"
#include "daasim/core/units.h"
#include "daasim/render/gl_context.h"
#include "distortion.h"
#include "procedural.h"
#include "shaders.h"
// Last: it turns the GL names into calls through the loaded table.
#include "gl_api.h"  // NOLINT(build/include_order)

namespace daasim::render {
namespace {

using namespace internal;  // NOLINT: shader locations, background, compositing

constexpr int kPointTile = 64;                      // point-model tile, texels per side
constexpr int kMaxInstances = View::kMaxInstances;  // drawn per frame; reduce texture width
constexpr int kMinTileSide = 1024;                  // mesh tile; grows on demand
constexpr int kMinAtlasSide = 256;                  // mesh ROI atlas at start; grows on demand
constexpr int kMaxMotionSamples = Sensor::kMaxMotionSamples;

// Depth range of a target's tile: the near plane never closer than this (a target that
// reaches it is drawn over the whole frame: the partial case), and the bounding box's
// depth range widened by these factors so its own corners are not clipped.
constexpr double kMinNearM = 0.01;
constexpr double kNearFactor = 0.999, kFarFactor = 1.001, kFarPadM = 1e-3;
// Mesh supersampling: about this many samples along the target's projected extent
// (thin parts such as wings edge-on need them while the target is small), at most
// kMaxSupersample per pixel side.
constexpr double kSupersampleAcrossExtent = 96.0;
constexpr int kMaxSupersample = 16;
// Half-side of the point tile's window over the projected bounding box's larger side:
// 2 % margin so the silhouette never touches the tile edge.
constexpr double kPointWindowHalf = 0.51;
// The point source's geometric blur: σ_geo = e/4 for a projected extent e, capped at the
// top of the blend band (docs/render.md, "Point source").
constexpr double kGeoSigmaPerExtent = 0.25;
// Pixels around the PSF's 4σ (or kernel radius) and the motion: the culling margin and
// the redrawn rectangle's margin.
constexpr double kPsfSigmas = 4.0;
constexpr double kCullMarginPx = 2.0, kRectMarginPx = 1.0;

// One line on stderr with GL's log, then an internal error (shaders are ours).
template <class GetLog>
void CheckGl(GLint ok, const char* what, GetLog get_log) {
  if (ok) return;
  char log[4096];
  get_log(static_cast<GLsizei>(sizeof(log)), log);
  std::fprintf(stderr, "daasim render: %s failed:\n%s\n", what, log);
  DAASIM_CHECK(false && "shader program");
}

GLuint Compile(GLenum type, const std::string& src) {
  GLuint s = glCreateShader(type);
  const char* p = src.c_str();
  glShaderSource(s, 1, &p, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  CheckGl(ok, "shader compile",
          [&](GLsizei n, char* log) { glGetShaderInfoLog(s, n, nullptr, log); });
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
  CheckGl(ok, "program link",
          [&](GLsizei n, char* log) { glGetProgramInfoLog(p, n, nullptr, log); });
  glDeleteShader(a);
  glDeleteShader(b);
  return p;
}

struct Texture {
  GLuint id = 0;
  int w = 0, h = 0;
  void Create(GLenum internal, GLenum format, GLenum type, int width, int height) {
    if (id == 0) glGenTextures(1, &id);
    w = width;
    h = height;
    glBindTexture(GL_TEXTURE_2D, id);
    glTexImage2D(GL_TEXTURE_2D, 0, internal, width, height, 0, format, type, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  // Called by ~Impl under the GL lock, so not a destructor (if Impl() throws, the objects go
  // with the context).
  void Delete() {
    if (id) glDeleteTextures(1, &id);
    id = 0;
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
  void Delete() {
    if (depth) glDeleteRenderbuffers(1, &depth);
    if (id) glDeleteFramebuffers(1, &id);
    id = depth = 0;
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

// One instance's work this frame (Plan fills it; Tiles draws it; BuildComposites maps it).
struct Draw {
  const GpuMesh* mesh = nullptr;
  // Model → camera: x_C = R_CM·(model_scale·x_M) + origin_C_m.
  glm::mat3 R_CM;
  glm::vec3 origin_C_m;          // the model origin in the camera frame
  float model_scale = 1;         // model units → metres
  double near_m = 0, far_m = 0;  // depth range of its tiles
  // Share of the mesh in the blend band: 0 point source only, 1 mesh only.
  double mesh_weight = 0;
  bool has_point = false, has_mesh = false;
  double origin_u_px = 0, origin_v_px = 0;  // projected model origin (unrotated camera)
  // Point source: its tile's image-plane window (pixel-centre coordinates), its texel in
  // the reduce texture, the Gaussian's σ, and the origin's path over the exposure.
  double point_u0_px = 0, point_u1_px = 0, point_v0_px = 0, point_v1_px = 0;
  int reduce_texel = 0;
  double point_sigma_px = 0.5;
  int path_n = 1;
  std::array<glm::vec2, kMaxMotionSamples> path_px;
  // Mesh: its pixel-aligned ROI, samples per pixel side in the tile, first atlas column.
  PixelRect mesh_roi_px;
  int supersample = 1;
  int atlas_col = 0;
  // The pixels its affine map covers (PSF, motion and culling margins included).
  PixelRect composite_px;
};

}  // namespace

struct Renderer::Impl {
  explicit Impl(const RendererOptions& o)
      : ctx(o.llvmpipe_threads),
        cache(o.models ? o.models : std::make_shared<ModelCache>()),
        pool(o.threads) {
    const GlContext::Scope gl = ctx.Use();
    down_prog = Link("", kFullscreenVs, kDownsampleFs);
    reduce_prog = Link("", kFullscreenVs, kReduceFs);
    glGenVertexArrays(1, &empty_vao);
    reduce_tex.Create(GL_RG32F, GL_RG, GL_FLOAT, kMaxInstances, 1);
    reduce_fb.Attach(reduce_tex, false);
    point_tile.Create(GL_RG32F, GL_RG, GL_FLOAT, kPointTile, kPointTile);
    point_fb.Attach(point_tile, true);
    EnsureMeshTile(kMinTileSide, kMinTileSide);
    EnsureAtlas(kMinAtlasSide, kMinAtlasSide);
    glDisable(GL_CULL_FACE);
    glDisable(GL_DITHER);
    glDisable(GL_BLEND);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
  }
  ~Impl() {
    const GlContext::Scope gl = ctx.Use();  // the deletes must reach this renderer's context
    for (auto& [k, m] : meshes) {
      glDeleteBuffers(1, &m.vbo);
      glDeleteVertexArrays(1, &m.vao);
    }
    glDeleteVertexArrays(1, &empty_vao);
    for (auto& [k, p] : mesh_progs) glDeleteProgram(p);
    for (GLuint p : {down_prog, reduce_prog}) glDeleteProgram(p);
    for (Framebuffer* f : {&reduce_fb, &point_fb, &mesh_fb, &atlas_fb}) f->Delete();
    for (Texture* t : {&reduce_tex, &point_tile, &mesh_tile, &atlas}) t->Delete();
  }

  // The target mesh program, compiled once per haze setting (llvmpipe runs every branch
  // of a shader, so unused features are compiled out, not skipped).
  GLuint MeshProgram(const View& v) {
    const int haze = v.atmosphere.haze ? 1 : 0;
    auto it = mesh_progs.find(haze);
    if (it != mesh_progs.end()) return it->second;
    const std::string def = "#define HAZE " + std::to_string(haze) + "\n";
    return mesh_progs.emplace(haze, Link(def, kMeshVs, std::string(kCommonGlsl) + kMeshFs))
        .first->second;
  }

  void EnsureMeshTile(int w, int h) {
    if (mesh_tile.w >= w && mesh_tile.h >= h) return;
    w = std::max(w, mesh_tile.w);
    h = std::max(h, mesh_tile.h);
    mesh_tile.Create(GL_RG32F, GL_RG, GL_FLOAT, w, h);
    mesh_fb.Attach(mesh_tile, true);
  }

  void EnsureAtlas(int w, int h) {
    if (atlas.w >= w && atlas.h >= h) return;
    w = std::max(w, atlas.w);
    h = std::max(h, atlas.h);
    atlas.Create(GL_RG32F, GL_RG, GL_FLOAT, w, h);
    atlas_fb.Attach(atlas, false);
  }

  void EnsureScene(uint64_t seed) {
    if (have_scene && scene_seed == seed) return;
    cloud_tex = PackCloudTexture(MakeCloudTexture(seed), kCloudTexSize);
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
    glUniform1f(kLocBeta, float(view.atmosphere.ExtinctionPerM()));
    if (k.model == SkyModel::kAnalytic) {
      PerezSky p;
      p.Set(k, SunDirection(view.sun));
      glUniform4f(kLocSkyP, float(p.C), float(p.D), float(p.E),
                  float(p.scale * (1.0 + p.A * std::exp(p.B / 0.01))));
    } else {
      glUniform4f(kLocSkyP, 0.f, 0.f, 0.f, 0.f);
    }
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
      motion_R[j] = dR;  // the background of sample j: camera rotation R_WC·dR
      motion_H[j] = K * dR * Ki;
      motion_G[j] = K * glm::transpose(dR) * Ki;
    }
  }

  // Decides per instance: point source, mesh, or both (blend band).
  void Plan(const View& view) {
    psf.Set(view.sensor.psf_sigma_px);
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
      if (zmax <= kMinNearM) continue;  // behind the camera
      const bool partial = zmin <= kMinNearM;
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
      d.origin_C_m = glm::vec3(t_C);
      d.model_scale = float(scale);
      d.origin_u_px = st.u;
      d.origin_v_px = st.v;
      d.near_m = partial ? kMinNearM : zmin * kNearFactor;
      d.far_m = zmax * kFarFactor + kFarPadM;
      d.mesh_weight = partial ? 1.0
                      : st.extent_px <= thr
                          ? 0.0
                          : std::clamp((st.extent_px - thr) / (hi - thr), 0.0, 1.0);
      // The origin's path during the exposure (for the splat and the margins).
      const int nm = std::max(motion_n, 1);
      double motion = 0;
      for (int j = 0; j < nm; ++j) {
        glm::dvec3 q(st.u, st.v, 1.0);
        if (motion_n > 0) q = motion_G[j] * q;
        d.path_px[j] = glm::vec2(q.x / q.z, q.y / q.z);
        motion = std::max(motion, std::hypot(q.x / q.z - st.u, q.y / q.z - st.v));
      }
      for (int j = nm; j < kMaxMotionSamples; ++j) d.path_px[j] = d.path_px[0];
      d.path_n = nm;
      const double sig_geo = kGeoSigmaPerExtent * std::min(st.extent_px, hi);
      d.point_sigma_px =
          std::max(std::sqrt(s.psf_sigma_px * s.psf_sigma_px + sig_geo * sig_geo), 1e-3);
      const int psf_r = psf.radius_px;
      const double margin =
          std::max(kPsfSigmas * d.point_sigma_px, double(psf_r)) + kCullMarginPx + motion;
      if (umax + margin < -0.5 || umin - margin > k.width - 0.5 || vmax + margin < -0.5 ||
          vmin - margin > k.height - 0.5)
        continue;  // off the image
      st.visible = true;
      d.has_point = d.mesh_weight < 1.0 && reduce_next < kMaxInstances;
      d.has_mesh = d.mesh_weight > 0.0 || !d.has_point;
      if (!d.has_point) d.mesh_weight = 1.0;
      st.mesh_weight = d.mesh_weight;
      double x0 = umin, x1 = umax, y0 = vmin, y1 = vmax;
      if (d.has_point) {
        d.reduce_texel = reduce_next++;
        const double cu = 0.5 * (umin + umax), cv = 0.5 * (vmin + vmax);
        const double half = kPointWindowHalf * std::max({umax - umin, vmax - vmin, 1e-4});
        d.point_u0_px = cu - half;
        d.point_u1_px = cu + half;
        d.point_v0_px = cv - half;
        d.point_v1_px = cv + half;
        for (int j = 0; j < nm; ++j) {
          x0 = std::min(x0, double(d.path_px[j].x));
          x1 = std::max(x1, double(d.path_px[j].x));
          y0 = std::min(y0, double(d.path_px[j].y));
          y1 = std::max(y1, double(d.path_px[j].y));
        }
      }
      if (d.has_mesh) {
        PixelRect& roi = d.mesh_roi_px;
        roi.x0 = std::clamp(int(std::floor(umin + 0.5)) - 1, 0, k.width);
        roi.y0 = std::clamp(int(std::floor(vmin + 0.5)) - 1, 0, k.height);
        roi.x1 = std::clamp(int(std::ceil(umax + 0.5)) + 1, 0, k.width);
        roi.y1 = std::clamp(int(std::ceil(vmax + 0.5)) + 1, 0, k.height);
        if (roi.empty()) {
          d.has_mesh = false;
        } else {
          int ss =
              std::clamp(int(std::ceil(kSupersampleAcrossExtent / std::max(st.extent_px, 1e-3))),
                         view.target_model.min_supersample, kMaxSupersample);
          ss = std::max(1, std::min(ss, kMinTileSide / std::max(roi.width(), roi.height())));
          d.supersample = ss;
          EnsureMeshTile(roi.width() * ss, roi.height() * ss);
          d.atlas_col = atlas_x;
          atlas_x += roi.width();
          atlas_h = std::max(atlas_h, roi.height());
        }
      }
      const double mg =
          std::max(kPsfSigmas * d.point_sigma_px, double(psf_r)) + kRectMarginPx + motion;
      d.composite_px.x0 = std::clamp(int(std::floor(x0 - mg)), 0, k.width);
      d.composite_px.x1 = std::clamp(int(std::ceil(x1 + mg)) + 1, 0, k.width);
      d.composite_px.y0 = std::clamp(int(std::floor(y0 - mg)), 0, k.height);
      d.composite_px.y1 = std::clamp(int(std::ceil(y1 + mg)) + 1, 0, k.height);
      ++draws_n;
    }
    EnsureAtlas(atlas_x, atlas_h);
    atlas_used_w = atlas_x;
    atlas_used_h = atlas_x > 0 ? atlas_h : 0;
    reduce_used = reduce_next;
  }

  void DrawMesh(const Draw& d, const View& view, const glm::mat4& proj) {
    glUseProgram(MeshProgram(view));
    SetCommon(view);
    glUniformMatrix4fv(kMeshProj, 1, GL_FALSE, &proj[0][0]);
    glUniformMatrix3fv(kMeshRot, 1, GL_FALSE, &d.R_CM[0][0]);
    glUniform3fv(kMeshTrans, 1, &d.origin_C_m.x);
    glUniform1f(kMeshScale, d.model_scale);
    const glm::vec3 sunC(glm::transpose(view.R_WC) * SunDirection(view.sun));
    glUniform3fv(kMeshSunC, 1, &sunC.x);
    const glm::mat3 R(view.R_WC);
    glUniformMatrix3fv(kMeshR, 1, GL_FALSE, &R[0][0]);
    glUniform2f(kMeshLight, float(view.sun.ambient), float(view.sun.irradiance));
    glUniform2f(kMeshSpec, float(view.aircraft.specular), float(view.aircraft.shininess));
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
      if (d.has_point) {
        glBindFramebuffer(GL_FRAMEBUFFER, point_fb.id);
        glViewport(0, 0, kPointTile, kPointTile);
        DrawMesh(d, view,
                 WindowProjection(d.point_u0_px, d.point_u1_px, d.point_v0_px, d.point_v1_px, k,
                                  d.near_m, d.far_m));
        glBindFramebuffer(GL_FRAMEBUFFER, reduce_fb.id);
        glViewport(d.reduce_texel, 0, 1, 1);
        glUseProgram(reduce_prog);
        glUniform2i(kRedN, kPointTile, kPointTile);
        const double area = (d.point_u1_px - d.point_u0_px) * (d.point_v1_px - d.point_v0_px) /
                            double(kPointTile * kPointTile);
        glUniform1f(kRedArea, float(area));
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, point_tile.id);
        glDrawArrays(GL_TRIANGLES, 0, 3);
      }
      if (d.has_mesh) {
        const PixelRect& roi = d.mesh_roi_px;
        const int ss = d.supersample;
        glBindFramebuffer(GL_FRAMEBUFFER, mesh_fb.id);
        glViewport(0, 0, roi.width() * ss, roi.height() * ss);
        glEnable(GL_SCISSOR_TEST);
        glScissor(0, 0, roi.width() * ss, roi.height() * ss);
        DrawMesh(d, view,
                 WindowProjection(roi.x0 - 0.5, roi.x1 - 0.5, roi.y0 - 0.5, roi.y1 - 0.5, k,
                                  d.near_m, d.far_m));
        glDisable(GL_SCISSOR_TEST);
        glBindFramebuffer(GL_FRAMEBUFFER, atlas_fb.id);
        glViewport(d.atlas_col, 0, roi.width(), roi.height());
        glUseProgram(down_prog);
        glUniform2i(kDownOrigin, d.atlas_col, 0);
        glUniform1i(kDownSS, d.supersample);
        glUniform1f(kDownWeight, float(d.mesh_weight));
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, mesh_tile.id);
        glDrawArrays(GL_TRIANGLES, 0, 3);
      }
    }
  }

  // The target tiles' results back on the CPU: per point instance (Σ L·α, Σ α)·texel
  // area, and the mesh atlas of pixel-averaged (radiance·coverage, coverage).
  void ReadTargets() {
    if (reduce_used > 0) {
      reduce_cpu.resize(static_cast<size_t>(reduce_used) * 2);
      glBindFramebuffer(GL_FRAMEBUFFER, reduce_fb.id);
      glReadPixels(0, 0, reduce_used, 1, GL_RG, GL_FLOAT, reduce_cpu.data());
    }
    if (atlas_used_w > 0) {
      atlas_cpu.resize(static_cast<size_t>(atlas_used_w) * atlas_used_h * 2);
      glBindFramebuffer(GL_FRAMEBUFFER, atlas_fb.id);
      glReadPixels(0, 0, atlas_used_w, atlas_used_h, GL_RG, GL_FLOAT, atlas_cpu.data());
    }
  }

  // Each target becomes an affine map L ← a·L + b over its pixel rectangle: the mesh
  // (PSF-blurred coverage A and premultiplied radiance P: a = 1 − A, b = P) and the point
  // source (b += E · pixel-integrated Gaussian). Maps are applied far to near.
  void BuildComposites() {
    compositor.Clear();
    lens_points.Clear();
    if (draws_n == 0) return;
    std::array<int, kMaxInstances> order{};
    for (int i = 0; i < draws_n; ++i) order[i] = i;
    std::sort(order.begin(), order.begin() + draws_n, [&](int a, int b) {
      return glm::length(draws[a].origin_C_m) > glm::length(draws[b].origin_C_m);
    });
    for (int oi = 0; oi < draws_n; ++oi) {
      const Draw& d = draws[order[oi]];
      if (!compositor.Begin(d.composite_px)) continue;
      if (d.has_mesh) {
        const MeshTile tile{atlas_cpu.data(), atlas_used_w, d.atlas_col, d.mesh_roi_px};
        compositor.SetMesh(tile, psf, motion_H.data(), motion_n);
      }
      if (d.has_point) {
        const double sum_la = reduce_cpu[d.reduce_texel * 2];     // Σ L·α·texel area
        const double sum_a = reduce_cpu[d.reduce_texel * 2 + 1];  // Σ α·texel area
        // The background behind the point, for the unrotated camera.
        const BackgroundSample& centre = motion_n > 0 ? bg_centre : bg[0];
        const double energy =
            (sum_la - sum_a * centre.At(d.origin_u_px, d.origin_v_px)) * (1.0 - d.mesh_weight);
        if (lens_on)  // drawn in the output frame, at the distorted position
          lens.AddPoint(energy, d.point_sigma_px, d.path_px.data(), d.path_n, &lens_points);
        else
          compositor.AddPoint(energy, d.point_sigma_px, d.path_px.data(), d.path_n);
      }
    }
  }

  // One row of linear radiance: with lens distortion, the ideal image resampled and the
  // point sources added; else SceneRow.
  void RadianceRow(int y, float* L, float* tmp) const {
    if (!lens_on) return SceneRow(y, L, tmp);
    lens.Row(y, L);
    lens_points.ApplyRow(y, L);
  }

  // One row of the scene's linear radiance: background (averaged over the exposure's
  // orientations) with the targets composited.
  void SceneRow(int y, float* L, float* tmp) const {
    const int W = bg[0].width();
    if (samples_n == 1) {
      bg[0].Row(y, L);
    } else {
      std::fill(L, L + W, 0.0f);
      for (int k = 0; k < samples_n; ++k) {
        bg[k].Row(y, tmp);
        for (int x = 0; x < W; ++x) L[x] += tmp[x];
      }
      const float inv = 1.0f / float(samples_n);
      for (int x = 0; x < W; ++x) L[x] *= inv;
    }
    compositor.ApplyRow(y, L);
  }

  // Everything up to the radiance rows: validation, target tiles on GL, the background's
  // per-frame set-up.
  void Frame(const View& out_view) {
    out_view.Validate();
    out_width = out_view.intrinsics.width;
    // With distortion the scene is drawn through the ideal pinhole camera (distortion.h).
    lens_on = lens.Prepare(out_view);
    const View& view = lens_on ? lens.ideal_view() : out_view;
    EnsureScene(view.scene_seed);
    PlanMotion(view);
    {
      const GlContext::Scope gl = ctx.Use();  // every GL call of the frame is in here
      Plan(view);  // may load models: throws before any drawing on bad input
      if (draws_n > 0) {
        Tiles(view);
        ReadTargets();
      }
    }
    samples_n = std::max(motion_n, 1);
    if (static_cast<int>(bg.size()) < samples_n) bg.resize(samples_n);
    for (int k = 0; k < samples_n; ++k)
      bg[k].Prepare(view, motion_n > 0 ? view.R_WC * motion_R[k] : view.R_WC, cloud_tex);
    if (reduce_used > 0 && motion_n > 0) bg_centre.Prepare(view, view.R_WC, cloud_tex);
    BuildComposites();
    sensor.From(out_view);
    exposure = out_view.sensor.exposure;
    if (out_view.sensor.auto_exposure.enabled) {
      exposure = ae.Exposure(out_view);
      sensor.gain = float(exposure * out_view.sensor.gain_dn);
    }
    if (lens_on)
      for (size_t i = 0; i < stats.size(); ++i)
        Project(out_view, out_view.instances[i].p_WM, &stats[i].u, &stats[i].v);
  }

  // The frame's set-up, then every row y through write_row(*this, y, L, tmp, out row) on
  // the pool; L and tmp are per-thread scratch rows.
  template <class T, class WriteRow>
  void RenderRows(const View& view, ImageT<T>* out, WriteRow write_row) {
    Frame(view);
    if (lens_on) {  // the ideal image first: the output rows resample it
      ImageF* ideal = &lens.ideal_image();
      pool.ParallelFor(ideal->height(), [this, ideal](int begin, int end) {
        alignas(64) float tmp[kMaxImageSide];
        for (int y = begin; y < end; ++y) SceneRow(y, ideal->row(y), tmp);
      });
    }
    const Intrinsics& k = view.intrinsics;
    if (!out->SameSize(k.width, k.height)) out->Resize(k.width, k.height);
    // One pointer captured: std::function stores it inline (no allocation per frame).
    struct Job {
      const Impl* m;
      ImageT<T>* out;
      WriteRow* write_row;
    } job{this, out, &write_row};
    pool.ParallelFor(k.height, [&job](int begin, int end) {
      alignas(64) float L[kMaxImageSide], tmp[kMaxImageSide];
      for (int y = begin; y < end; ++y) (*job.write_row)(*job.m, y, L, tmp, job.out->row(y));
    });
  }

  GlContext ctx;
  std::shared_ptr<ModelCache> cache;
  WorkerPool pool;
  GLuint down_prog = 0, reduce_prog = 0, empty_vao = 0;
  std::map<int, GLuint> mesh_progs;
  Texture reduce_tex, point_tile, mesh_tile, atlas;
  Framebuffer reduce_fb, point_fb, mesh_fb, atlas_fb;
  bool have_scene = false;
  uint64_t scene_seed = 0;
  std::vector<uint32_t> cloud_tex;
  std::map<const Model*, GpuMesh> meshes;
  std::array<Draw, kMaxInstances> draws;
  int draws_n = 0;
  int motion_n = 0, samples_n = 1;
  int reduce_used = 0, atlas_used_w = 0, atlas_used_h = 0;
  // Per motion sample: the camera's rotation, and the pixel homographies image → rotated
  // (H) and rotated → image (G = K·ΔRᵀ·K⁻¹, the point source's path).
  std::array<glm::dmat3, kMaxMotionSamples> motion_R, motion_H, motion_G;
  std::vector<InstanceStats> stats;
  std::vector<float> reduce_cpu, atlas_cpu;  // the tiles read back (ReadTargets)
  PsfKernel psf;
  Compositor compositor;
  std::vector<internal::BackgroundSample> bg;
  internal::BackgroundSample bg_centre;
  internal::SensorParams sensor;
  int out_width = 0;
  bool lens_on = false;
  internal::LensRemap lens;
  Compositor lens_points;  // the point sources, in the output frame (with distortion)
  internal::AutoExposureState ae;
  double exposure = 1;  // the last frame's (auto exposure's when on)
};

Renderer::Renderer(RendererOptions options) : impl_(std::make_unique<Impl>(options)) {}
Renderer::~Renderer() = default;

void Renderer::Render(const View& view, Image8* out) {
  impl_->RenderRows(view, out, [](const Impl& m, int y, float* L, float* tmp, uint8_t* row) {
    m.RadianceRow(y, L, tmp);
    internal::SensorRow(m.sensor, y, L, m.out_width, row);
  });
  if (view.sensor.auto_exposure.enabled) impl_->ae.Meter(view, *out);
}

void Renderer::RenderRadiance(const View& view, ImageF* out) {
  impl_->RenderRows(view, out, [](const Impl& m, int y, float*, float* tmp, float* row) {
    m.RadianceRow(y, row, tmp);
  });
}

const std::vector<InstanceStats>& Renderer::last_instance_stats() const { return impl_->stats; }
double Renderer::last_exposure() const { return impl_->exposure; }
ModelCache& Renderer::models() { return *impl_->cache; }

Image8 RenderView(const View& view) {
  Renderer r;
  Image8 img;
  r.Render(view, &img);
  return img;
}

}  // namespace daasim::render

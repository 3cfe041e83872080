#include "daasim/render/renderer.h"

#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>

#include "daasim/core/error.h"
#include "daasim/core/parallel.h"
#include "daasim/core/rng.h"
#include "daasim/core/units.h"
#include "daasim/render/gl_context.h"
#include "background.h"
#include "procedural.h"
#include "shaders.h"

namespace daasim::render {
namespace {

using namespace internal;  // NOLINT: shader locations

constexpr int kPointTile = 64;      // point-model tile, texels per side
constexpr int kMaxInstances = 64;   // point instances per frame (reduce texture width)
constexpr int kMinTileSide = 1024;  // mesh tile; grows on demand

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
  CheckGl(ok, "shader compile", [&](GLsizei n, char* log) { glGetShaderInfoLog(s, n, nullptr, log); });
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
  CheckGl(ok, "program link", [&](GLsizei n, char* log) { glGetProgramInfoLog(p, n, nullptr, log); });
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
  int atlas_x = 0;
  std::array<glm::vec2, 32> pos;
};

}  // namespace

struct Renderer::Impl {
  explicit Impl(const RendererOptions& o)
      : ctx(o.llvmpipe_threads),
        cache(o.models ? o.models : std::make_shared<ModelCache>()),
        pool(o.threads) {
    down_prog = Link("", kFullscreenVs, kDownsampleFs);
    reduce_prog = Link("", kFullscreenVs, kReduceFs);
    glGenVertexArrays(1, &empty_vao);
    reduce_tex.Create(GL_RG32F, GL_RG, GL_FLOAT, kMaxInstances, 1);
    reduce_fb.Attach(reduce_tex, false);
    point_tile.Create(GL_RG32F, GL_RG, GL_FLOAT, kPointTile, kPointTile);
    point_fb.Attach(point_tile, true);
    EnsureMeshTile(kMinTileSide, kMinTileSide);
    EnsureAtlas(256, 256);
    glDisable(GL_CULL_FACE);
    glDisable(GL_DITHER);
    glDisable(GL_BLEND);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
  }
  ~Impl() {
    ctx.MakeCurrent();  // the deletes below must reach this renderer's context
    for (auto& [k, m] : meshes) {
      glDeleteBuffers(1, &m.vbo);
      glDeleteVertexArrays(1, &m.vao);
    }
    glDeleteVertexArrays(1, &empty_vao);
    for (auto& [k, p] : mesh_progs) glDeleteProgram(p);
    for (GLuint p : {down_prog, reduce_prog}) glDeleteProgram(p);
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
    const double beta = view.atmosphere.haze ? 3.912 / (view.atmosphere.visibility_km * 1000.0) : 0;
    glUniform1f(kLocBeta, float(beta));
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
      const int psf_r = psf.radius;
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
      const double mg = std::max(4 * d.sigma, double(psf_r)) + 1 + motion;
      d.rect_x0 = std::clamp(int(std::floor(x0 - mg)), 0, k.width);
      d.rect_x1 = std::clamp(int(std::ceil(x1 + mg)) + 1, 0, k.width);
      d.rect_y0 = std::clamp(int(std::floor(y0 - mg)), 0, k.height);
      d.rect_y1 = std::clamp(int(std::ceil(y1 + mg)) + 1, 0, k.height);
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
        glUniform2i(kDownOrigin, d.atlas_x, 0);
        glUniform1i(kDownSS, d.ss);
        glUniform1f(kDownWeight, float(d.weight));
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
    ops.clear();
    op_a.clear();
    op_b.clear();
    if (draws_n == 0) return;
    const int psf_r = psf.radius;
    const std::array<double, 24>& w = psf.weights;
    std::array<int, kMaxInstances> order{};
    for (int i = 0; i < draws_n; ++i) order[i] = i;
    std::sort(order.begin(), order.begin() + draws_n,
              [&](int a, int b) { return glm::length(draws[a].t_C) > glm::length(draws[b].t_C); });
    const int nm = std::max(motion_n, 1);
    for (int oi = 0; oi < draws_n; ++oi) {
      const Draw& d = draws[order[oi]];
      const int rw = d.rect_x1 - d.rect_x0, rh = d.rect_y1 - d.rect_y0;
      if (rw <= 0 || rh <= 0) continue;
      Composite op{d.rect_x0, d.rect_y0, d.rect_x1, d.rect_y1, op_a.size()};
      op_a.resize(op.offset + static_cast<size_t>(rw) * rh, 1.0f);
      op_b.resize(op.offset + static_cast<size_t>(rw) * rh, 0.0f);
      float* a = &op_a[op.offset];
      float* b = &op_b[op.offset];
      if (d.meshpart) {
        // The atlas ROI blurred by the separable PSF over the ROI grown by its radius.
        const int ex0 = d.c0 - psf_r, ey0 = d.r0 - psf_r;
        const int ew = d.cw + 2 * psf_r, eh = d.rh + 2 * psf_r;
        blur_h.assign(static_cast<size_t>(ew) * d.rh * 2, 0.0);
        for (int y = 0; y < d.rh; ++y)
          for (int x = 0; x < d.cw; ++x) {
            const float* src = &atlas_cpu[(static_cast<size_t>(y) * atlas_used_w + d.atlas_x + x) * 2];
            for (int i = -psf_r; i <= psf_r; ++i) {
              double* dst = &blur_h[(static_cast<size_t>(y) * ew + x + psf_r + i) * 2];
              dst[0] += w[std::abs(i)] * src[0];
              dst[1] += w[std::abs(i)] * src[1];
            }
          }
        blur.assign(static_cast<size_t>(ew) * eh * 2, 0.0);
        for (int y = 0; y < d.rh; ++y)
          for (int j = -psf_r; j <= psf_r; ++j)
            for (int x = 0; x < ew; ++x) {
              const double* src = &blur_h[(static_cast<size_t>(y) * ew + x) * 2];
              double* dst = &blur[(static_cast<size_t>(y + psf_r + j) * ew + x) * 2];
              dst[0] += w[std::abs(j)] * src[0];
              dst[1] += w[std::abs(j)] * src[1];
            }
        auto at = [&](int x, int y, double* pa) {
          const int bx = x - ex0, by = y - ey0;
          if (bx < 0 || by < 0 || bx >= ew || by >= eh) return;
          pa[0] += blur[(static_cast<size_t>(by) * ew + bx) * 2];
          pa[1] += blur[(static_cast<size_t>(by) * ew + bx) * 2 + 1];
        };
        for (int y = op.y0; y < op.y1; ++y)
          for (int x = op.x0; x < op.x1; ++x) {
            double pa[2] = {0, 0};
            if (motion_n > 0) {
              for (int k = 0; k < motion_n; ++k) {
                const glm::dvec3 q = motion_H[k] * glm::dvec3(x, y, 1.0);
                at(int(std::floor(q.x / q.z + 0.5)), int(std::floor(q.y / q.z + 0.5)), pa);
              }
              pa[0] /= motion_n;
              pa[1] /= motion_n;
            } else {
              at(x, y, pa);
            }
            const size_t i = static_cast<size_t>(y - op.y0) * rw + (x - op.x0);
            a[i] = float(1.0 - pa[1]);
            b[i] = float(pa[0]);
          }
      }
      if (d.point) {
        const double sx = reduce_cpu[d.reduce_index * 2], sa = reduce_cpu[d.reduce_index * 2 + 1];
        // The background behind the point, for the unrotated camera.
        const internal::BackgroundSample& centre = motion_n > 0 ? bg_centre : bg[0];
        const double energy = (sx - sa * centre.At(d.u, d.v)) * (1.0 - d.weight);
        const double kk = M_SQRT1_2 / d.sigma;
        for (int y = op.y0; y < op.y1; ++y)
          for (int x = op.x0; x < op.x1; ++x) {
            double acc = 0;
            for (int j = 0; j < nm; ++j) {
              const double dx = x - d.pos[j].x, dy = y - d.pos[j].y;
              acc += 0.25 * (std::erf((dx + 0.5) * kk) - std::erf((dx - 0.5) * kk)) *
                     (std::erf((dy + 0.5) * kk) - std::erf((dy - 0.5) * kk));
            }
            b[static_cast<size_t>(y - op.y0) * rw + (x - op.x0)] += float(energy * acc / nm);
          }
      }
      ops.push_back(op);
    }
  }

  // One row of linear radiance: background (averaged over the exposure's orientations)
  // with the targets composited.
  void RadianceRow(int y, float* L, float* tmp) const {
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
    for (const Composite& op : ops) {
      if (y < op.y0 || y >= op.y1) continue;
      const int rw = op.x1 - op.x0;
      const float* a = &op_a[op.offset + static_cast<size_t>(y - op.y0) * rw];
      const float* b = &op_b[op.offset + static_cast<size_t>(y - op.y0) * rw];
      for (int x = 0; x < rw; ++x) L[op.x0 + x] = a[x] * L[op.x0 + x] + b[x];
    }
  }

  // Everything up to the radiance rows: validation, target tiles on GL, the background's
  // per-frame set-up.
  void Frame(const View& view) {
    view.Validate();
    ctx.MakeCurrent();
    EnsureScene(view.scene_seed);
    PlanMotion(view);
    Plan(view);  // may load models: throws before any drawing on bad input
    if (draws_n > 0) {
      Tiles(view);
      ReadTargets();
    }
    samples_n = std::max(motion_n, 1);
    if (static_cast<int>(bg.size()) < samples_n) bg.resize(samples_n);
    for (int k = 0; k < samples_n; ++k)
      bg[k].Prepare(view, motion_n > 0 ? view.R_WC * motion_R[k] : view.R_WC, cloud_tex);
    if (reduce_used > 0 && motion_n > 0) bg_centre.Prepare(view, view.R_WC, cloud_tex);
    BuildComposites();
    sensor.From(view);
  }

  // The frame's set-up, then every row y through write_row(*this, y, L, tmp, out row) on
  // the pool; L and tmp are per-thread scratch rows.
  template <class T, class WriteRow>
  void RenderRows(const View& view, ImageT<T>* out, WriteRow write_row) {
    Frame(view);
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
  std::array<glm::dmat3, 32> motion_R, motion_H, motion_G;
  std::vector<InstanceStats> stats;
  std::vector<float> reduce_cpu, atlas_cpu, op_a, op_b;
  std::vector<double> blur_h, blur;
  struct Composite {
    int x0, y0, x1, y1;
    size_t offset;
  };
  std::vector<Composite> ops;
  // The optics PSF as a discrete normalised kernel (radius ⌈3σ⌉ ≤ 23; σ = 0: identity).
  struct PsfKernel {
    int radius = 0;
    std::array<double, 24> weights{};
    void Set(double sigma) {
      weights = {};
      radius = sigma > 0 ? std::min(23, int(std::ceil(3 * sigma))) : 0;
      if (radius == 0) {
        weights[0] = 1;
        return;
      }
      double sum = 0;
      for (int j = -radius; j <= radius; ++j) sum += std::exp(-0.5 * j * j / (sigma * sigma));
      for (int j = 0; j <= radius; ++j) weights[j] = std::exp(-0.5 * j * j / (sigma * sigma)) / sum;
    }
  } psf;
  std::vector<internal::BackgroundSample> bg;
  internal::BackgroundSample bg_centre;
  internal::SensorParams sensor;
};

Renderer::Renderer(RendererOptions options) : impl_(std::make_unique<Impl>(options)) {}
Renderer::~Renderer() = default;

void Renderer::Render(const View& view, Image8* out) {
  impl_->RenderRows(view, out, [](const Impl& m, int y, float* L, float* tmp, uint8_t* row) {
    m.RadianceRow(y, L, tmp);
    internal::SensorRow(m.sensor, y, L, m.bg[0].width(), row);
  });
}

void Renderer::RenderRadiance(const View& view, ImageF* out) {
  impl_->RenderRows(view, out, [](const Impl& m, int y, float*, float* tmp, float* row) {
    m.RadianceRow(y, row, tmp);
  });
}

const std::vector<InstanceStats>& Renderer::last_instance_stats() const { return impl_->stats; }
ModelCache& Renderer::models() { return *impl_->cache; }

Image8 RenderView(const View& view) {
  Renderer r;
  Image8 img;
  r.Render(view, &img);
  return img;
}

}  // namespace daasim::render

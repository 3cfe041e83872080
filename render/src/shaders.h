#pragma once
// GLSL sources for the target tiles (4.50 core, explicit uniform locations so no lookups
// per frame); the background and the sensor are C++ (background.h). The renderer
// prepends #version and #define HAZE: llvmpipe executes every branch of a shader, so
// unused features are compiled out, not skipped. Every framebuffer stores image row r in
// GL row r (rows top-down in memory), so glReadPixels returns rows in daasim's order.

namespace daasim::render::internal {

// Uniform locations of the sky + haze code the mesh program uses for its airlight.
enum CommonLoc { kLocSunW = 0, kLocSkyA = 1, kLocSkyB = 2, kLocBeta = 3, kLocSkyP = 4 };

inline constexpr const char* kCommonGlsl = R"(
layout(location = 0) uniform vec3 uSunW;   // unit vector towards the sun, world
layout(location = 1) uniform vec4 uSkyA;   // horizon L, (unused), (unused), glow
layout(location = 2) uniform vec4 uSkyB;   // 1/(1 − cos γ0), sun-side brightening
layout(location = 3) uniform float uBeta;  // haze extinction 3.912/V per metre
// Analytic sky (sky_model.h) at the horizon: C, D, E, scale·(1 + A·e^(B/0.01)); scale 0:
// the gradient sky.
layout(location = 4) uniform vec4 uSkyP;

// In-scattered airlight limit: the horizon sky in the ray's azimuth.
float Airlight(vec3 d) {
  float l2 = dot(d.xy, d.xy);
  float cg = l2 > 1e-12 ? dot(d.xy, uSunW.xy) * inversesqrt(l2) : 0.0;
  float gradient = uSkyA.x + uSkyA.w * exp(-(1.0 - cg) * uSkyB.x) + uSkyB.y * 0.5 * (1.0 + cg);
  float perez = uSkyP.w * (1.0 + uSkyP.x * exp(uSkyP.y * acos(clamp(cg, -1.0, 1.0))) +
                           uSkyP.z * cg * cg);
  return uSkyP.w > 0.0 ? perez : gradient;
}
float HazeA(float L, float dist, float air) {
#if HAZE
  float t = exp(-uBeta * dist);
  return L * t + air * (1.0 - t);
#else
  return L;
#endif
}
float Haze(float L, float dist, vec3 d) { return HazeA(L, dist, Airlight(d)); }
)";

// Full-screen triangle (the reduce and downsample passes draw into small viewports).
inline constexpr const char* kFullscreenVs = R"(
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";

enum MeshLoc {
  kMeshProj = 10,
  kMeshRot = 11,
  kMeshTrans = 12,
  kMeshScale = 13,
  kMeshSunC = 14,
  kMeshR = 15,
  kMeshLight = 16,
  kMeshSpec = 17
};

inline constexpr const char* kMeshVs = R"(
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec3 aNrm;
layout(location = 2) in float aAlb;
layout(location = 10) uniform mat4 uProj;
layout(location = 11) uniform mat3 uRot;    // R_CM
layout(location = 12) uniform vec3 uTrans;  // model origin in camera frame
layout(location = 13) uniform float uScale;
out vec3 vPosC;
out vec3 vNrmC;
out float vAlb;
void main() {
  vPosC = uRot * (aPos * uScale) + uTrans;
  vNrmC = uRot * aNrm;
  vAlb = aAlb;
  gl_Position = uProj * vec4(vPosC, 1.0);
}
)";

inline constexpr const char* kMeshFs = R"(
layout(location = 14) uniform vec3 uSunC;   // sun direction in camera frame
layout(location = 15) uniform mat3 uRwc;    // R_WC, for the airlight direction
layout(location = 16) uniform vec2 uLight;  // ambient, sun irradiance
layout(location = 17) uniform vec2 uSpec;   // Blinn-Phong strength (0: matte), shininess
in vec3 vPosC;
in vec3 vNrmC;
in float vAlb;
out vec4 oColor;
void main() {
  vec3 n = normalize(vNrmC);
  vec3 v = normalize(vPosC);
  if (dot(n, v) > 0.0) n = -n;  // two-sided: thin wings are seen from both sides
  float L = vAlb * (uLight.x + uLight.y * max(dot(n, uSunC), 0.0));
  // Sun glint: the half vector between the sun and the eye (−v); only on the lit side.
  vec3 h = normalize(uSunC - v);
  float spec = uLight.y * uSpec.x * pow(max(dot(n, h), 0.0), uSpec.y);
  if (uSpec.x > 0.0 && dot(n, uSunC) > 0.0) L += spec;
  oColor = vec4(Haze(L, length(vPosC), uRwc * v), 1.0, 0.0, 1.0);  // (premultiplied L, coverage)
}
)";

enum DownLoc { kDownOrigin = 10, kDownSS = 11, kDownWeight = 12 };

// Mesh tile → pixel-averaged (radiance·coverage, coverage) in the ROI atlas.
inline constexpr const char* kDownsampleFs = R"(
layout(location = 10) uniform ivec2 uOrigin;   // ROI origin in the atlas
layout(location = 11) uniform int uSS;         // tile texels per pixel side
layout(location = 12) uniform float uWeight;   // mesh weight in the blend band
layout(binding = 0) uniform sampler2D uTile;
out vec4 oColor;
void main() {
  ivec2 base = (ivec2(gl_FragCoord.xy) - uOrigin) * uSS;
  vec2 acc = vec2(0.0);
  for (int j = 0; j < uSS; ++j)
    for (int i = 0; i < uSS; ++i) acc += texelFetch(uTile, base + ivec2(i, j), 0).rg;
  oColor = vec4(acc * (uWeight / float(uSS * uSS)), 0.0, 1.0);
}
)";

enum ReduceLoc { kRedN = 10, kRedArea = 11 };

inline constexpr const char* kReduceFs = R"(
layout(location = 10) uniform ivec2 uN;
layout(location = 11) uniform float uTexelArea;  // image px² per tile texel
layout(binding = 0) uniform sampler2D uTile;
out vec4 oColor;
void main() {
  vec2 acc = vec2(0.0);
  for (int j = 0; j < uN.y; ++j) {
    vec2 row = vec2(0.0);
    for (int i = 0; i < uN.x; ++i) row += texelFetch(uTile, ivec2(i, j), 0).rg;
    acc += row;
  }
  oColor = vec4(acc * uTexelArea, 0.0, 1.0);
}
)";

}  // namespace daasim::render::internal

#pragma once
// GLSL sources (4.50 core, explicit uniform locations so no lookups per frame). The
// renderer prepends #version and feature #defines (TERRAIN, NUM_CLOUDS, HAZE, NOISE, FPN,
// GAMMA, VIGNETTE, MOTION, RAW): llvmpipe executes every branch of a shader, so unused
// features must be compiled out, not skipped. Every
// framebuffer stores image row r in GL row r (rows top-down in memory), so glReadPixels
// returns the image in daasim's row order without a flip.

namespace daasim::render::internal {

// Uniform locations shared by the background and mesh programs (sky + haze).
enum CommonLoc { kLocSunW = 0, kLocSkyA = 1, kLocSkyB = 2, kLocBeta = 3 };

inline constexpr const char* kCommonGlsl = R"(
layout(location = 0) uniform vec3 uSunW;   // unit vector towards the sun, world
layout(location = 1) uniform vec4 uSkyA;   // horizon L, zenith L, 1/sin(e0), glow
layout(location = 2) uniform vec4 uSkyB;   // 1/(1 − cos γ0), sun-side brightening
layout(location = 3) uniform float uBeta;  // haze extinction 3.912/V per metre

// Sky radiance; written with sin(e) = d.z and 1 − cos γ so it needs no asin/acos.
float SkyRadiance(vec3 d) {
  float cg = dot(d, uSunW);
  return uSkyA.y + (uSkyA.x - uSkyA.y) * exp(-max(d.z, 0.0) * uSkyA.z) +
         uSkyA.w * exp(-(1.0 - cg) * uSkyB.x) + uSkyB.y * 0.5 * (1.0 + cg);
}
// In-scattered airlight limit: the horizon sky in the ray's azimuth.
float Airlight(vec3 d) {
  float l2 = dot(d.xy, d.xy);
  float cg = l2 > 1e-12 ? dot(d.xy, uSunW.xy) * inversesqrt(l2) : 0.0;
  return uSkyA.x + uSkyA.w * exp(-(1.0 - cg) * uSkyB.x) + uSkyB.y * 0.5 * (1.0 + cg);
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

enum SceneLoc {
  kScR = 10,
  kScCam = 11,
  kScK = 12,
  kScGround = 14,
  kScTerrain = 15,
  kScPixAngle = 17,
  kScSeed = 18,
  kScHorizon = 19,
  kScCloudA = 20,
  kScCloudB = 24,
  kScVig = 40,
  kScGain = 41,
  kScFpn = 42,
  kScKeys = 43,
  kScRaw = 44,
  kScNumH = 45,
  kScH = 60,
  kRectNdc = 200
};

// Background (sky, clouds, terrain, haze) and the sensor model, shared by the full-frame
// pass and the target ROI passes, so a pixel gets the same value (and noise) in both.
inline constexpr const char* kSceneGlsl = R"(
layout(location = 10) uniform mat3 uR;        // R_WC
layout(location = 11) uniform vec3 uCam;      // p_WC
layout(location = 12) uniform vec4 uK;        // fx, fy, cx, cy
layout(location = 14) uniform vec2 uGround;   // ground z, earth radius
layout(location = 15) uniform vec4 uTerrain;  // field size m, mean albedo, contrast, irradiance
layout(location = 17) uniform float uPixAngle;
layout(location = 18) uniform uint uSeed;
layout(location = 19) uniform vec4 uHorizon;  // sin(horizon elevation), horizon distance, edge width px, f
layout(location = 20) uniform vec4 uCloudA[4];  // altitude, 1/tile_m, threshold, softness
layout(location = 24) uniform vec4 uCloudB[4];  // offset xy, contrast, feature size m
layout(location = 40) uniform float uVig;
layout(location = 41) uniform vec4 uGain;     // exposure·gain, black, K shot, read²
layout(location = 42) uniform vec4 uFpn;      // prnu σ, dsnu σ, 1/gamma, noise on
layout(location = 43) uniform uvec2 uKeys;    // frame key, fixed-pattern key
layout(location = 44) uniform int uRaw;       // 1: write linear radiance (tests)
layout(location = 45) uniform int uNumH;      // motion-blur samples (0 = none)
layout(location = 60) uniform mat3 uH[32];    // pixel homographies over the exposure
layout(binding = 1) uniform sampler2D uCloudTex;

// Integer hash (two multiplies: llvmpipe pays ~10 cycles per 32-bit vector multiply).
uint Mix(uint h) {
  h ^= h >> 16; h *= 0x7FEB352Du; h ^= h >> 15; h *= 0x846CA68Bu; h ^= h >> 16;
  return h;
}
// Uniform in [0, 1). int → float: AVX2 has no unsigned conversion, llvmpipe emulates it.
float Hash(int i, int j, uint salt) {
  return float(int(Mix(uint(i) * 73856093u ^ uint(j) * 19349663u ^ salt ^ uSeed) >> 8)) *
         (1.0 / 16777216.0);
}

// Field patchwork: rows of fields of varying width, hedgerows between them; the detail
// fades to its mean where a pixel covers many fields (footprint fp in metres; far: the
// fade weight smoothstep(0.05, 0.5, fp/S), both smooth and interpolated from the grid).
float FieldTone(vec2 g, float fp, float far) {
  float S = uTerrain.x;
  float gy = g.y / S;
  int j = int(floor(gy));
  float hj = Hash(j, 0, 11u);
  float wj = 0.6 + 0.9 * hj;
  float gx = g.x / (S * wj) + 7.0 * hj;
  int i = int(floor(gx));
  float tone = 0.08 + 0.92 * Hash(i, j, 23u);
  float fx = fract(gx), fy = fract(gy);
  float e = min(min(fx, 1.0 - fx) * wj * S, min(fy, 1.0 - fy) * S);
  float hedge = 1.0 - smoothstep(1.5 - fp, 1.5 + fp, e);
  tone = mix(tone, 0.54, far);
  hedge = mix(hedge, 5.0 / S, far);
  return mix(tone, 0.02, hedge);
}

vec3 RayAt(vec2 pix) { return uR * vec3((pix - uK.zw) / uK.xy, 1.0); }

#define MAXC (NUM_CLOUDS > 0 ? NUM_CLOUDS : 1)
float Transmit(float dist) {
#if HAZE
  return exp(-uBeta * dist);
#else
  return 1.0;
#endif
}
// Distance along the unit ray d to the ground, or −1 where it misses.
float GroundDist(vec3 d) {
  float h = uCam.z - uGround.x;
  float tdist = -1.0;
#if TERRAIN
  if (h > 0.0) {
#if TERRAIN == 2
    float R = uGround.y;
    float b = (R + h) * d.z;
    float c = h * (2.0 * R + h);
    float disc = b * b - c;
    if (b < 0.0 && disc >= 0.0) tdist = c / (-b + sqrt(disc));
#else
    if (d.z < 0.0) tdist = h / -d.z;
#endif
  }
#endif
  return tdist;
}
// The smooth parts of the background (haze transmittance and airlight term, footprint
// fades): computed per grid vertex and interpolated, so no pixel pays for an exp.
// Terrain: (t, air·(1 − t), footprint fp, far fade); cloud layer i: (t, air·(1 − t),
// sub-pixel fade, 0).
vec4 TerrainTerms(vec3 d, float air) {
#if TERRAIN
  float tdist = GroundDist(d);
  float dist = tdist > 0.0 ? tdist : uHorizon.y;
  float fp = tdist > 0.0 ? min(tdist * uPixAngle / max(-d.z, 0.01), 4.0 * uTerrain.x) : 4.0 * uTerrain.x;
  float t = Transmit(dist);
  return vec4(t, air * (1.0 - t), fp, smoothstep(0.05, 0.5, fp / uTerrain.x));
#else
  return vec4(0.0);
#endif
}
vec4 CloudTerms(int i, vec3 d, float air) {
#if NUM_CLOUDS > 0
  float hc = uCloudA[i].x - uCam.z;
  if (hc * d.z <= 0.0) {  // the limit of the terms at the layer's horizon
    float t0 = Transmit(1e30);
    return vec4(t0, air * (1.0 - t0), 1.0, 0.0);
  }
  float dist = hc / d.z;
  float t = Transmit(dist);
  float ratio = dist * uPixAngle / (abs(d.z) * uCloudB[i].w);
  return vec4(t, air * (1.0 - t), clamp(ratio * 4.0 - 0.25, 0.0, 1.0), 0.0);
#else
  return vec4(0.0);
#endif
}

// Parameter s of the ground hit cam + s·r along the ray r (any length), or −1 where it
// misses: r need not be normalised, so the pixel pays no rsqrt.
float GroundParam(vec3 r) {
  float h = uCam.z - uGround.x;
  float s = -1.0;
#if TERRAIN == 2
  float R = uGround.y;
  float b = (R + h) * r.z;
  float c = h * (2.0 * R + h);
  float disc = b * b - dot(r, r) * c;
  if (b < 0.0 && disc >= 0.0) s = c / (-b + sqrt(disc));
#elif TERRAIN == 1
  if (r.z < 0.0) s = h / -r.z;
#endif
  return s;
}

// r: the camera ray (any length); sky, air: SkyRadiance(d) and Airlight(d) of its
// direction d; tt, ct: the terms above, given so the full-frame pass can interpolate
// these smooth functions from the vertex grid.
float Background(vec3 r, float sky, float air, vec4 tt, vec4 ct[MAXC]) {
  float L = sky;
  float sg = -1.0;  // ground hit parameter along r
  float cov = 0.0;
#if TERRAIN
  if (uCam.z - uGround.x > 0.0) {
    sg = GroundParam(r);
#if REGION == 2
    cov = 1.0;  // ground cells lie wholly below the horizon ramp
#else
    // Ground coverage of the pixel across the horizon (anti-aliased with the PSF width).
    float dz = r.z * inversesqrt(dot(r, r));
    cov = clamp(0.5 - (dz - uHorizon.x) * uHorizon.w / uHorizon.z, 0.0, 1.0);
#endif
  }
#endif
  float Lg = 0.0;
#if TERRAIN
  float albedo = uTerrain.y;
  if (sg > 0.0) {
    vec2 g = uCam.xy + sg * r.xy;
    albedo *= 1.0 + uTerrain.z * (2.0 * FieldTone(g, tt.z, tt.w) - 1.0);
  }
  Lg = albedo * uTerrain.w * tt.x + tt.y;
#endif
#if NUM_CLOUDS > 0
  for (int i = 0; i < NUM_CLOUDS; ++i) {
    float hc = uCloudA[i].x - uCam.z;
    if (hc * r.z <= 0.0) continue;
    float sc = hc / r.z;
    if (sg > 0.0 && sc > sg) continue;
    vec2 p = uCam.xy + sc * r.xy;
    // One fixed texture level: llvmpipe samples a varying per-pixel LOD element by
    // element (slow); instead the pattern fades to its mean cover (fade = ct[i].z) where
    // it gets finer than a pixel (no sparkle at the horizon).
    vec2 n = textureLod(uCloudTex, p * uCloudA[i].y + uCloudB[i].xy, 0.0).rg;
    float fade = ct[i].z;
    float dens = clamp(0.5 + (n.r - uCloudA[i].z) / (2.0 * uCloudA[i].w), 0.0, 1.0);
    dens = mix(dens, 1.0 - uCloudA[i].z, fade);
    n.g = mix(n.g, 0.5, fade);
    float Lc = sky * (1.0 + uCloudB[i].z * (1.0 + (2.0 * n.g - 1.0) * 0.5)) * ct[i].x + ct[i].y;
    if (hc > 0.0) L = mix(L, Lc, dens); else Lg = mix(Lg, Lc, dens);
  }
#endif
  return mix(L, Lg, cov);
}

// Everything evaluated at the pixel (centre pass, motion blur).
float BackgroundAt(vec2 pix) {
  vec3 r = RayAt(pix);
  vec3 d = normalize(r);
  float air = Airlight(d);
  vec4 ct[MAXC];
  for (int i = 0; i < MAXC; ++i) ct[i] = CloudTerms(i, d, air);
  return Background(r, SkyRadiance(d), air, TerrainTerms(d, air), ct);
}

#if defined(FRAGMENT) && !defined(CENTRE_PASS)
noperspective in vec3 vRay;   // from the grid vertex shader (exact: the camera ray is affine in u, v)
noperspective in vec2 vSkyAir;
noperspective in vec4 vTer;
noperspective in vec4 vCl[MAXC];

// The pixel's background: interpolated smooth terms, or averaged over the exposure.
float BackgroundHere(vec2 pix) {
#if MOTION
  float L = 0.0;
  for (int k = 0; k < uNumH; ++k) {
    vec3 q = uH[k] * vec3(pix, 1.0);
    L += BackgroundAt(q.xy / q.z);
  }
  return L / float(uNumH);
#else
  return Background(vRay, vSkyAir.x, vSkyAir.y, vTer, vCl);
#endif
}
#endif  // FRAGMENT

// Approximately normal (sum of four uniform bytes: exact mean and variance, tails cut at
// ±3.46σ); a counter-based hash of (pixel, key), so it is the same in every pass.
float Noise(uvec2 q, uint key) {
  // Pixel index (sides ≤ 8192) spread over 32 bits before the key goes in, so two keys
  // do not give shifted copies of one noise field.
  uint h = Mix((((q.y << 13) | q.x) * 0x9E3779B1u) ^ key);
  uint t = (h & 0x00FF00FFu) + ((h >> 8) & 0x00FF00FFu);  // two byte sums at once
  return (float(int((t & 0xFFFFu) + (t >> 16))) - 510.0) * (1.0 / 147.8018267);
}

float SensorOut(float L, vec2 pix) {
#if RAW
  return L;
#else
  float S = max(L * uGain.x, 0.0);
#if VIGNETTE
  vec2 xn = (pix - uK.zw) / uK.xy;
  float c2 = 1.0 / (1.0 + dot(xn, xn));
  S *= 1.0 - uVig * (1.0 - c2 * c2);
#endif
  float dn = S + uGain.y;
#if NOISE
  uvec2 q = uvec2(ivec2(pix + 0.5));  // via int: float → uint is emulated on AVX2
#if FPN
  S *= max(1.0 + uFpn.x * Noise(q, uKeys.y), 0.0);
  dn = S + uGain.y + uFpn.y * Noise(q, uKeys.y ^ 0x5bd1e995u);
#endif
  dn += sqrt(uGain.z * S + uGain.w) * Noise(q, uKeys.x);
#endif
  float y = clamp(dn * (1.0 / 255.0), 0.0, 1.0);
#if GAMMA
  y = pow(y, uFpn.z);
#endif
  return floor(y * 255.0 + 0.5) * (1.0 / 255.0);
#endif
})";

// Full-screen triangle, and a rectangle given in NDC.
inline constexpr const char* kFullscreenVs = R"(
layout(location = 200) uniform vec4 uRectNdc;  // x0, y0, x1, y1; zero = full screen
void main() {
  if (uRectNdc == vec4(0.0)) {
    vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
  } else {
    vec2 p = vec2(gl_VertexID & 1, (gl_VertexID >> 1) & 1);
    gl_Position = vec4(mix(uRectNdc.xy, uRectNdc.zw, p), 0.0, 1.0);
  }
}
)";

// The frame (and, scissored, the target ROIs) is a grid of cells: sky radiance, airlight,
// haze transmittance and the footprint fades are smooth, so they are computed per vertex
// and interpolated (llvmpipe pays for every exp per pixel). Both passes use the same
// grid, so a pixel's value agrees.
enum GridLoc { kGridCells = 201, kGridCell = 202, kGridSize = 203 };
inline constexpr const char* kGridVs = R"(
layout(location = 201) uniform ivec2 uCells;   // cells per row, rows
layout(location = 202) uniform vec2 uCell;     // cell size in pixels
layout(location = 203) uniform vec2 uSizePx;   // image size
noperspective out vec3 vRay;
noperspective out vec2 vSkyAir;
noperspective out vec4 vTer;
noperspective out vec4 vCl[MAXC];
layout(location = 0) in int aCell;            // per instance: the cell drawn
void main() {
  int cell = aCell, corner = gl_VertexID;
  ivec2 c = ivec2(cell % uCells.x, cell / uCells.x);
  const ivec2 offs[6] = ivec2[6](ivec2(0, 0), ivec2(1, 0), ivec2(1, 1), ivec2(0, 0), ivec2(1, 1), ivec2(0, 1));
  vec2 win = min(vec2(c + offs[corner]) * uCell, uSizePx);   // window coordinates
  vec2 pix = win - 0.5;                                       // pixel-centre coordinates
  vRay = RayAt(pix);
  vec3 d = normalize(vRay);
  float air = Airlight(d);
  vSkyAir = vec2(SkyRadiance(d), air);
#if !MOTION
  vTer = TerrainTerms(d, air);
  for (int i = 0; i < MAXC; ++i) vCl[i] = CloudTerms(i, d, air);
#endif
  gl_Position = vec4(win / uSizePx * 2.0 - 1.0, 0.0, 1.0);
}
)";

// Background at each point target's centre (one texel per target), so every ROI
// pixel of a splat uses the same value whatever grid region it lies in.
enum CentreLoc { kCentrePos = 100 };
inline constexpr const char* kCentreFs = R"(
layout(location = 100) uniform vec2 uCentres[64];
out vec4 oColor;
void main() { oColor = vec4(BackgroundAt(uCentres[int(gl_FragCoord.x)]), 0.0, 0.0, 1.0); }
)";

inline constexpr const char* kFrameFs = R"(
out vec4 oColor;
void main() {
  vec2 pix = gl_FragCoord.xy - 0.5;
  oColor = vec4(SensorOut(BackgroundHere(pix), pix), 0.0, 0.0, 1.0);
}
)";

// Up to kRoiMax targets whose pixels overlap are drawn by one ROI pass, far to near.
inline constexpr int kRoiMax = 4;
enum RoiLoc {
  kRoiNum = 100,
  kRoiOrigin = 101,
  kRoiSize = 105,
  kRoiAtlas = 109,
  kRoiHasMesh = 113,
  kRoiHasPoint = 117,
  kRoiIndex = 121,
  kRoiCentre = 125,
  kRoiSigma = 129,
  kRoiWeight = 133,
  kRoiNumPos = 137,
  kRoiPsfR = 138,
  kRoiPsfW = 140,
  kRoiPos = 256
};

// Target pixels: background, then per target (far to near) the mesh (pixel-averaged
// coverage and radiance, blurred by the PSF: L = L·(1 − A) + P) and the point source
// (energy E spread by the pixel-integrated Gaussian PSF at its exact positions during the
// exposure).
inline constexpr const char* kRoiFs = R"(
layout(location = 100) uniform int uNumTargets;
layout(location = 101) uniform ivec2 uRoiOrigin[4];
layout(location = 105) uniform ivec2 uRoiSize[4];
layout(location = 109) uniform ivec2 uAtlasOrigin[4];
layout(location = 113) uniform int uHasMesh[4];
layout(location = 117) uniform int uHasPoint[4];
layout(location = 121) uniform int uIndex[4];
layout(location = 125) uniform vec2 uCentre[4];
layout(location = 129) uniform float uSigma[4];
layout(location = 133) uniform float uPointWeight[4];
layout(location = 137) uniform int uNumPos;
layout(location = 138) uniform int uPsfR;
layout(location = 140) uniform float uPsfW[24];
layout(location = 256) uniform vec2 uPos[128];   // 32 per target
layout(binding = 0) uniform sampler2D uAtlas;
layout(binding = 2) uniform sampler2D uReduce;
layout(binding = 3) uniform sampler2D uBgc;
out vec4 oColor;
float Erf(float x) {  // Abramowitz & Stegun 7.1.26, |error| < 1.5e-7
  float s = sign(x);
  x = abs(x);
  float t = 1.0 / (1.0 + 0.3275911 * x);
  float y = 1.0 - (((((1.061405429 * t - 1.453152027) * t) + 1.421413741) * t - 0.284496736) * t +
                   0.254829592) * t * exp(-x * x);
  return s * y;
}
vec2 MeshAt(int t, vec2 q) {
  vec2 acc = vec2(0.0);
  ivec2 base = ivec2(floor(q + 0.5)) - uRoiOrigin[t];
  for (int j = -uPsfR; j <= uPsfR; ++j) {
    for (int i = -uPsfR; i <= uPsfR; ++i) {
      ivec2 s = base + ivec2(i, j);
      if (all(greaterThanEqual(s, ivec2(0))) && all(lessThan(s, uRoiSize[t])))
        acc += uPsfW[abs(i)] * uPsfW[abs(j)] * texelFetch(uAtlas, s + uAtlasOrigin[t], 0).rg;
    }
  }
  return acc;
}
void main() {
  vec2 pix = gl_FragCoord.xy - 0.5;
  float L = BackgroundHere(pix);
  for (int t = 0; t < uNumTargets; ++t) {
    if (uHasMesh[t] != 0) {
      vec2 pa = vec2(0.0);
#if MOTION
      for (int k = 0; k < uNumH; ++k) {
        vec3 q = uH[k] * vec3(pix, 1.0);
        pa += MeshAt(t, q.xy / q.z);
      }
      pa /= float(uNumH);
#else
      pa = MeshAt(t, pix);
#endif
      L = L * (1.0 - pa.y) + pa.x;
    }
    if (uHasPoint[t] != 0) {
      vec2 sums = texelFetch(uReduce, ivec2(uIndex[t], 0), 0).rg;
      float energy = (sums.x - sums.y * texelFetch(uBgc, ivec2(uIndex[t], 0), 0).r) * uPointWeight[t];
      float k = 0.70710678 / uSigma[t];
      float acc = 0.0;
      for (int i = 0; i < uNumPos; ++i) {
        vec2 d = pix - uPos[t * 32 + i];
        acc += 0.25 * (Erf((d.x + 0.5) * k) - Erf((d.x - 0.5) * k)) *
               (Erf((d.y + 0.5) * k) - Erf((d.y - 0.5) * k));
      }
      L += energy * acc / float(uNumPos);
    }
  }
  oColor = vec4(SensorOut(L, pix), 0.0, 0.0, 1.0);
}
)";

enum MeshLoc {
  kMeshProj = 10,
  kMeshRot = 11,
  kMeshTrans = 12,
  kMeshScale = 13,
  kMeshSunC = 14,
  kMeshR = 15,
  kMeshLight = 16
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
in vec3 vPosC;
in vec3 vNrmC;
in float vAlb;
out vec4 oColor;
void main() {
  vec3 n = normalize(vNrmC);
  vec3 v = normalize(vPosC);
  if (dot(n, v) > 0.0) n = -n;  // two-sided: thin wings are seen from both sides
  float L = vAlb * (uLight.x + uLight.y * max(dot(n, uSunC), 0.0));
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

#pragma once
// The seeded cloud texture, made once per scene seed on the CPU and sampled per frame by
// the background shader (mipmapped, so distant clouds average to their mean cover). The
// terrain is analytic in the shader (a texture fetch costs more than the math on llvmpipe).

#include <cstdint>
#include <vector>

namespace daasim::render::internal {

inline constexpr int kCloudTexSize = 512;  // texels per side, periodic
inline constexpr int kCloudCells = 16;     // base lattice cells per side

// Cloud noise: RG8, R = fBm density histogram-equalised to uniform [0,1] (so a coverage
// c is the threshold 1 − c), G = an independent shading fBm, also equalised.
std::vector<uint8_t> MakeCloudTexture(uint64_t seed);

}  // namespace daasim::render::internal

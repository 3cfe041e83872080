#pragma once
// The targets' compositing onto the background, on the CPU and without GL: each target
// becomes an affine map L ← a·L + b over a pixel rectangle of the linear radiance image
// (before the sensor model). The mesh part comes from the tile GL rendered and the
// renderer read back (a pixel-averaged (P, A) ROI); the point part from its integrated
// energy. renderer.cc builds the maps far to near; docs/render.md, "How a frame is made".

#include <array>
#include <cstddef>
#include <glm/glm.hpp>
#include <vector>

namespace daasim::render::internal {

// A pixel rectangle [x0, x1) × [y0, y1) of the image (column x, row y).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  bool empty() const { return width() <= 0 || height() <= 0; }
};

// The optics PSF as a discrete normalised kernel: weights[|j|] for offsets j in
// [−radius_px, radius_px], radius ⌈3σ⌉ (σ = 0: the identity).
struct PsfKernel {
  // ⌈3σ⌉ capped at 23 px: at the largest σ View accepts (8 px) that is 2.9σ, where the
  // Gaussian is 1.6 % of its peak.
  static constexpr int kMaxRadiusPx = 23;
  int radius_px = 0;
  std::array<double, kMaxRadiusPx + 1> weights{};
  void Set(double sigma_px);
};

// A mesh target's pixel-averaged tile on the CPU: pairs (P, A) = (premultiplied radiance,
// coverage), row-major with a row stride of `stride_px` pairs; pixel (x, y) of `roi_px`
// is pair (y − roi_px.y0)·stride_px + first_col + (x − roi_px.x0).
struct MeshTile {
  const float* pairs = nullptr;
  int stride_px = 0;
  int first_col = 0;
  PixelRect roi_px;
};

// The affine maps of one frame, applied to each radiance row in the order they were added.
class Compositor {
 public:
  // Forgets all maps (capacity is kept: no allocation per frame after the first).
  void Clear();
  // Starts a map over `rect_px` (inside the image) as the identity, a = 1, b = 0. An empty
  // rectangle adds nothing and returns false; the Set/Add calls below then must not follow.
  bool Begin(const PixelRect& rect_px);
  // The current map becomes a = 1 − A, b = P of the mesh tile blurred by `psf` (pixels
  // outside the blurred tile: a = 1, b = 0). With motion_n > 0 each pixel averages the
  // blurred tile at the nearest pixels of its images under the homographies
  // motion_H[0 .. motion_n − 1] (image position → position in the tile's frame).
  void SetMesh(const MeshTile& tile, const PsfKernel& psf, const glm::dmat3* motion_H,
               int motion_n);
  // b += energy × the pixel-integrated Gaussian of σ = sigma_px, averaged over the
  // positions path_px[0 .. path_n − 1] (pixel-centre coordinates: pixel (x, y) is at u = x,
  // v = y).
  void AddPoint(double energy, double sigma_px, const glm::vec2* path_px, int path_n);
  // L[x] ← a·L[x] + b for every map that covers row y, in order; L is one image row.
  void ApplyRow(int y, float* L) const;
  int size() const { return static_cast<int>(maps_.size()); }

 private:
  struct Map {
    PixelRect rect_px;
    size_t offset;  // of its a and b values (row-major over rect_px) in a_ and b_
  };
  std::vector<Map> maps_;
  std::vector<float> a_, b_;
  std::vector<double> blur_h_, blur_;  // SetMesh scratch: the tile blurred along x, then y
};

}  // namespace daasim::render::internal

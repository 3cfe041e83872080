#pragma once
// Image: a dense, row-major, single-channel image that owns its pixels. Row 0 is the
// top of the picture; (row, col) = (v, u) in camera terms. Modules that use OpenCV wrap
// it without copying (detector/cv_interop.h). Large images start at staggered offsets
// within a page (staggered_allocator.h), so kernels that walk several in lockstep do not
// find them all in the same cache sets.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "daasim/core/error.h"
#include "daasim/core/staggered_allocator.h"

namespace daasim {

template <class T>
class ImageT {
 public:
  using value_type = T;
  ImageT() = default;
  ImageT(int width, int height, T fill = T{}) { Resize(width, height, fill); }

  // Reallocates only when the pixel count grows; keeps capacity across frames.
  void Resize(int width, int height, T fill = T{}) {
    DAASIM_REQUIRE(width >= 0 && height >= 0, "Image", ToText(width) + "x" + ToText(height),
                   "image size must be non-negative");
    width_ = width;
    height_ = height;
    data_.assign(static_cast<size_t>(width) * height, fill);
  }

  int width() const { return width_; }
  int height() const { return height_; }
  size_t size() const { return data_.size(); }
  bool empty() const { return data_.empty(); }

  T* data() { return data_.data(); }
  const T* data() const { return data_.data(); }
  T* row(int r) { return data_.data() + static_cast<size_t>(r) * width_; }
  const T* row(int r) const { return data_.data() + static_cast<size_t>(r) * width_; }
  T& at(int r, int c) { return data_[static_cast<size_t>(r) * width_ + c]; }
  const T& at(int r, int c) const { return data_[static_cast<size_t>(r) * width_ + c]; }

  bool SameSize(int w, int h) const { return w == width_ && h == height_; }
  template <class U>
  bool SameSize(const ImageT<U>& o) const {
    return SameSize(o.width(), o.height());
  }

  friend bool operator==(const ImageT& a, const ImageT& b) {
    return a.width_ == b.width_ && a.height_ == b.height_ && a.data_ == b.data_;
  }

 private:
  int width_ = 0, height_ = 0;
  std::vector<T, StaggeredAllocator<T>> data_;
};

using Image8 = ImageT<uint8_t>;
using ImageF = ImageT<float>;

// An image position in pixels: u to the right (column), v down (row); the centre of
// pixel (r, c) is at (u, v) = (c, r).
struct PixelPos {
  double u = 0, v = 0;
};

}  // namespace daasim

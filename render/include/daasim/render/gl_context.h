#pragma once
// RAII OSMesa context (core profile ≥ 3.3) with a tiny dummy colour buffer: all real
// drawing goes to framebuffer objects.

#include <GL/osmesa.h>

namespace daasim::render {

class GlContext {
 public:
  // llvmpipe_threads ≥ 0 sets LP_NUM_THREADS when it is not already set.
  explicit GlContext(int llvmpipe_threads = 0);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  void MakeCurrent();

 private:
  OSMesaContext ctx_ = nullptr;
  unsigned char dummy_[4 * 4 * 4] = {};
};

}  // namespace daasim::render

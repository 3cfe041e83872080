#include "daasim/render/gl_context.h"

#include <cstdlib>
#include <string>

#include "daasim/core/error.h"
#include "gl_api.h"

namespace daasim::render {
namespace {

// The one lock for all GL work in the process (gl_context.h says why). It also covers
// context creation and destruction (Mesa's screen and LLVM set-up are process-wide) and
// the one write of the environment: setenv while another thread is inside Mesa's getenv
// is a data race.
std::mutex& GlMutex() {
  static std::mutex m;
  return m;
}

}  // namespace

GlContext::GlContext(int llvmpipe_threads) {
  internal::LoadGlApi();
  std::lock_guard<std::mutex> lock(GlMutex());
  // Mesa reads LP_NUM_THREADS when the first context is made; a user's setting wins.
  static std::once_flag env_once;
  std::call_once(env_once, [&] {
    if (llvmpipe_threads >= 0 && std::getenv("LP_NUM_THREADS") == nullptr) {
      setenv("LP_NUM_THREADS", std::to_string(llvmpipe_threads).c_str(), 0);
    }
  });
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         0,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
  if (ctx_ == nullptr) {
    throw Error("could not create an OSMesa core 3.3 context (is llvmpipe available?)", "",
                "render");
  }
  MakeCurrent();
}

GlContext::~GlContext() {
  if (ctx_ == nullptr) return;
  std::lock_guard<std::mutex> lock(GlMutex());
  if (OSMesaGetCurrentContext() == ctx_) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  OSMesaDestroyContext(ctx_);
}

GlContext::Scope GlContext::Use() {
  std::unique_lock<std::mutex> lock(GlMutex());
  MakeCurrent();
  return Scope(std::move(lock));
}

void GlContext::MakeCurrent() {
  if (!OSMesaMakeCurrent(ctx_, dummy_, GL_UNSIGNED_BYTE, 4, 4)) {
    throw Error("OSMesaMakeCurrent failed", "", "render");
  }
}

}  // namespace daasim::render

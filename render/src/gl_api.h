#pragma once
// The GL and OSMesa entry points render/ calls, resolved from libOSMesa when the first
// GlContext is made rather than by the dynamic loader at process start. libOSMesa brings
// LLVM, whose ~380 000 relocations were 0.06 s of every daasim start (of 0.09 s), paid by
// commands that never render (`detect`, `score`, `report`, `merge`, `--help`).
// Like a GL loader (glad), each name below is a macro for a pointer in gl_api, so the
// calls read as plain GL. daasim does not link libOSMesa: a GL call missing from
// DAASIM_GL_FUNCTIONS fails to link, it does not load anything behind the list's back.
// The #define list at the end repeats DAASIM_GL_FUNCTIONS (the preprocessor cannot make
// a #define): a name in one and not the other fails to compile or to link, never quietly.
// Include this after every other header that declares GL functions.

#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

// clang-format off
#define DAASIM_GL_FUNCTIONS(X) \
  X(OSMesaCreateContextAttribs) \
  X(OSMesaDestroyContext) \
  X(OSMesaGetCurrentContext) \
  X(OSMesaMakeCurrent) \
  X(glActiveTexture) \
  X(glAttachShader) \
  X(glBindBuffer) \
  X(glBindFramebuffer) \
  X(glBindRenderbuffer) \
  X(glBindTexture) \
  X(glBindVertexArray) \
  X(glBufferData) \
  X(glCheckFramebufferStatus) \
  X(glClear) \
  X(glClearColor) \
  X(glClearDepth) \
  X(glCompileShader) \
  X(glCreateProgram) \
  X(glCreateShader) \
  X(glDeleteBuffers) \
  X(glDeleteFramebuffers) \
  X(glDeleteProgram) \
  X(glDeleteRenderbuffers) \
  X(glDeleteShader) \
  X(glDeleteTextures) \
  X(glDeleteVertexArrays) \
  X(glDepthFunc) \
  X(glDisable) \
  X(glDrawArrays) \
  X(glEnable) \
  X(glEnableVertexAttribArray) \
  X(glFramebufferRenderbuffer) \
  X(glFramebufferTexture2D) \
  X(glGenBuffers) \
  X(glGenFramebuffers) \
  X(glGenRenderbuffers) \
  X(glGenTextures) \
  X(glGenVertexArrays) \
  X(glGetProgramInfoLog) \
  X(glGetProgramiv) \
  X(glGetShaderInfoLog) \
  X(glGetShaderiv) \
  X(glLinkProgram) \
  X(glPixelStorei) \
  X(glReadPixels) \
  X(glRenderbufferStorage) \
  X(glScissor) \
  X(glShaderSource) \
  X(glTexImage2D) \
  X(glTexParameteri) \
  X(glUniform1f) \
  X(glUniform1i) \
  X(glUniform2f) \
  X(glUniform2i) \
  X(glUniform3fv) \
  X(glUniform4f) \
  X(glUniformMatrix3fv) \
  X(glUniformMatrix4fv) \
  X(glUseProgram) \
  X(glVertexAttribPointer) \
  X(glViewport)
// clang-format on

namespace daasim::render::internal {

struct GlApi {
#define DAASIM_GL_MEMBER(name) decltype(&::name) name = nullptr;
  DAASIM_GL_FUNCTIONS(DAASIM_GL_MEMBER)
#undef DAASIM_GL_MEMBER
};

// f(name, member) for every entry point. Defined before the macros below, which would
// otherwise replace the names the list passes.
template <class F>
void ForEachGlFunction(GlApi& api, F&& f) {
#define DAASIM_GL_VISIT(name) f(#name, api.name);
  DAASIM_GL_FUNCTIONS(DAASIM_GL_VISIT)
#undef DAASIM_GL_VISIT
}

// Filled by LoadGlApi(); every member is non-null once it has returned.
extern GlApi gl_api;

// Opens libOSMesa once per process (DAASIM_OSMESA_LIBRARY when set, else the library the
// build found) and resolves every entry point. Throws daasim::Error naming the library
// when it cannot be opened or lacks one of them; later calls throw the same again.
void LoadGlApi();

}  // namespace daasim::render::internal

// clang-format off
#define OSMesaCreateContextAttribs ::daasim::render::internal::gl_api.OSMesaCreateContextAttribs
#define OSMesaDestroyContext ::daasim::render::internal::gl_api.OSMesaDestroyContext
#define OSMesaGetCurrentContext ::daasim::render::internal::gl_api.OSMesaGetCurrentContext
#define OSMesaMakeCurrent ::daasim::render::internal::gl_api.OSMesaMakeCurrent
#define glActiveTexture ::daasim::render::internal::gl_api.glActiveTexture
#define glAttachShader ::daasim::render::internal::gl_api.glAttachShader
#define glBindBuffer ::daasim::render::internal::gl_api.glBindBuffer
#define glBindFramebuffer ::daasim::render::internal::gl_api.glBindFramebuffer
#define glBindRenderbuffer ::daasim::render::internal::gl_api.glBindRenderbuffer
#define glBindTexture ::daasim::render::internal::gl_api.glBindTexture
#define glBindVertexArray ::daasim::render::internal::gl_api.glBindVertexArray
#define glBufferData ::daasim::render::internal::gl_api.glBufferData
#define glCheckFramebufferStatus ::daasim::render::internal::gl_api.glCheckFramebufferStatus
#define glClear ::daasim::render::internal::gl_api.glClear
#define glClearColor ::daasim::render::internal::gl_api.glClearColor
#define glClearDepth ::daasim::render::internal::gl_api.glClearDepth
#define glCompileShader ::daasim::render::internal::gl_api.glCompileShader
#define glCreateProgram ::daasim::render::internal::gl_api.glCreateProgram
#define glCreateShader ::daasim::render::internal::gl_api.glCreateShader
#define glDeleteBuffers ::daasim::render::internal::gl_api.glDeleteBuffers
#define glDeleteFramebuffers ::daasim::render::internal::gl_api.glDeleteFramebuffers
#define glDeleteProgram ::daasim::render::internal::gl_api.glDeleteProgram
#define glDeleteRenderbuffers ::daasim::render::internal::gl_api.glDeleteRenderbuffers
#define glDeleteShader ::daasim::render::internal::gl_api.glDeleteShader
#define glDeleteTextures ::daasim::render::internal::gl_api.glDeleteTextures
#define glDeleteVertexArrays ::daasim::render::internal::gl_api.glDeleteVertexArrays
#define glDepthFunc ::daasim::render::internal::gl_api.glDepthFunc
#define glDisable ::daasim::render::internal::gl_api.glDisable
#define glDrawArrays ::daasim::render::internal::gl_api.glDrawArrays
#define glEnable ::daasim::render::internal::gl_api.glEnable
#define glEnableVertexAttribArray ::daasim::render::internal::gl_api.glEnableVertexAttribArray
#define glFramebufferRenderbuffer ::daasim::render::internal::gl_api.glFramebufferRenderbuffer
#define glFramebufferTexture2D ::daasim::render::internal::gl_api.glFramebufferTexture2D
#define glGenBuffers ::daasim::render::internal::gl_api.glGenBuffers
#define glGenFramebuffers ::daasim::render::internal::gl_api.glGenFramebuffers
#define glGenRenderbuffers ::daasim::render::internal::gl_api.glGenRenderbuffers
#define glGenTextures ::daasim::render::internal::gl_api.glGenTextures
#define glGenVertexArrays ::daasim::render::internal::gl_api.glGenVertexArrays
#define glGetProgramInfoLog ::daasim::render::internal::gl_api.glGetProgramInfoLog
#define glGetProgramiv ::daasim::render::internal::gl_api.glGetProgramiv
#define glGetShaderInfoLog ::daasim::render::internal::gl_api.glGetShaderInfoLog
#define glGetShaderiv ::daasim::render::internal::gl_api.glGetShaderiv
#define glLinkProgram ::daasim::render::internal::gl_api.glLinkProgram
#define glPixelStorei ::daasim::render::internal::gl_api.glPixelStorei
#define glReadPixels ::daasim::render::internal::gl_api.glReadPixels
#define glRenderbufferStorage ::daasim::render::internal::gl_api.glRenderbufferStorage
#define glScissor ::daasim::render::internal::gl_api.glScissor
#define glShaderSource ::daasim::render::internal::gl_api.glShaderSource
#define glTexImage2D ::daasim::render::internal::gl_api.glTexImage2D
#define glTexParameteri ::daasim::render::internal::gl_api.glTexParameteri
#define glUniform1f ::daasim::render::internal::gl_api.glUniform1f
#define glUniform1i ::daasim::render::internal::gl_api.glUniform1i
#define glUniform2f ::daasim::render::internal::gl_api.glUniform2f
#define glUniform2i ::daasim::render::internal::gl_api.glUniform2i
#define glUniform3fv ::daasim::render::internal::gl_api.glUniform3fv
#define glUniform4f ::daasim::render::internal::gl_api.glUniform4f
#define glUniformMatrix3fv ::daasim::render::internal::gl_api.glUniformMatrix3fv
#define glUniformMatrix4fv ::daasim::render::internal::gl_api.glUniformMatrix4fv
#define glUseProgram ::daasim::render::internal::gl_api.glUseProgram
#define glVertexAttribPointer ::daasim::render::internal::gl_api.glVertexAttribPointer
#define glViewport ::daasim::render::internal::gl_api.glViewport
// clang-format on

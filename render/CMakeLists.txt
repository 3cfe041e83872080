daasim_add_module(render
  SOURCES src/view.cc src/gl_api.cc src/gl_context.cc src/model.cc src/procedural.cc
    src/background.cc src/composite.cc src/distortion.cc src/auto_exposure.cc src/renderer.cc
  DEPS daasim::core glm::glm TinyGLTF::TinyGLTF)
# libOSMesa is opened on the first GlContext, not linked (src/gl_api.h says why): its
# headers only, and the library by its soname so that a copied binary finds the system's.
target_include_directories(daasim_render PRIVATE ${OSMESA_INCLUDE_DIRS})
target_compile_definitions(daasim_render PRIVATE GL_GLEXT_PROTOTYPES
  DAASIM_OSMESA_LIBRARY_PATH="${DAASIM_OSMESA_LIBRARY}")
# The background's per-pixel loops vectorise only without errno from sqrt and without
# FP-trap semantics (if-conversion of conversions and floor); nothing here reads either.
set_source_files_properties(src/background.cc PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math;-mprefer-vector-width=512")

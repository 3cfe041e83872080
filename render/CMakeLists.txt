daasim_add_module(render
  SOURCES src/view.cc src/gl_context.cc src/model.cc src/procedural.cc src/renderer.cc
  DEPS daasim::core glm::glm PkgConfig::OSMESA TinyGLTF::TinyGLTF)
target_compile_definitions(daasim_render PRIVATE GL_GLEXT_PROTOTYPES)

configure_file(src/version.cc.in ${CMAKE_CURRENT_BINARY_DIR}/version.cc @ONLY)
daasim_add_module(core
  SOURCES src/error.cc src/rng.cc src/parallel.cc src/suggest.cc src/files.cc src/process.cc
          src/output_dir.cc src/progress.cc src/interrupt.cc src/rotation.cc src/lens.cc
          src/pinhole.cc
          ${CMAKE_CURRENT_BINARY_DIR}/version.cc
  DEPS Threads::Threads Eigen3::Eigen)

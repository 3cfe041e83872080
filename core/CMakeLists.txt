configure_file(src/version.cc.in ${CMAKE_CURRENT_BINARY_DIR}/version.cc @ONLY)
daasim_add_module(core
  SOURCES src/error.cc src/rng.cc src/parallel.cc src/suggest.cc src/files.cc src/process.cc
          src/output_dir.cc src/progress.cc src/interrupt.cc src/rotation.cc src/lens.cc
          src/pinhole.cc src/png_gray.cc src/shared_library.cc src/staggered_allocator.cc
          ${CMAKE_CURRENT_BINARY_DIR}/version.cc
  DEPS Threads::Threads Eigen3::Eigen ${CMAKE_DL_LIBS})
# libdeflate inflates PNG frames (src/png_gray.cc) ~3x faster than zlib; Debian libdeflate-dev.
# GLOBAL: the tests and the fuzz target encode PNGs with it too.
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET GLOBAL libdeflate)
# ISA-L (Debian libisal-dev) inflates them ~1.7x faster again; libdeflate still judges
# every stream ISA-L does not inflate cleanly.
pkg_check_modules(ISAL REQUIRED IMPORTED_TARGET libisal)
target_link_libraries(daasim_core PRIVATE PkgConfig::LIBDEFLATE PkgConfig::ISAL)

daasim_add_test(core_test
  SOURCES error_test.cc rng_test.cc parallel_test.cc suggest_test.cc files_test.cc process_test.cc
          output_dir_test.cc lens_test.cc shared_library_test.cc staggered_allocator_test.cc
  DEPS daasim::core)
# The grey PNG decoder against its own writer (png_test_writer.h) and OpenCV's codec.
daasim_add_test(png_gray_test
  SOURCES png_gray_test.cc
  DEPS daasim::core ${OpenCV_LIBS} PkgConfig::LIBDEFLATE)

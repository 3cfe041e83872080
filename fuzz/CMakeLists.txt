# libFuzzer targets (configure with -DDAASIM_FUZZ=ON and clang; scripts/fuzz does both).
# Adding a target: write <name>_fuzz.cc with LLVMFuzzerTestOneInput, add one line below,
# seed fuzz/corpus/<name>_fuzz/ (docs/fuzzing.md).
add_custom_target(fuzzers)

# tinygltf's parser, built here with the fuzzer's coverage hooks and the sanitizers. The
# system libtinygltf.so (what daasim_render links) is the same header compiled without
# them: fuzzing through it would leave the JSON/GLB parsing blind and unchecked. The
# executable's definitions take precedence over the shared library's.
add_library(daasim_fuzz_tinygltf OBJECT tinygltf_instrumented.cc)
target_link_libraries(daasim_fuzz_tinygltf PRIVATE daasim_options)
target_compile_options(daasim_fuzz_tinygltf PRIVATE -w)  # third-party code
# stb_image's headers are not installed (libstb-dev is no dependency); libtinygltf.so uses
# the libstb.so.0 runtime, and so does this copy.
find_library(DAASIM_STB_LIBRARY NAMES stb libstb.so.0 REQUIRED)
target_link_libraries(daasim_fuzz_tinygltf PUBLIC ${DAASIM_STB_LIBRARY})

daasim_add_fuzzer(scenario_fuzz SOURCES scenario_fuzz.cc DEPS daasim::scenarios)
daasim_add_fuzzer(sweep_fuzz SOURCES sweep_fuzz.cc DEPS daasim::scenarios)
daasim_add_fuzzer(gltf_fuzz SOURCES gltf_fuzz.cc DEPS daasim_fuzz_tinygltf daasim::render)
daasim_add_fuzzer(groundtruth_fuzz SOURCES groundtruth_fuzz.cc DEPS daasim::groundtruth)
daasim_add_fuzzer(detections_fuzz SOURCES detections_fuzz.cc DEPS daasim::eval)
daasim_add_fuzzer(png_fuzz SOURCES png_fuzz.cc DEPS daasim::core opencv_imgcodecs PkgConfig::LIBDEFLATE)

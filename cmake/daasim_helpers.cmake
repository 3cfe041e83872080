# Compile options every daasim target shares.
add_library(daasim_options INTERFACE)
target_compile_options(daasim_options INTERFACE -Wall -Wextra -fopenmp-simd)
if(DAASIM_WERROR)
  target_compile_options(daasim_options INTERFACE -Werror)
endif()
if(DAASIM_ARCH)
  target_compile_options(daasim_options INTERFACE -march=${DAASIM_ARCH})
endif()
if(DAASIM_SANITIZE)
  target_compile_options(daasim_options INTERFACE -fsanitize=address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  # -O1 (the ASan authors' recommendation) instead of the build type's -O2, and no
  # variable-tracking assignments: under ASan, GCC 12 takes ~175 s CPU for
  # scenarios/src/scenario.cc (hundreds of Schema<T> lambdas in std::function) at -O2 -g,
  # ~104 s with these. Reports keep full file:line stacks; Debug builds keep -O0.
  target_compile_options(daasim_options INTERFACE $<$<NOT:$<CONFIG:Debug>>:-O1>)
  # At -O1 GCC 12 reports Eigen's AVX-512 packet code (rotations, 3x3 inverses) as
  # (maybe-)uninitialised: false positives inside the headers. The release build keeps
  # both warnings as errors for our own code.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(daasim_options INTERFACE -Wno-maybe-uninitialized -Wno-uninitialized)
  endif()
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(daasim_options INTERFACE -fno-var-tracking-assignments)
  endif()
  target_link_options(daasim_options INTERFACE -fsanitize=address,undefined)
endif()
if(DAASIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DAASIM_FUZZ needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                        "configure with CC=clang-14 CXX=clang++-14 (scripts/fuzz does)")
  endif()
  # Every daasim library carries libFuzzer's coverage hooks and both sanitizers; only the
  # fuzz targets link libFuzzer itself (daasim_add_fuzzer). Any UB report is fatal, so
  # libFuzzer sees it as a crash. -O1 as in DAASIM_SANITIZE; at -O1 clang does not
  # vectorise the `omp simd` loops and would warn at each.
  target_compile_options(daasim_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer
                         $<$<NOT:$<CONFIG:Debug>>:-O1> -Wno-pass-failed)
  target_link_options(daasim_options INTERFACE -fsanitize=address,undefined)
endif()

# daasim_add_module(NAME SOURCES ... DEPS ...): library daasim_<NAME>, headers under
# <NAME>/include/daasim/<NAME>/, alias daasim::<NAME>.
function(daasim_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  if(ARG_SOURCES)
    add_library(daasim_${name} STATIC ${ARG_SOURCES})
    target_include_directories(daasim_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(daasim_${name} PUBLIC ${ARG_DEPS} PRIVATE daasim_options)
  else()
    add_library(daasim_${name} INTERFACE)
    target_include_directories(daasim_${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(daasim_${name} INTERFACE ${ARG_DEPS})
  endif()
  add_library(daasim::${name} ALIAS daasim_${name})
endfunction()

# daasim_add_test(NAME SOURCES ... DEPS ... [LABELS ...]): one GoogleTest binary, its
# tests registered one by one with ctest.
#
# Test code is compiled at -O1 (the libraries it tests keep the build type's -O3) and with
# one precompiled header shared by every test binary (tests/test_pch.h: GoogleTest, Eigen,
# the standard library): half of a test file's compile time was parsing those headers and
# a third optimising GoogleTest's macros (docs/performance.md, "Build time").
function(daasim_test_compile_settings target)
  target_link_libraries(${target} PRIVATE GTest::gtest_main GTest::gmock daasim_options
                        Eigen3::Eigen)
  target_compile_definitions(${target} PRIVATE
    DAASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DAASIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_compile_options(${target} PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O1>)
  # GCC 12 at -O1 reports false positives inside Eigen's AVX-512 packet code (as in
  # DAASIM_SANITIZE) and inside std::string's inlined copies (array bounds, string ops);
  # the libraries keep these warnings as errors, and ASan checks the tests at run time.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized
                           -Wno-array-bounds -Wno-stringop-overflow -Wno-stringop-overread
                           -Wno-restrict)
  endif()
endfunction()

function(daasim_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  if(DAASIM_TEST_PCH AND NOT TARGET daasim_test_pch)
    add_library(daasim_test_pch OBJECT ${PROJECT_SOURCE_DIR}/tests/test_pch.cc)
    daasim_test_compile_settings(daasim_test_pch)
    target_precompile_headers(daasim_test_pch PRIVATE ${PROJECT_SOURCE_DIR}/tests/test_pch.h)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  daasim_test_compile_settings(${name})
  if(DAASIM_TEST_PCH)
    target_precompile_headers(${name} REUSE_FROM daasim_test_pch)
  endif()
  include(GoogleTest)
  set(labels ${ARG_LABELS})
  if(NOT labels)
    set(labels unit)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" TIMEOUT 600 DISCOVERY_TIMEOUT 60)
endfunction()

# daasim_add_bench(NAME SOURCES ... DEPS ...): one Google Benchmark program in bench/.
function(daasim_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark_main daasim_options)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/bench)
endfunction()

# daasim_embed_script(SCRIPT SYMBOL HEADER): SCRIPT as a string constant in
# generated/HEADER, so the binary finds its plotting scripts from any folder.
function(daasim_embed_script script symbol header)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${script} text)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/${header}.tmp
    "#pragma once\ninline constexpr const char ${symbol}[] = R\"DAASIM_PY(${text})DAASIM_PY\";\n")
  configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/${header}.tmp
                 ${CMAKE_CURRENT_BINARY_DIR}/generated/${header} COPYONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${script})
endfunction()

# daasim_add_fuzzer(NAME SOURCES ... DEPS ...): one libFuzzer program in fuzz/ (DAASIM_FUZZ
# builds only), part of the `fuzzers` target. Its harness defines LLVMFuzzerTestOneInput.
function(daasim_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} daasim_options)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_compile_definitions(${name} PRIVATE DAASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(fuzzers ${name})
endfunction()

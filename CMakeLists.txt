cmake_minimum_required(VERSION 3.25)
project(daasim VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DAASIM_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(DAASIM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(DAASIM_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(DAASIM_WERROR "Treat warnings as errors" OFF)
# One precompiled header for all test binaries (cmake/daasim_helpers.cmake). With ccache,
# set CCACHE_SLOPPINESS=pch_defines,time_macros or ccache compiles the tests uncached.
option(DAASIM_TEST_PCH "Precompile the tests' common headers" ON)
# libFuzzer targets in fuzz/ (clang only): the libraries get fuzzer coverage + ASan + UBSan.
option(DAASIM_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
# The hot loops (CMO, HMM, Viterbi) are written for the compiler's vectoriser. "native"
# is right for a build that runs where it was built; a cluster whose nodes differ from
# the login node wants a named level such as x86-64-v3, or "" for the compiler default.
set(DAASIM_ARCH "native" CACHE STRING "Value for -march (empty: compiler default)")

include(cmake/daasim_helpers.cmake)

find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
# render/ opens libOSMesa at run time (render/src/gl_api.h). A system copy by its soname,
# so that the loader finds the system's wherever the binary runs; one from elsewhere (a
# PKG_CONFIG_PATH to a Mesa build) by its real path, since nothing else would find it.
set(osmesa_library ${OSMESA_LINK_LIBRARIES})
list(FILTER osmesa_library INCLUDE REGEX "OSMesa")
list(GET osmesa_library 0 osmesa_library)
file(REAL_PATH "${osmesa_library}" DAASIM_OSMESA_LIBRARY)
get_filename_component(osmesa_dir "${osmesa_library}" DIRECTORY)
if(CMAKE_OBJDUMP AND osmesa_dir IN_LIST CMAKE_CXX_IMPLICIT_LINK_DIRECTORIES)
  execute_process(COMMAND ${CMAKE_OBJDUMP} -p ${osmesa_library}
                  OUTPUT_VARIABLE osmesa_headers ERROR_QUIET RESULT_VARIABLE osmesa_objdump_rc)
  if(osmesa_objdump_rc EQUAL 0 AND osmesa_headers MATCHES "SONAME +([^ \n]+)")
    set(DAASIM_OSMESA_LIBRARY "${CMAKE_MATCH_1}")
  endif()
endif()
message(STATUS "OSMesa, opened at run time: ${DAASIM_OSMESA_LIBRARY}")
find_package(glm CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Eigen3 CONFIG REQUIRED)
find_package(yaml-cpp CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(Threads REQUIRED)
# MPI for `mpirun -n N daasim sweep` (optional: built when OpenMPI's libopenmpi-dev is found).
option(DAASIM_WITH_MPI "Build MPI support into daasim sweep when MPI is found" ON)
if(DAASIM_WITH_MPI)
  find_package(MPI COMPONENTS C)
endif()

add_subdirectory(core)
add_subdirectory(media)
add_subdirectory(sim)
add_subdirectory(airspace)
add_subdirectory(render)
add_subdirectory(detector)
add_subdirectory(stabilize)
add_subdirectory(eval)
add_subdirectory(daa)
add_subdirectory(track)
add_subdirectory(surrogate)
add_subdirectory(scenarios)
add_subdirectory(pipeline)
add_subdirectory(study)
add_subdirectory(app)
add_subdirectory(assets)

if(DAASIM_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
if(DAASIM_BUILD_BENCH AND NOT DAASIM_SANITIZE AND NOT DAASIM_FUZZ)
  find_package(benchmark CONFIG REQUIRED)
  add_subdirectory(bench)
endif()
if(DAASIM_FUZZ)
  add_subdirectory(fuzz)
endif()

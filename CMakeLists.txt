cmake_minimum_required(VERSION 3.25)
project(daasim VERSION 0.1.0 LANGUAGES C CXX)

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
# The hot loops (CMO, HMM, Viterbi) are written for the compiler's vectoriser. "native"
# is right for a build that runs where it was built; a cluster whose nodes differ from
# the login node wants a named level such as x86-64-v3, or "" for the compiler default.
set(DAASIM_ARCH "native" CACHE STRING "Value for -march (empty: compiler default)")

include(cmake/daasim_helpers.cmake)

find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(glm CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Eigen3 CONFIG REQUIRED)
find_package(yaml-cpp CONFIG REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(render)
add_subdirectory(detector)
add_subdirectory(eval)
add_subdirectory(scenarios)
add_subdirectory(app)
add_subdirectory(assets)

if(DAASIM_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
if(DAASIM_BUILD_BENCH AND NOT DAASIM_SANITIZE)
  find_package(benchmark CONFIG REQUIRED)
  add_subdirectory(bench)
endif()

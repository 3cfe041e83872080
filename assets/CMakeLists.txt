# assets: the project's aircraft models (models/*.glb, committed) and their generator.
# Regenerate with: daasim_make_models assets/models   (tests check the files are current)
add_library(daasim_assetgen STATIC generator/aircraft_models.cc)
target_include_directories(daasim_assetgen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/generator)
target_link_libraries(daasim_assetgen PRIVATE daasim_options)
# Same bytes on any x86-64 build: no fused multiply-add contraction under -march=native.
target_compile_options(daasim_assetgen PRIVATE -ffp-contract=off)
add_library(daasim::assetgen ALIAS daasim_assetgen)
add_executable(daasim_make_models generator/make_models_main.cc)
target_link_libraries(daasim_make_models PRIVATE daasim_assetgen daasim_options)

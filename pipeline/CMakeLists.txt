# The per-frame loop: frames made (sim → render → CMO), detected (DetectorSet), scored
# and written; the detector alone on footage; frame sources; the ground-truth files.
daasim_embed_script(plots/run_plots.py kRunPlotsScript run_plots_script.h)

# The ground-truth codec (groundtruth.json) and the depth-bounded JSON reader, a library of
# their own: `daasim score` and its fuzzer need them without the rest of the loop (the
# fuzz build then compiles neither pipeline/ nor surrogate/).
add_library(daasim_groundtruth STATIC src/groundtruth.cc src/json_file.cc)
target_include_directories(daasim_groundtruth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(daasim_groundtruth
  PUBLIC daasim::core daasim::sim daasim::eval nlohmann_json::nlohmann_json
  PRIVATE daasim_options)
add_library(daasim::groundtruth ALIAS daasim_groundtruth)

daasim_add_module(pipeline
  SOURCES src/engagement_view.cc src/frame_maker.cc src/frame_source.cc
          src/synthetic_sequence.cc src/detector_set.cc src/external_detector.cc src/run.cc src/run_outputs.cc
          src/detect.cc src/plots.cc src/float_map.cc
          src/stabilization_stats.cc src/daa_loop.cc src/parametric_tier.cc
  DEPS daasim::core daasim::sim daasim::render daasim::detector daasim::eval
       daasim::scenarios daasim::stabilize daasim::track daasim::daa daasim::surrogate daasim::groundtruth daasim::media opencv_core opencv_imgproc
       nlohmann_json::nlohmann_json)
target_include_directories(daasim_pipeline PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

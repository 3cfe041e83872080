# Stabilisation benchmarks: ms per 1024x768 frame on one core, baselines in the same run.
daasim_add_bench(stabilize_bench SOURCES stabilize_bench.cc
  DEPS daasim::stabilize opencv_imgcodecs)
target_compile_definitions(stabilize_bench PRIVATE DAASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One Google Benchmark program per module; each compares against its baseline in the same run.
daasim_add_bench(detector_bench
  SOURCES detector/cmo_bench.cc detector/hmm_bench.cc detector/viterbi_bench.cc
  DEPS daasim::detector)
add_subdirectory(sim)
add_subdirectory(render)
add_subdirectory(app)
add_subdirectory(stabilize)
add_subdirectory(surrogate)
add_subdirectory(track)

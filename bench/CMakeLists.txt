daasim_add_bench(detector_bench
  SOURCES detector/cmo_bench.cc detector/hmm_bench.cc detector/viterbi_bench.cc
  DEPS daasim::detector)

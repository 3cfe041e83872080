daasim_add_test(detector_test
  SOURCES cmo_test.cc viterbi_test.cc hmm_bank_test.cc likelihood_test.cc
  DEPS daasim::detector)

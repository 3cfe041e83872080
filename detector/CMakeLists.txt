daasim_add_module(detector
  SOURCES src/cmo.cc src/viterbi.cc src/hmm_bank.cc src/likelihood.cc
  DEPS daasim::core ${OpenCV_LIBS})
target_include_directories(daasim_detector PUBLIC ${OpenCV_INCLUDE_DIRS})

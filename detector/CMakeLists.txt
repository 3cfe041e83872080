daasim_add_module(detector
  SOURCES src/cmo.cc src/viterbi.cc src/hmm_bank.cc src/likelihood.cc src/valid_mask.cc
  DEPS daasim::core opencv_core opencv_imgproc)
target_include_directories(daasim_detector PUBLIC ${OpenCV_INCLUDE_DIRS})
# The Viterbi sweep is 16-bit integer work: 512-bit vectors do 32 pixels per instruction
# (gcc 12 picks 256 bits by default).
set_source_files_properties(src/viterbi.cc PROPERTIES COMPILE_OPTIONS "-mprefer-vector-width=512")

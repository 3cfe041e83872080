daasim_add_module(eval SOURCES src/metrics.cc src/detection_window.cc src/external_score.cc
  DEPS daasim::core)

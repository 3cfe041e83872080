daasim_add_module(eval SOURCES src/metrics.cc DEPS daasim::core)

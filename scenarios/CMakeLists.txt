daasim_add_module(scenarios SOURCES src/schema.cc DEPS daasim::core yaml-cpp)

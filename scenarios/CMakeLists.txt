daasim_add_module(scenarios DEPS daasim::core)

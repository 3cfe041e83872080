daasim_add_module(sim DEPS daasim::core)

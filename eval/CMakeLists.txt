daasim_add_module(eval DEPS daasim::core)

daasim_add_module(render DEPS daasim::core)

daasim_add_bench(loop_bench SOURCES loop_bench.cc DEPS daasim::app)

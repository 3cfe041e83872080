daasim_add_bench(loop_bench SOURCES loop_bench.cc DEPS daasim::app)
daasim_add_bench(sweep_bench SOURCES sweep_bench.cc DEPS daasim::study)

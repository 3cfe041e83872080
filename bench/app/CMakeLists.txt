daasim_add_bench(loop_bench SOURCES loop_bench.cc DEPS daasim::pipeline)
daasim_add_bench(sweep_bench SOURCES sweep_bench.cc DEPS daasim::study)
daasim_add_bench(detect_bench SOURCES detect_bench.cc DEPS daasim::pipeline)

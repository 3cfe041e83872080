# sim benchmarks: per-frame cost of the engagement (target < 20 us/frame).
daasim_add_bench(sim_bench SOURCES sim_bench.cc DEPS daasim::sim)

# Sensor-tier benchmarks: sampling one encounter's frames, and the fit on 10^5 rows.
daasim_add_bench(surrogate_bench SOURCES surrogate_bench.cc DEPS daasim::surrogate)
# The synthetic training rows the tests use (tests/surrogate/synthetic_runs.h).
target_include_directories(surrogate_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)

daasim_add_test(scenarios_test SOURCES schema_test.cc scenario_test.cc DEPS daasim::scenarios)
daasim_add_test(sweep_test SOURCES sweep_test.cc DEPS daasim::scenarios)

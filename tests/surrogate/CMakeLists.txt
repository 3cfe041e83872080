daasim_add_test(surrogate_test
  SOURCES fit_test.cc model_json_test.cc validate_test.cc
  DEPS daasim::surrogate nlohmann_json::nlohmann_json)

daasim_add_test(airspace_test
  SOURCES model_test.cc correlated_test.cc engagement_test.cc
  DEPS daasim::airspace)

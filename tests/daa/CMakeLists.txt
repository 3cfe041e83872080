daasim_add_test(daa_test
  SOURCES manoeuvre_test.cc outcome_test.cc risk_ratio_test.cc kinematic_run_test.cc
  DEPS daasim::daa)

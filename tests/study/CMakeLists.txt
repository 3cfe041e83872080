daasim_add_test(study_test
  SOURCES results_row_test.cc results_log_test.cc report_test.cc
  DEPS daasim::study)
